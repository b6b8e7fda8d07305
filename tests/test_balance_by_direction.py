"""Balance survival by push direction (tailwarp.eval.metrics.survival_by_direction) and
scripts/balance_by_direction.py, on hand-built grids: no simulator."""

from __future__ import annotations

import json

import numpy as np
import pytest

import tailwarp.eval.metrics as M
from envtools import load_script

bd = load_script("balance_by_direction")

# four pushes in the training region: level (sideways, and 20° up), straight up, 45° down; one weak push
J = np.array([[0.0, 60.0, 0.0], [0.0, 75.0, 27.3], [0.0, 0.0, 80.0], [0.0, -50.0, -50.0], [0.0, 10.0, 0.0]])
S = np.array([True, False, False, True, True])


def test_pushes_fall_in_the_sector_of_their_elevation():
    assert M.push_elevation_deg(J)[:4] == pytest.approx([0.0, 20.0, 90.0, -45.0], abs=0.01)
    assert M.survival_by_direction(J, S) == {"level": {"rate": 0.5, "points": 2}, "up": {"rate": 0.0, "points": 1},
                                             "down": {"rate": 1.0, "points": 1}}
    # the weak push counts only over the whole grid; a narrower level band moves the 20° push to `up`
    assert M.survival_by_direction(J, S, region_Ns=None)["level"] == {"rate": 2 / 3, "points": 3}
    assert M.survival_by_direction(J, S, level_deg=10.0)["up"] == {"rate": 0.0, "points": 2}
    # a direction without points is left out; no push has no direction
    assert set(M.survival_by_direction(J[:2], S[:2])) == {"level"}
    assert M.survival_by_direction(np.zeros((1, 3)), [True], region_Ns=None) == {}


def test_bad_input_is_refused():
    with pytest.raises(ValueError, match="5 impulses but 4 survival flags"):
        M.survival_by_direction(J, S[:4])
    with pytest.raises(ValueError, match="level_deg"):
        M.survival_by_direction(J, S, level_deg=90.0)


def test_a_push_straight_up_throws_a_free_body():
    # 10 kg, 50 N·s over 0.1 s: 500 N against 98.1 N of weight, 4.019 m/s at the end of the pulse,
    # 0.201 m risen during it and 0.823 m after it
    dv, rise = bd.straight_up(10.0, 50.0, 0.1)
    assert dv == pytest.approx(4.019, abs=1e-3)
    assert rise == pytest.approx(1.024, abs=1e-3)
    assert bd.straight_up(10.0, 5.0, 0.1) == (0.0, 0.0)  # less than gravity takes over the pulse: no lift
    # the arm's mass makes the WidowX robot heavier, so the same push throws it less high
    assert bd.robot_mass_kg("widowx") > bd.robot_mass_kg("none") > 5.0


def test_the_script_tables_every_checkpoint_of_an_evaluation(tmp_path, capsys):
    grid = [{"impulse_Ns": list(j), "survived": bool(s)} for j, s in zip(J.tolist(), S)]
    for label in ("none", "widowx"):
        (tmp_path / "ev" / label).mkdir(parents=True)
        (tmp_path / "ev" / label / "metrics.json").write_text(json.dumps({"task": "balance", "robot": label, "grid": grid}))
    assert bd.main([str(tmp_path / "ev"), "--out", str(tmp_path / "t.md")]) == 0
    out = capsys.readouterr().out
    assert out == (tmp_path / "t.md").read_text()
    assert "| none | none | 60.0 % | 50.0 % (2) | 0.0 % (1) | 100.0 % (1) |" in out
    assert out.count("m/s; ") == 6  # straight-up pushes of 50 / 75 / 100 N·s for both robots
    assert out.count("| 0.1 s | ") == 2  # the balance task's pulse by default
    assert bd.main([str(tmp_path / "ev"), "--pulse-s", "0.3"]) == 0
    assert capsys.readouterr().out.count("| 0.3 s | ") == 2
    # an evaluation run with another pulse says so in its metrics.json, and the table follows it
    (tmp_path / "ev5" / "none").mkdir(parents=True)
    (tmp_path / "ev5" / "none" / "metrics.json").write_text(json.dumps(
        {"task": "balance", "robot": "none", "grid": grid, "impulse_pulse_s": 0.5}))
    assert bd.main([str(tmp_path / "ev"), str(tmp_path / "ev5")]) == 0
    out = capsys.readouterr().out
    assert out.count("| 0.1 s | ") == 2 and out.count("| 0.5 s | ") == 1
    with pytest.raises(ValueError, match="--pulse-s must be positive"):
        bd.main([str(tmp_path / "ev"), "--pulse-s", "0"])


def test_the_script_names_what_it_cannot_read(tmp_path):
    with pytest.raises(FileNotFoundError, match="no metrics.json"):
        bd.main([str(tmp_path)])
    (tmp_path / "turn").mkdir()
    (tmp_path / "turn" / "metrics.json").write_text(json.dumps({"task": "turn"}))
    with pytest.raises(ValueError, match="not a balance evaluation"):
        bd.main([str(tmp_path / "turn")])
