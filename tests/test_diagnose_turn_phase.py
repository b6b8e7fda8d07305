"""scripts/diagnose_turn_phase.py: the turn's push-out against the gait's phase at the command."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from envtools import load_script

tp = load_script("diagnose_turn_phase")


def _gait(period: int, stance: int, steps: int, offset: int = 0) -> np.ndarray:
    """A foot on the floor for ``stance`` steps of every ``period``, touching down at steps offset + j·period."""
    k = np.arange(steps)
    return ((k - offset) % period) < stance


def test_touchdowns_are_the_rising_edges():
    c = np.array([0, 1, 1, 0, 0, 1, 0, 1], bool)
    assert tp.touchdowns(c).tolist() == [1, 5, 7]
    assert tp.touchdowns(np.ones(5, bool)).size == 0  # never lifted: no touchdown


@pytest.mark.parametrize("since", [0, 3, 7, 12])
def test_gait_phase_is_the_time_since_touchdown_over_the_stride(since):
    dt, period = 0.02, 16
    c = _gait(period, 6, 200, offset=4)
    k_cmd = 4 + 8 * period + since  # `since` steps after a touchdown
    phase, stride = tp.gait_phase(c, k_cmd, dt)
    assert phase == pytest.approx(since / period)
    assert stride == pytest.approx(period * dt)


def test_gait_phase_needs_two_touchdowns_in_the_window():
    c = np.zeros(100, bool)
    c[90:] = True  # one touchdown only
    assert all(math.isnan(v) for v in tp.gait_phase(c, 99, 0.02))
    c2 = _gait(10, 4, 200)  # touchdowns long before the window only count if inside it
    assert all(math.isnan(v) for v in tp.gait_phase(np.concatenate([c2[:50], np.ones(150, bool)]), 199, 0.02, window_s=1.0))


def test_flight_counts_steps_with_no_foot_down_after_the_command():
    feet = np.array([2, 2, 0, 0, 1, 0, 2, 2, 0, 0])
    assert tp.flight_s(feet, 2, 0.02, window_s=0.08) == pytest.approx(0.06)  # steps 2..5: three with none
    assert tp.flight_s(feet, 0, 0.02, window_s=0.04) == 0.0


def test_harmonic_fit_finds_a_known_phase_dependence():
    rng = np.random.default_rng(1)
    phi = rng.uniform(0, 1, 400)
    push = 1.7 + 0.2 * np.cos(2 * np.pi * (phi - 0.3)) + rng.normal(0, 0.02, phi.size)
    fit = tp.harmonic_fit(phi, push)
    assert fit["r2"] > 0.9
    assert fit["worst_phase"] == pytest.approx(0.3, abs=0.02)
    assert fit["best_phase"] == pytest.approx(0.8, abs=0.02)
    assert fit["best_m"] == pytest.approx(1.5, abs=0.02) and fit["worst_m"] == pytest.approx(1.9, abs=0.02)
    flat = tp.harmonic_fit(phi, 1.7 + rng.normal(0, 0.05, phi.size))
    assert flat["r2"] < 0.05  # noise alone explains nothing
    assert math.isnan(tp.harmonic_fit([0.1, np.nan, 0.5], [1.0, 2.0, 3.0])["r2"])  # too few turns
    clustered = np.repeat([0.56, 0.67, 0.78], 10)  # a fixed command time: a few phases only
    assert math.isnan(tp.harmonic_fit(clustered, 1.7 + 0.1 * clustered)["best_m"])


def test_binned_medians_bins_by_phase_and_leaves_nans_out():
    phi = [0.05, 0.1, 0.3, 0.9, np.nan, 0.99]
    push = [1.0, 3.0, 2.0, 5.0, 9.0, 7.0]
    assert tp.binned_medians(phi, push, 2) == [(2.0, 3), (6.0, 2)]
    assert math.isnan(tp.binned_medians([0.1], [1.0], 2)[1][0])


def _result(robot, phase, push):
    return {"robot": robot, "speed_mps": 4.5, "episodes": len(push), "falls": 0, "phase": list(phase),
            "pushout_m": list(push), "air_s": [0.0] * len(push), "feet_at_cmd": [2] * len(push), "stride_s": [0.3] * len(push)}


def test_table_pools_checkpoints_per_robot(tmp_path, capsys):
    rng = np.random.default_rng(0)
    phi = rng.uniform(0, 1, 40)
    a, b = _result("none", phi, 1.6 + 0.1 * np.cos(2 * np.pi * phi)), _result("widowx", phi, np.full(40, 2.0))
    text = tp.table([a, b, a], ["a1", "b", "a2"], bins=4)
    assert "| **none** (2 ckpt) | 0/80 |" in text and "| **widowx** (1 ckpt) | 0/40 | 2.00 |" in text
    f = tmp_path / "phase.json"
    f.write_text(json.dumps({"labels": ["a1", "b"], "results": [a, b]}))
    tp.main(["--from-json", str(f), "--bins", "2", "--plot", str(tmp_path / "p.png")])
    assert "| b | 0/40 | 2.00 |" in capsys.readouterr().out and (tmp_path / "p.png").stat().st_size > 0


def test_bad_input_is_refused(tmp_path):
    with pytest.raises(SystemExit, match="no such file"):
        tp.main(["--from-json", str(tmp_path / "missing.json")])
    (tmp_path / "x.json").write_text(json.dumps({"labels": ["a"], "results": []}))
    with pytest.raises(SystemExit, match="not a diagnose_turn_phase.py --out file"):
        tp.main(["--from-json", str(tmp_path / "x.json")])
    with pytest.raises(SystemExit, match="--spread must be >= 0"):
        tp.main([str(tmp_path), "--spread", "-0.1"])
    with pytest.raises(SystemExit, match="no such checkpoint"):
        tp.main([str(tmp_path / "nope")])


def test_measure_runs_the_evaluation_turns_of_a_shipped_policy():
    from pathlib import Path

    zoo = Path(__file__).resolve().parents[1] / "runs" / "zoo" / "turn-none"
    r = tp.measure(zoo, 3.0, 4, 0.4, 0)
    assert r["robot"] == "none" and r["episodes"] == 4 and len(r["pushout_m"]) == 4 - r["falls"]
    assert len(set(r["t_cmd_s"])) > 1 and all(3.0 - 1e-9 <= t <= 3.4 + 1e-9 for t in r["t_cmd_s"])  # spread
    ph = np.asarray(r["phase"])
    assert np.isfinite(ph).all() and ((ph >= 0) & (ph < 1)).all()  # the gait at 3 m/s has a stride
    assert all(0.1 < s < 1.0 for s in r["stride_s"]) and all(0 <= f <= 4 for f in r["feet_at_cmd"])


def test_hold_arm_needs_an_arm():
    from pathlib import Path

    zoo = Path(__file__).resolve().parents[1] / "runs" / "zoo"
    with pytest.raises(SystemExit, match="no arm actions to hold"):
        tp.measure(zoo / "turn-none", 3.0, 2, 0.4, 0, hold_arm=True)
