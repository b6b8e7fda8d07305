"""scripts/diagnose_balance_arm.py: the roll momentum the arm's motion takes up after a push."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from envtools import load_script
from omegaconf import OmegaConf

from tailwarp.eval.metrics import push_elevation_deg
from tailwarp.eval.protocols import BalanceSettings
from tailwarp.robots.assembly import build_robot, load_robot_cfg

REPO = Path(__file__).resolve().parents[1]
ba = load_script("diagnose_balance_arm")
ZOO = REPO / "runs" / "zoo"


def _state(L_total, L_arm, R=None):
    return {"R": np.eye(3) if R is None else R, "L_total": np.array(L_total, float), "L_arm": np.array(L_arm, float)}


def test_level_pushes_are_the_grid_points_near_the_horizontal_in_the_band():
    J = ba.level_pushes(30.0, (50.0, 100.0))
    size = np.linalg.norm(J, axis=1)
    assert len(J) == 80 and (J[:, 0] == 0).all()  # sideways: the grid's y-z plane
    assert (size >= 50 - 1e-9).all() and (size <= 100 + 1e-9).all()
    assert (np.abs(push_elevation_deg(J)) <= 30 + 1e-9).all()
    with_x = ba.level_pushes(30.0, (50.0, 100.0), x_axis=True)
    assert len(with_x) == 92  # session 22's `level` sector (docs/results/balance-walk-gpu-session22)
    assert sorted(j[0] for j in with_x if j[0] != 0) == [-100, -90, -80, -70, -60, -50, 50, 60, 70, 80, 90, 100]
    grid = {tuple(j) for j in BalanceSettings().impulses()}
    assert all(tuple(j) in grid for j in with_x)
    assert len(ba.level_pushes(0.0, (50.0, 100.0))) < len(J)
    picked = ba.PickedPushes(J[:3])
    assert np.array_equal(picked.impulses(), J[:3])


def test_arm_share_is_the_arms_signed_part_of_the_robots_roll_momentum_at_its_peak():
    first = _state([0, 0, 0], [0, 0, 0])
    tail = ba.push_response([first, _state([0.5, 0, 0], [0.1, 0, 0]), _state([1.0, 0.2, 0], [0.4, 0, 0])],
                            np.zeros(3), np.zeros(3))
    assert tail["arm_share"] == pytest.approx(0.4) and tail["arm_L"] == pytest.approx(0.4)
    assert tail["body_L"] == pytest.approx(0.6)  # roll only: the pitch component (0.2) is left out
    against = ba.push_response([first, _state([-1.0, 0, 0], [0.5, 0, 0])], np.zeros(3), np.zeros(3))
    assert against["arm_share"] == pytest.approx(-0.5) and against["body_L"] == pytest.approx(1.5)
    bare = ba.push_response([_state([0, 0, 0], [math.nan] * 3), _state([0.7, 0, 0], [math.nan] * 3)],
                            np.zeros(3), np.zeros(3))
    assert math.isnan(bare["arm_L"]) and math.isnan(bare["arm_share"]) and bare["body_L"] == pytest.approx(0.7)
    # the share is read where the whole robot's change peaks, not at the end nor where the arm's does
    mid = ba.push_response([first, _state([0.2, 0, 0], [0.3, 0, 0]), _state([2.0, 0, 0], [0.5, 0, 0]),
                            _state([0.4, 0, 0], [0.8, 0, 0])], np.zeros(3), np.zeros(3))
    assert mid["arm_share"] == pytest.approx(0.25) and mid["arm_L"] == pytest.approx(0.8)
    assert mid["body_L"] == pytest.approx(1.5)  # 2.0 - 0.5 at the peak; 0.4 - 0.8 = -0.4 after it


def test_arm_com_cm_is_the_arms_mean_sideways_shift_of_the_centre_of_mass_along_the_push():
    def st(y, R=None):
        return {**_state([0, 0, 0], [0, 0, 0], R), "arm_y": y}

    states = [st(0.01), st(0.0), st(-0.01)]  # the arm's weight goes 0, 1, 2 cm to the right
    to_left = ba.push_response(states, np.array([0.0, 70.0, 0.0]), np.zeros(3))
    assert to_left["arm_com_cm"] == pytest.approx(-1.0)  # against a push to the left
    assert ba.push_response(states, np.array([0.0, -70.0, 0.0]), np.zeros(3))["arm_com_cm"] == pytest.approx(1.0)
    assert math.isnan(ba.push_response(states, np.array([70.0, 0.0, 0.0]), np.zeros(3))["arm_com_cm"])
    bare = ba.push_response([_state([0, 0, 0], [math.nan] * 3)] * 2, np.array([0.0, 70.0, 0.0]), np.zeros(3))
    assert math.isnan(bare["arm_com_cm"])
    yaw = math.pi / 2  # the trunk faces world +y: its left is world -x
    R = np.array([[math.cos(yaw), -math.sin(yaw), 0], [math.sin(yaw), math.cos(yaw), 0], [0, 0, 1]])
    turned = ba.push_response([st(0.0, R), st(0.02, R)], np.array([-70.0, 0.0, 0.0]), np.zeros(3))
    assert turned["arm_com_cm"] == pytest.approx(1.0)  # with the push, to the trunk's left


def test_arm_com_lateral_is_the_arms_part_of_the_robots_centre_of_mass_in_the_trunks_frame():
    robot = build_robot(load_robot_cfg("widowx"), OmegaConf.load(REPO / "conf" / "sim" / "default.yaml"))
    probe = ba.GripProbe(robot)
    m, d = probe.m, probe.d

    def at(waist_rad, trunk_yaw=0.0):
        q = m.key_qpos[robot.nominal_key_id].copy()
        q[3:7] = [math.cos(trunk_yaw / 2), 0, 0, math.sin(trunk_yaw / 2)]
        q[robot.qpos_adr[robot.arm_ids[0]]] += waist_rad
        probe.state(q, np.zeros(m.nv), np.zeros(m.nu))
        R = d.xmat[probe.root].reshape(3, 3)
        whole = (R.T @ (d.subtree_com[probe.root] - d.xipos[probe.root]))[1]  # every body, the trunk's frame
        return ba.arm_com_lateral(probe), whole

    a0, w0 = at(0.0)
    a1, w1 = at(0.6)
    assert abs(a1 - a0) > 0.002  # turning the waist swings the arm's weight sideways, millimetres of CoM
    assert a1 - a0 == pytest.approx(w1 - w0, abs=1e-9)  # only the arm moved relative to the trunk
    assert at(0.6, trunk_yaw=1.0)[0] == pytest.approx(a1, abs=1e-9)  # the trunk's frame: its heading does not count
    bare = build_robot(load_robot_cfg("none"), OmegaConf.load(REPO / "conf" / "sim" / "default.yaml"))
    assert math.isnan(ba.arm_com_lateral(ba.GripProbe(bare)))


def test_roll_is_taken_about_the_trunks_heading_and_the_push_moment_about_the_centre_of_mass():
    yaw = math.pi / 2  # the trunk faces world +y: its roll axis is world y
    R = np.array([[math.cos(yaw), -math.sin(yaw), 0], [math.sin(yaw), math.cos(yaw), 0], [0, 0, 1]])
    first = _state([0, 0, 0], [0, 0, 0], R)
    r = ba.push_response([first, _state([1.0, 0, 0], [0, 0, 0], R)], np.zeros(3), np.zeros(3))
    assert r["body_L"] == pytest.approx(0.0, abs=1e-12)  # about world x: pitch for this trunk
    # a 50 N·s push to the trunk's left (world −x) at a trunk centre of mass 0.1 m above the robot's
    r = ba.push_response([first], np.array([-50.0, 0, 0]), np.array([0, 0, 0.1]))
    assert r["push_L"] == pytest.approx(5.0)
    assert ba.push_response([first], np.array([-50.0, 0, 0]), np.zeros(3))["push_L"] == 0.0
    assert r["roll_deg"] == pytest.approx(0.0, abs=1e-9)


def test_the_shipped_walking_widowx_policy_moves_its_arm_after_a_push():
    folder = ZOO / "balance-widowx"
    sideways = np.array([[0.0, 100.0, 0.0], [0.0, -90.0, 0.0]])
    fore_aft = np.array([[100.0, 0.0, 0.0]])
    r = ba.measure(folder, np.vstack([sideways, fore_aft]), after_s=0.3)
    assert r["pushes"] == 3 and r["robot"] == "widowx" and len(r["survived"]) == 3 and r["seed"] == 0
    assert all(a > 0.05 for a in r["arm_L"][:2])  # the moving arm carries roll momentum after a sideways push
    assert all(b > 0 for b in r["body_L"]) and all(0 <= d <= 180 for d in r["roll_deg"])
    # the push acts at the trunk's centre of mass, 2-3 cm below the arm robot's: a sideways push rolls
    # it (|J| x lever ~ 100 x 0.026 N·m·s), a fore-aft one has no roll moment
    assert 1.0 < r["push_L"][0] < 4.0 and r["push_L"][2] < 0.1 * r["push_L"][0]
    assert all(math.isfinite(s) for s in r["arm_share"][:2])
    assert all(math.isfinite(c) and abs(c) < 5.0 for c in r["arm_com_cm"][:2]) and math.isnan(r["arm_com_cm"][2])
    quiet = r["no_push"]  # the extra world without a push: the gait's own swing, smaller than a push's
    assert quiet["survived"] is True  # and it walks on
    assert 0 <= quiet["body_L"] < max(r["body_L"][:2]) and 0 <= quiet["arm_L"] < max(r["arm_L"][:2])
    assert "| balance-widowx | widowx | 3 |" in ba.table([r], ["balance-widowx"])


def test_from_json_prints_the_table_and_draws_the_figure(tmp_path, capsys):
    import json

    def result(robot, arm, survived):
        n = len(survived)
        return {"checkpoint": "x", "robot": robot, "pushes": n, "survived": survived, "arm_L": arm,
                "body_L": [1.0] * n, "push_L": [2.0] * n, "roll_deg": [10.0, 40.0][:n], "arm_share": arm}

    f = tmp_path / "a.json"
    f.write_text(json.dumps({"labels": ["wx", "bare"], "results": [
        result("widowx", [0.2, 0.6], [True, False]), result("none", [None, None], [True, True])]}))
    png = tmp_path / "fig.png"
    ba.main(["--from-json", str(f), "--plot", str(png)])
    out = capsys.readouterr().out
    assert "| wx | widowx | 2 | 1 (50%) | 0.40 / 0.20 / 0.60 |" in out
    assert "| bare | none | 2 | 2 (100%) | nan / nan / nan |" in out
    assert png.stat().st_size > 10_000
    with pytest.raises(SystemExit):
        ba.main(["--from-json", str(tmp_path / "missing.json")])


def test_paired_counts_the_pushes_one_policy_survived_and_the_other_did_not():
    def r(flags):
        return {"pushes": len(flags), "survived": flags}

    a, b = r([True] * 10 + [False] * 5), r([False] * 10 + [False] * 5)
    assert ba.paired(a, b)[:2] == (10, 0)
    assert ba.paired(a, b)[2] == pytest.approx(2 / 2**10)  # all ten discordant pushes one way
    assert ba.paired(a, a) == (0, 0, 1.0)
    only = ba.paired(r([True, True, False, True]), r([False, True, True, True]))
    assert only == (1, 1, 1.0)
    assert ba.paired(r([True] * 14 + [False] * 5), r([False] * 14 + [True] * 5))[2] == pytest.approx(0.0636, abs=1e-4)
    with pytest.raises(ValueError, match="same grid"):
        ba.paired(r([True]), r([True, False]))


def test_the_table_flags_a_no_push_world_that_fell():
    r = {"robot": "widowx", "pushes": 1, "survived": [True], "arm_L": [0.1], "body_L": [1.0], "push_L": [2.0],
         "roll_deg": [5.0], "arm_share": [0.1], "arm_com_cm": [-0.2], "no_push": {"arm_L": 0.0, "body_L": 0.1}}
    assert "(fell)" not in ba.table([{**r, "no_push": {**r["no_push"], "survived": True}}], ["a"])
    assert ba.table([{**r, "no_push": {**r["no_push"], "survived": False}}], ["a"]).endswith("0.00 / 0.10 (fell) |")
    assert "| -0.20 / -0.20 / nan |" in ba.table([r], ["a"])  # arm_com_cm: all / survived / lost


def test_pooled_seeds_line_the_pushes_up_seed_after_seed():
    def one(seed, survived, quiet_walks=True):
        n = len(survived)
        return {"checkpoint": "x", "robot": "widowx", "seed": seed, "pushes": n, "survived": survived,
                **{k: [float(seed)] * n for k in ba.KEYS},
                "no_push": {"arm_L": 0.1 * (seed + 1), "body_L": 0.2, "survived": quiet_walks}}

    r = ba.pooled([one(0, [True, False]), one(1, [False, False], quiet_walks=False)])
    assert r["pushes"] == 4 and r["seed"] == [0, 1] and r["survived"] == [True, False, False, False]
    assert r["arm_L"] == [0.0, 0.0, 1.0, 1.0]
    assert r["no_push"]["arm_L"] == pytest.approx(0.15) and r["no_push"]["survived"] is False
    single = one(0, [True])
    assert ba.pooled([single]) is single
    assert ba.paired(r, ba.pooled([one(0, [True, True]), one(1, [True, False])]))[:2] == (0, 2)
