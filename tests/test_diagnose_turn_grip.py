"""scripts/diagnose_turn_grip.py: the feet's contact forces and the arm's angular momentum in a turn."""

from __future__ import annotations

import math
from pathlib import Path

import mujoco
import numpy as np
import pytest
from envtools import load_script
from omegaconf import OmegaConf

from tailwarp.robots.assembly import build_robot, load_robot_cfg

REPO = Path(__file__).resolve().parents[1]
tg = load_script("diagnose_turn_grip")
ZOO = REPO / "runs" / "zoo"


@pytest.fixture(scope="module")
def widowx():
    return build_robot(load_robot_cfg("widowx"), OmegaConf.load(REPO / "conf" / "sim" / "default.yaml"))


def _settled(robot, seconds=1.0):
    """A C MuJoCo state of ``robot`` standing still on its nominal pose's PD targets."""
    m = robot.mjm
    d = mujoco.MjData(m)
    mujoco.mj_resetDataKeyframe(m, d, robot.nominal_key_id)
    for _ in range(round(seconds / m.opt.timestep)):
        mujoco.mj_step(m, d)
    return m, d


def test_wrong_velocity_keeps_all_but_forward_motion_along_the_heading():
    h = math.radians(135)
    u = np.array([math.cos(h), math.sin(h)])
    assert np.allclose(tg.wrong_velocity(2.0 * u, h), 0.0)  # on the path
    assert np.allclose(tg.wrong_velocity(-2.0 * u, h), -2.0 * u)  # backward: all wrong
    side = np.array([-u[1], u[0]])
    assert np.allclose(tg.wrong_velocity(u + 3 * side, h), 3 * side)
    assert np.allclose(tg.wrong_velocity(np.array([4.5, 0.0]), h), [4.5, 0.0])  # the run-up at 135°: all wrong


def test_standing_robot_carries_its_weight_on_its_feet_inside_the_cone(widowx):
    m, d = _settled(widowx)
    probe = tg.GripProbe(widowx)
    s = probe.state(d.qpos.copy(), d.qvel.copy(), d.ctrl.copy())
    assert len(s["feet"]) == 4 and s["other_n"] == 0.0
    assert all(f[2] > 0 for f, _, _ in s["feet"])  # the floor pushes the robot up
    weight = probe.mass * 9.81
    assert sum(f[2] for f, _, _ in s["feet"]) == pytest.approx(weight, rel=0.03)
    assert probe.mass == pytest.approx(float(m.body_mass.sum()), rel=1e-6) and probe.mu == pytest.approx(0.8)
    row = tg.episode_grip([s, s], heading=0.0, mass=probe.mass, mu=probe.mu)
    assert row["load"] == pytest.approx(1.0, abs=0.03) and row["feet"] == 4.0
    assert row["grip"] < 0.05 and row["at_cone"] == 0.0  # standing: no friction used
    assert row["arm_L_roll"] == 0.0 and row["body_L_pitch"] == 0.0  # no change from the first state
    assert np.abs(s["L_total"]).max() < 0.01 and np.abs(s["L_arm"]).max() < 0.01


def test_sliding_robot_pushes_at_the_cone_against_its_motion(widowx):
    """A robot thrown backward at 2 m/s: its feet slide, so the floor's friction is at the cone's edge and
    points against the motion: grip and useful near 1, useful's sign set by the wrong velocity."""
    m, d = _settled(widowx)
    d.qvel[0] = -2.0  # world −x: backward (the trunk faces +x)
    for _ in range(3):
        mujoco.mj_step(m, d)
    probe = tg.GripProbe(widowx)
    s = probe.state(d.qpos.copy(), d.qvel.copy(), d.ctrl.copy())
    assert len(s["feet"]) == 4 and all(f[0] > 0 for f, _, _ in s["feet"])  # friction on each foot along +x
    row = tg.episode_grip([s], heading=math.pi / 2, mass=probe.mass, mu=probe.mu)  # commanded +y: −x is all wrong
    assert row["at_cone"] == 1.0 and row["grip"] > 0.95
    assert row["useful"] == pytest.approx(row["grip"], rel=0.02)  # all of it against the slide
    # commanded along −x the slide is the path: nothing is wrong, nothing counts as useful
    assert tg.episode_grip([s], heading=math.pi, mass=probe.mass, mu=probe.mu)["useful"] == pytest.approx(0.0, abs=0.01)
    # commanded along +x the whole slide is backward, wrong: the same as across it
    assert tg.episode_grip([s], heading=0.0, mass=probe.mass, mu=probe.mu)["useful"] == pytest.approx(row["useful"])


def test_arm_angular_momentum_is_what_its_joint_motion_carries(widowx):
    m, d = _settled(widowx)
    probe = tg.GripProbe(widowx)
    qv = np.zeros(m.nv)
    qv[3] = 2.0  # the whole robot rolling, the arm carried rigidly
    s = probe.state(d.qpos.copy(), qv, d.ctrl.copy())
    assert abs(s["L_total"][0]) > 0.1 and np.abs(s["L_arm"]).max() < 1e-9
    qv = np.zeros(m.nv)
    waist = int(widowx.dof_adr[widowx.arm_ids[0]])
    qv[waist] = 3.0  # the arm's waist swinging about the vertical
    s = probe.state(d.qpos.copy(), qv, d.ctrl.copy())
    assert s["L_arm"][2] > 0.01 and np.allclose(s["L_arm"], s["L_total"], atol=1e-9)  # all of it the arm's


def test_angular_momentum_changes_are_taken_in_the_heading_frame_and_split_arm_from_body():
    R = np.eye(3)
    feet = [(np.array([0.0, 0.0, 100.0]), 100.0, 0.0)]
    base = {"feet": feet, "other_n": 0.0, "R": R, "vel": np.zeros(2)}
    s0 = dict(base, L_total=np.zeros(3), L_arm=np.zeros(3))
    s1 = dict(base, L_total=np.array([0.0, 0.0, 0.0]), L_arm=np.array([0.3, -0.1, 0.0]))  # the arm took it up
    row = tg.episode_grip([s0, s1], heading=0.0, mass=10.0, mu=0.8)
    assert row["arm_L_roll"] == pytest.approx(0.3) and row["arm_L_pitch"] == pytest.approx(0.1)
    assert row["body_L_roll"] == pytest.approx(0.3) and row["body_L_pitch"] == pytest.approx(0.1)  # equal, opposite
    yawed = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])  # trunk facing world +y
    s0y, s1y = dict(s0, R=yawed), dict(s1, R=yawed)
    row = tg.episode_grip([s0y, s1y], heading=0.0, mass=10.0, mu=0.8)
    assert row["arm_L_roll"] == pytest.approx(0.1) and row["arm_L_pitch"] == pytest.approx(0.3)
    bare = [dict(s, L_arm=np.full(3, np.nan)) for s in (s0, s1)]
    row = tg.episode_grip(bare, heading=0.0, mass=10.0, mu=0.8)
    assert math.isnan(row["arm_L_roll"]) and row["body_L_roll"] == 0.0


@pytest.mark.skipif(not (ZOO / "turn-widowx" / "policy.pt").is_file(), reason="no shipped turn policies")
def test_shipped_turn_policies_measure_in_range():
    for robot in ("widowx", "none"):
        r = tg.measure(ZOO / f"turn-{robot}", 4.5, 2)
        assert r["episodes"] == 2 and len(r["load"]) == 2 - r["falls"]
        for i in range(len(r["load"])):
            assert 0.5 < r["load"][i] < 1.5 and 0.0 < r["grip"][i] <= 1.05 and -1.05 <= r["useful"][i] <= r["grip"][i]
            assert 0.0 <= r["at_cone"][i] <= 1.0 and 0.0 < r["feet"][i] <= 4.0 and 0.0 < r["roll_deg"][i] < 90.0
            assert math.isfinite(r["arm_L_roll"][i]) == (robot == "widowx") and r["body_L_roll"][i] > 0.0


def test_outward_roll_is_signed_by_the_turn_direction():
    a = math.radians(10)
    rolled = np.array([[1.0, 0.0, 0.0], [0.0, math.cos(a), -math.sin(a)], [0.0, math.sin(a), math.cos(a)]])
    assert tg.roll_pitch_deg(rolled) == pytest.approx((10.0, 0.0))  # + roll: the left side up
    feet = [(np.array([0.0, 0.0, 100.0]), 100.0, 0.0)]
    s = {"feet": feet, "other_n": 0.0, "R": rolled, "vel": np.zeros(2), "L_total": np.zeros(3), "L_arm": np.zeros(3)}
    left = tg.episode_grip([s], heading=0.0, mass=10.0, mu=0.8, turn_sign=1.0)
    right = tg.episode_grip([s], heading=0.0, mass=10.0, mu=0.8, turn_sign=-1.0)
    assert left["roll_out_deg"] == pytest.approx(10.0) and right["roll_out_deg"] == pytest.approx(-10.0)
    assert left["roll_deg"] == right["roll_deg"] == pytest.approx(10.0)


def _row(robot, push, useful):
    n = len(push)
    row = {k: [0.5] * n for k in tg.KEYS}
    row.update(checkpoint=f"{robot}.pt", robot=robot, speed_mps=4.5, episodes=n, falls=0, pushout_m=list(push),
               useful=list(useful))
    if robot == "none":
        row["arm_L_roll"] = row["arm_L_pitch"] = [math.nan] * n
    return row


def test_from_json_pools_earlier_rows_and_ranks_each_measure_against_the_push_out(tmp_path, capsys):
    import json

    a = {"labels": ["n1"], "results": [_row("none", [1.6, 1.7, 1.8], [0.6, 0.5, 0.4])]}
    b = {"labels": ["w1", "w2"], "results": [_row("widowx", [1.9, 2.0, 2.1], [0.3, 0.2, 0.1]),
                                             _row("widowx", [1.5, 1.4, 1.3], [0.7, 0.8, 0.9])]}
    (tmp_path / "a.json").write_text(json.dumps(a))
    (tmp_path / "b.json").write_text(json.dumps(b))
    tg.main(["--from-json", str(tmp_path / "a.json"), str(tmp_path / "b.json"), "--plot", str(tmp_path / "g.png")])
    out = capsys.readouterr().out
    assert (tmp_path / "g.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and f"wrote {tmp_path / 'g.png'}" in out
    assert "| n1 | 0/3 | 1.70 |" in out and "| w2 | 0/3 | 1.40 |" in out
    assert "- useful: checkpoints -1.00 (n=3), turns -1.00 (n=9)" in out  # more useful friction: less push-out
    assert "- arm_L_roll: checkpoints +nan (n=2), turns +nan (n=6)" in out  # constant: no rank; the bare row has none
    assert "- none (1 checkpoints, 3 turns, median push-out 1.70 m)" in out
    assert "- widowx (2 checkpoints, 6 turns, median push-out 1.70 m): " in out and "useful 0.50 (-1.00)" in out
    with pytest.raises(SystemExit, match="no such file"):
        tg.main(["--from-json", str(tmp_path / "missing.json")])
    with pytest.raises(SystemExit, match="give no checkpoints"):
        tg.main([str(ZOO / "turn-none"), "--from-json", str(tmp_path / "a.json")])
    (tmp_path / "bad.json").write_text(json.dumps([1, 2]))
    with pytest.raises(SystemExit, match="not a diagnose_turn_grip.py --out file"):
        tg.main(["--from-json", str(tmp_path / "bad.json")])
    with pytest.raises(SystemExit, match="give checkpoints"):
        tg.main([])


def test_profile_follows_the_braking_force_and_the_feet_step_by_step(tmp_path, capsys):
    """episode_grip keeps each step's force against the wrong velocity / (μ m g) and its feet; profiles
    averages them per robot over the turns that reach each step; --profile tabulates and draws them and
    refuses results measured without profiles."""
    import json

    mass, mu, g = 10.0, 0.8, 9.81
    wrong = {"other_n": 0.0, "R": np.eye(3), "vel": np.array([2.0, 0.0]), "L_total": np.zeros(3), "L_arm": np.zeros(3)}
    push = lambda fx, n_feet: dict(wrong, feet=[(np.array([fx / n_feet, 0.0, mass * g / n_feet]), mass * g / n_feet, 0.0)] * n_feet)  # noqa: E731
    air = dict(wrong, feet=[])
    row = tg.episode_grip([air, push(-0.5 * mu * mass * g, 2), push(-mu * mass * g, 1)], heading=math.pi / 2, mass=mass, mu=mu)
    assert row["brake_profile"] == pytest.approx([0.0, 0.5, 1.0]) and row["feet_profile"] == [0, 2, 1]
    short = tg.episode_grip([push(-0.2 * mu * mass * g, 4)], heading=math.pi / 2, mass=mass, mu=mu)
    base = _row("widowx", [1.8, 1.9], [0.5, 0.5])
    base.update(step_s=0.02, brake_profile=[row["brake_profile"], short["brake_profile"]],
                feet_profile=[row["feet_profile"], short["feet_profile"]])
    prof = tg.profiles([base, _row("none", [1.7], [0.5])])  # the bare row has no profiles: left out
    assert list(prof) == ["widowx"]
    p = prof["widowx"]
    assert p["turns"].tolist() == [2, 1, 1] and p["brake"] == pytest.approx([0.1, 0.5, 1.0]) and p["feet"] == pytest.approx([2.0, 2.0, 1.0])
    (tmp_path / "a.json").write_text(json.dumps({"labels": ["w"], "results": [base]}))
    tg.main(["--from-json", str(tmp_path / "a.json"), "--profile", str(tmp_path / "p.png")])
    out = capsys.readouterr().out
    assert "| 0.00 | 0.10 / 2.0 (2) |" in out and "| 0.04 | 1.00 / 1.0 (1) |" in out and "| 0.08 | – |" in out
    assert (tmp_path / "p.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    (tmp_path / "old.json").write_text(json.dumps({"labels": ["n"], "results": [_row("none", [1.7], [0.5])]}))
    with pytest.raises(SystemExit, match="none of these results has per-step profiles"):
        tg.main(["--from-json", str(tmp_path / "old.json"), "--profile", str(tmp_path / "q.png")])
