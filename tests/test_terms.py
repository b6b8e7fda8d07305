"""Reward, observation and termination terms against hand-built states (no simulator)."""

from __future__ import annotations

import math

import pytest
import torch
from omegaconf import OmegaConf

from envtools import fake_env
from tailwarp.managers import RewardManager, TermConfigError, TerminationManager
from tailwarp.terms import get_term

GENERAL = OmegaConf.load(__import__("pathlib").Path(__file__).resolve().parents[1] / "conf/task/general_constraints/paper.yaml")


def r(name, env, **p):
    return get_term("reward", name)(env, **p)


def test_general_constraint_terms_and_multiplicative_total_by_hand():
    env = fake_env(n=2)
    env.state.joint_pos[0, 0] = 0.5  # leg joint off nominal by 0.5
    env.state.joint_pos[0, 14] = 2.0  # arm joint: not in r_p (legs only)
    env.state.joint_vel[0, :] = 1.0  # ‖ṗ‖² = 18
    env.state.torque[0, 1] = 3.0  # ‖τ‖² = 9
    env.q_des[0, 2] = 0.2  # ‖Δq_des‖² = 0.04
    assert r("joint_pos_deviation", env)[0].item() == pytest.approx(0.25)
    assert r("joint_vel_sq", env)[0].item() == pytest.approx(18.0)
    assert r("torque_sq", env)[0].item() == pytest.approx(9.0)
    assert r("action_smoothness", env)[0].item() == pytest.approx(0.04)

    cfg = OmegaConf.create({
        "reward_factor": 0.02, "general": GENERAL,
        "objective": {"lin_vel": {"fn": "lin_vel_tracking", "k": 2.0}},
    })
    mgr = RewardManager(env, cfg, ["run"])
    total = mgr.compute(torch.ones(2, 1))
    r_neg = -4.0 * 0.25 - 0.005 * 18.0 - 0.002 * 9.0 - 4.0 * 0.04
    r_pos = 2.0 * 1.0  # zero velocity error → exp(0) = 1
    assert total[0].item() == pytest.approx(r_pos * math.exp(0.02 * r_neg), rel=1e-6)
    assert total[1].item() == pytest.approx(2.0)  # world 1 is at the nominal, at rest
    assert mgr.names == ["joint_position", "joint_velocity", "torque", "smoothness", "lin_vel"]
    assert mgr.episode_sums[0, 0].item() == pytest.approx(-1.0)  # k_p · 0.25 summed per episode


def test_objective_terms_known_values():
    env = fake_env(n=2)
    env.commands.vx[:] = 3.0
    env.state.base_lin_vel_w[:, 0] = torch.tensor([3.0, 2.0])
    assert r("lin_vel_tracking", env).tolist() == pytest.approx([1.0, math.exp(-1.0)])
    assert r("lin_vel_tracking", env, scale=5.0)[1].item() == pytest.approx(math.exp(-5.0))
    # speeds are measured in the commanded-heading frame: heading 90° and velocity along world y
    env.commands.heading[:] = math.pi / 2
    env.state.base_lin_vel_w[:] = torch.tensor([0.0, 3.0, 0.0])
    assert r("lin_vel_tracking", env)[0].item() == pytest.approx(1.0, abs=1e-6)

    env = fake_env(n=2)
    env.commands.heading[:] = torch.tensor([0.5, -3.0])
    env.state.base_yaw[:] = torch.tensor([0.0, 3.0])  # wrapped error 2π − 6 ≈ 0.283
    expect = [math.exp(-2.5 * 0.5), math.exp(-2.5 * (2 * math.pi - 6.0))]
    assert r("heading_tracking", env).tolist() == pytest.approx(expect, rel=1e-5)

    env.state.tilt_rad[:] = torch.tensor([0.0, 1.0])
    assert r("upright", env).tolist() == pytest.approx([1.0, math.exp(-2.5)])
    env.state.tilt_rad[:] = torch.tensor([0.0, 2.0])
    assert r("upright", env)[1].item() == pytest.approx(math.exp(-10.0))
    assert r("upright", env, power=1.0)[1].item() == pytest.approx(math.exp(-5.0))
    env.state.base_pos_w[:, 2] = torch.tensor([0.28, 0.18])
    assert r("base_height", env).tolist() == pytest.approx([1.0, math.exp(-1.0)], rel=1e-5)


def test_yaw_rate_forms():
    env = fake_env(n=3)
    env.commands.heading[:] = 1.0  # turning left is toward the command
    env.state.base_ang_vel_b[:, 2] = torch.tensor([0.0, 4.0, -2.0])
    paper = r("yaw_rate", env, form="paper")
    assert paper.tolist() == pytest.approx([3 - 12.0, 3 - 12 * math.exp(-2.0), 3 - 12 * math.exp(1.0)], rel=1e-5)
    assert r("yaw_rate", env, form="clipped").tolist() == pytest.approx([0.0, 3 - 12 * math.exp(-2.0), 0.0], rel=1e-5)
    assert r("yaw_rate", env, form="saturating").tolist() == pytest.approx([0.0, 3 * (1 - math.exp(-2.0)), 0.0], rel=1e-5)
    with pytest.raises(ValueError, match="form"):
        r("yaw_rate", env, form="nope")


def test_foot_air_time_literal_reading():
    env = fake_env(n=1)
    env.feet.stance_time[0] = torch.tensor([0.1, 0.22, 0.3, 0.0])
    env.feet.air_time[0] = torch.tensor([0.0, 0.0, 0.0, 0.24])
    # phases: 0.1 → 0.2 (floor), 0.22 → 0.22, 0.3 → 0 (too long), 0.24 → 0.24
    assert r("foot_air_time", env).item() == pytest.approx(0.2 + 0.22 + 0.24)


def test_constraint_terms_known_values():
    env = fake_env(n=1)
    env.state.foot_pos_w[0, :, 2] = torch.tensor([0.02, 0.10, 0.05, 0.02])  # sphere centres
    env.state.foot_contact[0] = torch.tensor([True, False, False, True])
    # swing feet 1, 2: bottoms at 0.08 and 0.03 against 0.06
    assert r("foot_clearance", env, height_m=0.06).item() == pytest.approx(0.02**2 + 0.03**2)
    all_feet = r("foot_clearance", env, height_m=0.0, swing_only=False).item()
    assert all_feet == pytest.approx(0.08**2 + 0.03**2)
    env.state.base_lin_vel_w[0, 2] = -0.5
    assert r("base_vertical_vel_sq", env).item() == pytest.approx(0.25)
    env.state.tilt_rad[0] = 0.3
    assert r("tilt_sq", env).item() == pytest.approx(0.09)
    env.state.joint_pos[0, 12:] = 0.1
    assert r("arm_pos_deviation", env).item() == pytest.approx(6 * 0.01)
    assert r("arm_pos_deviation", fake_env(n=1, nu=12, arm=False)).item() == 0.0


def test_section_coefficients_run_and_turn():
    """Table II: the orientation constraint counts in the run section only, yaw rate in turn only."""
    env = fake_env(n=2)
    env.state.tilt_rad[:] = 0.2
    env.commands.heading[:] = 1.0
    env.state.base_ang_vel_b[:, 2] = 2.0
    cfg = OmegaConf.create({
        "reward_factor": 0.02,
        "objective": {"heading": {"fn": "heading_tracking", "k": {"run": 4.5, "turn": 4.5}},
                      "yaw_rate": {"fn": "yaw_rate", "k": {"run": 0.0, "turn": 3.0}}},
        "constraint": {"orientation": {"fn": "tilt_sq", "k": {"run": -100.0, "turn": 0.0}}},
    })
    mgr = RewardManager(env, cfg, ["run", "turn"])
    masks = torch.tensor([[1.0, 0.0], [0.0, 1.0]])  # world 0 runs, world 1 turns
    total = mgr.compute(masks)
    head = 4.5 * math.exp(-2.5)
    yaw = 3.0 * 3.0 * (1 - math.exp(-1.0))
    assert total[0].item() == pytest.approx(head * math.exp(0.02 * -100 * 0.04), rel=1e-5)
    assert total[1].item() == pytest.approx(head + yaw, rel=1e-5)


def test_reward_config_errors_name_the_term():
    env = fake_env()
    bad = OmegaConf.create({"reward_factor": 0.02, "objective": {"lin_vel": {"fn": "lin_vel_tracking", "k": {"rnu": 1.0}}}})
    with pytest.raises(TermConfigError, match=r"lin_vel.*rnu"):
        RewardManager(env, bad, ["run", "turn"])
    unknown = OmegaConf.create({"reward_factor": 0.02, "objective": {"x": {"fn": "no_such_term", "k": 1.0}}})
    with pytest.raises(KeyError, match="no_such_term"):
        RewardManager(env, unknown, ["run"])
    off = OmegaConf.create({"reward_factor": 0.02, "objective": {"x": {"fn": "no_such_term", "k": None}}})
    assert RewardManager(env, off, ["run"]).names == []  # a disabled term is never looked up or evaluated


@pytest.mark.parametrize(
    "rule, params, setter, inside, outside",
    [
        ("tilt_beyond", {"max_deg": 60.0}, lambda e, v: e.state.tilt_rad.fill_(math.radians(v)), 59.9, 60.1),
        ("base_below", {"min_height_m": 0.12}, lambda e, v: e.state.base_pos_w[:, 2].fill_(v), 0.121, 0.119),
        ("constraint_exceeds", {"term": "action_smoothness", "limit": 2.0}, lambda e, v: e.q_des[:, 0].fill_(math.sqrt(v)), 1.99, 2.01),
        ("constraint_exceeds", {"term": "torque_sq", "limit": 180.0, "params": {"joints": "legs"}}, lambda e, v: e.state.torque[:, 0].fill_(math.sqrt(v)), 179.9, 180.1),
        ("constraint_exceeds", {"term": "joint_pos_deviation", "limit": 5.0}, lambda e, v: e.state.joint_pos[:, 3].fill_(math.sqrt(v)), 4.99, 5.01),
        ("episode_time_out", {}, lambda e, v: e.episode_length_buf.fill_(int(v)), 99, 100),
    ],
)
def test_termination_fires_exactly_beyond_its_limit(rule, params, setter, inside, outside):
    fn = get_term("termination", rule)
    env = fake_env(n=1)
    setter(env, inside)
    assert not fn(env, **params).item()
    setter(env, outside)
    assert fn(env, **params).item()


def test_nonfoot_contact_rule_and_manager_penalty_and_time_outs():
    env = fake_env(n=3)
    env.state.nonfoot_contact[:] = torch.tensor([False, True, False])
    env.episode_length_buf[:] = torch.tensor([100, 100, 5])
    cfg = OmegaConf.create({
        "time_out": {"fn": "episode_time_out", "time_out": True},
        "body_contact": {"fn": "nonfoot_ground_contact", "penalty": -20.0},
        "tilt": None,
    })
    mgr = TerminationManager(env, cfg)
    failed, time_outs, penalty, fired = mgr.compute()
    assert mgr.names == ["time_out", "body_contact"]
    assert failed.tolist() == [False, True, False]
    assert time_outs.tolist() == [True, False, False]  # world 1 failed at the limit: a failure, not a time-out
    assert penalty.tolist() == [0.0, -20.0, 0.0]


def test_termination_rule_limited_to_sections_fires_only_there():
    env = fake_env(n=3)
    env.state.nonfoot_contact[:] = True
    cfg = OmegaConf.create({"anywhere": {"fn": "nonfoot_ground_contact", "penalty": -1.0},
                            "in_air": {"fn": "nonfoot_ground_contact", "penalty": -20.0, "sections": ["air"]}})
    mgr = TerminationManager(env, cfg, ["air", "ground"])
    masks = torch.tensor([[1.0, 0.0], [0.0, 1.0], [1.0, 0.0]])  # worlds 0 and 2 in the air
    _, _, penalty, fired = mgr.compute(masks)
    assert fired[:, 0].tolist() == [True, True, True] and fired[:, 1].tolist() == [True, False, True]
    assert penalty.tolist() == [-21.0, -1.0, -21.0]
    with pytest.raises(ValueError, match="pass the section masks"):
        mgr.compute()
    with pytest.raises(TermConfigError, match=r"in_air.sections names \['airr'\]; this task's sections are \['air', 'ground'\]"):
        TerminationManager(env, OmegaConf.create({"in_air": {"fn": "nonfoot_ground_contact", "sections": ["airr"]}}),
                           ["air", "ground"])


def test_observation_terms_shapes_and_frames():
    env = fake_env(n=2)
    env.joint_pos_hist = [torch.ones(2, 18), 2 * torch.ones(2, 18)]
    env.commands.vx[:] = 2.0
    env.commands.heading[:] = 3.0
    env.state.base_yaw[:] = -3.0
    env.state.body_x_w = env.state.rot[:, :, 0]
    env.state.body_z_w = env.state.rot[:, :, 2]
    obs = lambda name: get_term("observation", name)(env)  # noqa: E731
    assert obs("joint_pos_history").shape == (2, 36)
    assert obs("joint_pos_history")[0, 20].item() == 2.0
    assert obs("base_orientation")[0].tolist() == [1.0, 0.0, 0.0, 0.0, 0.0, 1.0]
    cmd = obs("velocity_heading_command")
    assert cmd[0, 0].item() == 2.0
    assert cmd[0, 2].item() == pytest.approx(6.0 - 2 * math.pi, abs=1e-5)  # heading error wrapped


def test_observation_noise_only_on_the_policy_group():
    from tailwarp.managers import ObservationManager

    env = fake_env(n=64)
    env.state.joint_vel[:] = 1.0
    mgr = ObservationManager(env, {"policy": ["joint_vel"], "critic": ["joint_vel"]}, {"joint_vel": 0.5},
                             torch.Generator().manual_seed(0))
    obs = mgr.compute()
    assert torch.equal(obs["critic"], torch.ones(64, 18))
    noise = obs["policy"] - 1.0
    assert noise.abs().max() <= 0.5 and noise.abs().max() > 0.4 and noise.std() > 0.2
    assert mgr.layout == {"policy": [["joint_vel", 18]], "critic": [["joint_vel", 18]]}
    with pytest.raises(TermConfigError, match="not observed"):
        ObservationManager(env, {"policy": ["joint_vel"]}, {"joint_pos": 0.1}, torch.Generator())


def test_pushout_distance_is_the_evaluations_distance_to_the_ideal_half_line():
    """pushout_distance: 0 before the turn; after it, the base's distance from the half-line that starts
    where the turn was issued and runs along the commanded heading (eval's distance_to_ray), behind it
    the distance to its start."""
    import numpy as np

    from tailwarp.eval.metrics import distance_to_ray

    n = 5
    env = fake_env(n=n)
    heading = math.radians(135.0)
    env.commands.heading[:] = heading
    env.commands.turn_origin[:] = torch.tensor([1.0, 2.0])
    env.commands.turned[:] = torch.tensor([False, True, True, True, True])
    xy = torch.tensor([[5.0, 5.0], [1.0, 2.0], [2.5, 2.0], [0.0, 3.0], [1.0, 4.0]])  # -, corner, overshoot, on it, off it
    env.state.base_pos_w[:, :2] = xy
    got = r("pushout_distance", env)
    want = distance_to_ray(xy[1:].numpy(), np.array([1.0, 2.0]), heading)
    assert got[0].item() == 0.0  # no turn yet
    np.testing.assert_allclose(got[1:].numpy(), want, atol=1e-6)
    assert got[1].item() == pytest.approx(0.0) and got[2].item() == pytest.approx(1.5)  # behind: to the corner
    assert got[3].item() == pytest.approx(0.0, abs=1e-6) and got[4].item() == pytest.approx(math.sqrt(2.0))


def test_velocity_heading_tracking_scores_the_direction_of_motion_and_ramps_with_speed():
    """velocity_heading_tracking: exp(−scale·angle) between the commanded heading and the horizontal
    velocity, whatever way the body points; times min(1, speed / full_speed_mps)."""
    env = fake_env(n=5)
    env.commands.heading[:] = math.radians(90.0)
    env.state.base_yaw[:] = 0.0  # the body points along x in every world
    env.state.base_lin_vel_w[:] = torch.tensor([
        [0.0, 3.0, 0.0],    # moving along the command: full pay
        [3.0, 0.0, 0.0],    # moving the way the body points, 90° off the command
        [0.0, 0.5, 0.0],    # along the command at half of full_speed_mps
        [0.0, 0.0, -2.0],   # falling straight down: no horizontal motion, no pay
        [-3.0, 0.0, 0.0],   # 90° off the other way (wraps)
    ])
    got = r("velocity_heading_tracking", env, scale=2.5, full_speed_mps=1.0)
    off = math.exp(-2.5 * math.pi / 2)
    assert got.tolist() == pytest.approx([1.0, off, 0.5, 0.0, off], abs=1e-6)
    assert r("heading_tracking", env)[0].item() == pytest.approx(off)  # the body term: 90° off in world 0


def test_roll_outward_sq_charges_only_a_lean_away_from_the_commanded_turn():
    """roll_outward_sq: (roll toward the outside of the turn)², 0 while leaning in; + roll (left side up,
    leaning right) is the outside of a left turn (turn_angle > 0)."""
    n = 4
    a = math.radians(10.0)
    roll = torch.tensor([a, a, -a, 0.0])
    rot = torch.zeros(n, 3, 3)
    rot[:, 0, 0] = 1.0
    rot[:, 1, 1], rot[:, 1, 2] = torch.cos(roll), -torch.sin(roll)
    rot[:, 2, 1], rot[:, 2, 2] = torch.sin(roll), torch.cos(roll)
    env = fake_env(n=n, rot=rot)
    env.commands.turn_angle = torch.tensor([1.0, -1.0, -1.0, 1.0]) * math.radians(135.0)
    got = r("roll_outward_sq", env)
    assert got[0].item() == pytest.approx(a * a, rel=1e-5)  # left turn, leaning right: outward
    assert got[1].item() == 0.0  # right turn, leaning right: into it
    assert got[2].item() == pytest.approx(a * a, rel=1e-5)  # right turn, leaning left: outward
    assert got[3].item() == 0.0  # upright


def test_off_path_speed_is_the_velocity_off_the_commanded_heading_after_the_turn():
    """off_path_speed: 0 before the turn; after it, |v − max(v·u, 0)·u| with u the commanded heading."""
    n = 5
    env = fake_env(n=n)
    h = math.radians(135.0)
    u = torch.tensor([math.cos(h), math.sin(h)])
    side = torch.tensor([-u[1], u[0]])
    env.commands.heading[:] = h
    env.commands.turned[:] = torch.tensor([False, True, True, True, True])
    v = torch.stack([torch.tensor([4.5, 0.0]), torch.tensor([4.5, 0.0]), 2.0 * u, -2.0 * u, u + 0.5 * side])
    env.state.base_lin_vel_w[:, :2] = v
    env.state.base_lin_vel_w[:, 2] = 1.0  # vertical motion does not count
    got = r("off_path_speed", env)
    assert got[0].item() == 0.0  # no turn yet
    assert got[1].item() == pytest.approx(4.5, abs=1e-5)  # the run-up's speed at 135°: all of it off the path
    assert got[2].item() == pytest.approx(0.0, abs=1e-6)  # along the new heading
    assert got[3].item() == pytest.approx(2.0, abs=1e-5)  # backward along it: off the path
    assert got[4].item() == pytest.approx(0.5, abs=1e-5)  # the sideways part only


def test_off_path_braking_pays_the_centre_of_mass_deceleration_against_its_off_path_velocity():
    """off_path_braking: (clip(−a·ŵ / (μg), 0, 1))², ŵ the direction of the centre of mass's velocity off
    the commanded heading; 0 before the turn, while no acceleration is measured, or with no off-path speed."""
    from types import SimpleNamespace

    n = 7
    env = fake_env(n=n)
    env.cfg = OmegaConf.create({"sim": {"floor_friction": 0.8}})
    mu_g = 0.8 * 9.81
    h = math.radians(135.0)
    u = torch.tensor([math.cos(h), math.sin(h)])
    env.commands.heading[:] = h
    env.commands.turned[:] = torch.tensor([False, True, True, True, True, True, True])
    run_up = torch.tensor([4.5, 0.0, 0.0])  # at 135°: all of it off the path
    vel = run_up.expand(n, 3).clone()
    vel[5, :2] = 2.0 * u  # along the new heading: nothing to brake
    acc = torch.zeros(n, 3)
    acc[0, 0] = acc[1, 0] = -0.5 * mu_g       # braking at half the cone
    acc[2, 0] = -2.0 * mu_g                   # beyond the cone (a contact impact): capped at 1
    acc[3, 0] = +0.5 * mu_g                   # speeding up the wrong way: 0, never negative
    acc[4, :2] = 0.5 * mu_g * torch.tensor([0.0, 1.0])  # sideways to the off-path velocity: 0
    acc[4, 2] = 9.0                           # vertical acceleration does not count
    acc[5, 0] = acc[6, 0] = -0.5 * mu_g
    env.com = SimpleNamespace(vel_w=vel, acc_w=acc, valid=torch.tensor([True] * 6 + [False]))
    got = r("off_path_braking", env)
    assert got.tolist() == pytest.approx([0.0, 0.25, 1.0, 0.0, 0.0, 0.0, 0.0], abs=1e-6)
    assert r("off_path_braking", env, power=1.0)[1].item() == pytest.approx(0.5, abs=1e-6)
    assert r("off_path_braking", env, mu=0.4)[1].item() == pytest.approx(1.0, abs=1e-6)  # μ from the config unless given


def test_off_path_braking_window_pays_only_that_long_after_the_command():
    from types import SimpleNamespace

    env = fake_env(n=3)
    env.cfg = OmegaConf.create({"sim": {"floor_friction": 0.8}})
    env.dt = 0.02
    env.commands.heading[:] = math.radians(90.0)
    env.commands.turned[:] = True
    env.commands.turn_step = torch.tensor([10, 10, 10])
    env.episode_length_buf = torch.tensor([10, 39, 40])  # 0, 0.58 and 0.60 s after the command
    vel, acc = torch.tensor([[4.5, 0.0, 0.0]]).expand(3, 3), torch.tensor([[-0.8 * 9.81, 0.0, 0.0]]).expand(3, 3)
    env.com = SimpleNamespace(vel_w=vel, acc_w=acc, valid=torch.ones(3, dtype=torch.bool))
    assert r("off_path_braking", env, window_s=0.6).tolist() == pytest.approx([1.0, 1.0, 0.0])
    assert r("off_path_braking", env).tolist() == pytest.approx([1.0, 1.0, 1.0])


def test_trunk_contact_counts_only_the_trunk_body_and_valid_touching_pairs():
    """derive_state on a hand-built contact pool: a shank or an arm link on the floor is a non-foot contact
    but not a trunk contact; the trunk box is both; a pool entry past `valid` counts for nothing."""
    from tailwarp.state import derive_state

    n, floor, trunk, shank, foot, arm = 4, 0, 1, 4, 5, 20
    ngeom = 25
    foot_of_geom = torch.full((ngeom,), -1, dtype=torch.long)
    foot_ids = torch.tensor([5, 9, 13, 17])
    foot_of_geom[foot_ids] = torch.arange(4)
    trunk_of_geom = torch.zeros(ngeom, dtype=torch.bool)
    trunk_of_geom[trunk] = True
    # world 0: trunk-floor; world 1: shank-floor and (floor listed second) arm-floor; world 2: a foot;
    # world 3: a trunk-floor entry that is not valid (past nacon)
    g1 = torch.tensor([trunk, floor, arm, floor, trunk])
    g2 = torch.tensor([floor, shank, floor, foot, floor])
    world = torch.tensor([0, 1, 1, 2, 3])
    valid = torch.tensor([True, True, True, True, False])
    qpos = torch.zeros(n, 7 + 12)
    qpos[:, 3] = 1.0
    out = derive_state(qpos, torch.zeros(n, 6 + 12), torch.zeros(n, ngeom, 3), torch.arange(7, 19), torch.arange(6, 18),
                       foot_ids, g1, g2, world, valid, foot_of_geom, trunk_of_geom, floor, n)
    foot_contact, nonfoot, trunk_contact = out[-3:]
    assert trunk_contact.tolist() == [True, False, False, False]
    assert nonfoot.tolist() == [True, True, False, False]
    assert foot_contact[2].tolist() == [True, False, False, False] and not foot_contact[[0, 1, 3]].any()
    env = fake_env(n=2, trunk_contact=torch.tensor([False, True]), nonfoot_contact=torch.tensor([True, True]))
    assert get_term("termination", "trunk_ground_contact")(env).tolist() == [False, True]
