"""scripts/diagnose_turn_timing.py: when the turn section ends and when the push-out peaks."""

from __future__ import annotations

import math

import numpy as np
import pytest
from envtools import load_script

tt = load_script("diagnose_turn_timing")


def _trace():
    # run along +x at 1 m/s; command at t = 1 s to heading +y (90°); the body's heading swings to +y
    # at 0.3 s after the command but it keeps going along x until 0.5 s after it, then along +y
    t = np.arange(0.0, 3.0, 0.01)
    x = np.where(t < 1.5, t, 1.5)
    y = np.where(t < 1.5, 0.0, t - 1.5)
    yaw = np.where(t < 1.3, 0.0, math.pi / 2)
    return t, np.stack([x, y], 1), yaw


def test_timing_splits_the_pushout_at_the_sections_end():
    t, xy, yaw = _trace()
    r = tt.timing(t, xy, yaw, t_cmd=1.0, heading_after_rad=math.pi / 2, ends_deg=10.0)
    assert r["end_s"] == pytest.approx(0.3, abs=0.011)
    assert r["at_end_m"] == pytest.approx(0.3, abs=0.011)  # 0.3 m along the old heading by then
    assert r["max_m"] == pytest.approx(0.5, abs=0.011) and r["max_s"] == pytest.approx(0.5, abs=0.011)
    # the maximum is the evaluation's push-out
    from tailwarp.eval.metrics import pushout_max_m
    assert r["max_m"] == pytest.approx(pushout_max_m(t, xy, 1.0, math.pi / 2), abs=1e-9)


def test_a_heading_never_reached_counts_the_whole_pushout_as_during_the_section():
    t, xy, _ = _trace()
    r = tt.timing(t, xy, np.zeros_like(t), t_cmd=1.0, heading_after_rad=math.pi / 2, ends_deg=10.0)
    assert math.isnan(r["end_s"]) and r["at_end_m"] == r["max_m"]
