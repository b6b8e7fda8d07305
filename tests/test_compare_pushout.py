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


def test_groups_of_checkpoints_carry_the_spread_between_checkpoints(tmp_path):
    """Two checkpoints per robot whose medians differ by 0.3 m: the mean of medians differs by 0.2 m, but
    the interval covers the checkpoint-to-checkpoint spread, far wider than the episodes' noise alone."""
    rng = np.random.default_rng(2)
    for name, centre in (("none_a", 1.2), ("none_b", 1.5), ("widowx_a", 1.0), ("widowx_b", 1.3), ("other", 5.0)):
        _metrics(tmp_path, name, list(centre + 0.02 * rng.standard_normal(32)), [3.0] * 32, [False] * 32)
    (row,) = cp.compare_groups(tmp_path, "none_*", "widowx_*")
    assert row["names"] == {"a": ["none_a", "none_b"], "b": ["widowx_a", "widowx_b"]}
    assert row["n"] == (64, 64) and row["falls"] == (0, 0)
    d, lo, hi = row["diff"]
    assert d == pytest.approx(0.2, abs=0.02) and row["mean_median"][0] == pytest.approx(1.35, abs=0.02)
    assert lo < 0.1 and hi > 0.3  # checkpoints resampled: ±0.15 m of spread, not ±0.01 of episodes
    text = cp.group_table([row], "none_*", "widowx_*")
    assert "| 3 | 2 / 2 | 64 / 64 | 0 / 0 | 1.35 / 1.15 | 1.20–1.50 / 1.00–1.30 |" in text
    assert "`none_b` median push-out 1.50 m" in text


def test_a_pattern_that_matches_nothing_or_both_groups_is_refused(tmp_path):
    for name in ("none_a", "widowx_a"):
        _metrics(tmp_path, name, [1.0, 1.1], [3.0, 3.0], [False, False])
    with pytest.raises(ValueError, match=r"no checkpoint folder matches 'viperx_\*'; there are \['none_a', 'widowx_a'\]"):
        cp.compare_groups(tmp_path, "none_*", "viperx_*")
    with pytest.raises(ValueError, match="both match"):
        cp.compare_groups(tmp_path, "*_a", "none_*")


def test_the_checkpoint_figure_groups_by_pattern_and_leaves_out_falls(tmp_path):
    pc = load_script("plot_pushout_checkpoints")
    _metrics(tmp_path, "none_a", [1.0, 1.2, 9.0], [3.0] * 3, [False, False, True])
    _metrics(tmp_path, "widowx_b", [1.5, 1.7], [3.0] * 2, [False, False])
    _metrics(tmp_path, "widowx_a", [1.1, 1.3], [3.0] * 2, [False, False])
    data = pc.group_pushouts(tmp_path, ["none_*", "widowx_*"])
    assert data == {3.0: {"none_*": [("none_a", [1.0, 1.2])], "widowx_*": [("widowx_a", [1.1, 1.3]), ("widowx_b", [1.5, 1.7])]}}
    out = tmp_path / "f.png"
    pc.main([str(tmp_path), "--groups", "none_*", "widowx_*", "--labels", "none", "WidowX", "--out", str(out)])
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    with pytest.raises(SystemExit, match="2 groups but 1 labels"):
        pc.main([str(tmp_path), "--groups", "none_*", "widowx_*", "--labels", "none"])
    with pytest.raises(SystemExit, match="no checkpoint folder matches 'viperx_\\*'"):
        pc.main([str(tmp_path), "--groups", "viperx_*"])
