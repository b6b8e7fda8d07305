"""scripts/compare_pushout.py: the push-out difference between two robots, with a bootstrap interval."""

from __future__ import annotations

import json

import numpy as np
import pytest
from envtools import load_script

cp = load_script("compare_pushout")


def _metrics(folder, robot, pushouts, speeds, fell):
    (folder / robot).mkdir(parents=True)
    rep = {"pushout_max_m_each": pushouts, "speed_at_cmd_mps_each": speeds, "fell_each": fell, "fell": sum(fell)}
    (folder / robot / "metrics.json").write_text(json.dumps({"task": "turn", "repeats": {"3.0": rep}}))


def test_a_real_difference_is_found_and_falls_are_left_out(tmp_path):
    rng = np.random.default_rng(1)
    a = list(1.2 + 0.02 * rng.standard_normal(32))
    b = list(1.0 + 0.02 * rng.standard_normal(32))
    _metrics(tmp_path, "none", a, [3.0] * 32, [False] * 32)
    _metrics(tmp_path, "widowx", b + [9.0], [2.5] * 33, [False] * 32 + [True])  # the fall's push-out is ignored
    (row,) = cp.compare(tmp_path)
    assert row["n"] == (32, 32) and row["falls"] == (0, 1)
    d, lo, hi = row["diff"]
    assert 0.15 < lo <= d <= hi < 0.25  # ~0.2 m, interval around it
    # per m/s run: 1.2 / 3.0 = 0.4 against 1.0 / 2.5 = 0.4, no difference
    q, qlo, qhi = row["diff_per_speed"]
    assert qlo < 0.0 < qhi and abs(q) < 0.01
    assert "| 3 | 32 / 32 | 0 / 1 |" in cp.table([row], "none", "widowx")


def test_evaluations_without_repeats_are_refused(tmp_path):
    for robot in ("none", "widowx"):
        (tmp_path / robot).mkdir()
        (tmp_path / robot / "metrics.json").write_text(json.dumps({"task": "turn", "speeds": {}}))
    with pytest.raises(ValueError, match="repeats"):
        cp.compare(tmp_path)
