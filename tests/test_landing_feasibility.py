"""scripts/landing_feasibility.py: open-loop plans and what they measure in a drop."""

from __future__ import annotations


import pytest
import torch
from envtools import load_script

lf = load_script("landing_feasibility")


def test_plan_phases_arm_then_legs_and_the_clip():
    plan = lf.Plan(n_arm=6, clip=2.5)
    p = torch.cat([torch.full((6,), 1.0), torch.full((6,), 2.0), torch.full((6,), 3.0),
                   torch.full((3,), 0.5), torch.full((3,), -0.5), torch.tensor([0.1, 0.3])])[None]
    assert p.shape[1] == plan.size
    for t, arm, leg in ((0.05, 1.0, 0.5), (0.2, 2.0, 0.5), (0.4, 2.5, -0.5)):  # A3 = 3 clipped to 2.5
        a = plan.actions(p, t, n_legs=12)
        assert a.shape == (1, 18)
        assert torch.all(a[0, :12] == leg) and torch.all(a[0, 12:] == arm)
    s = plan.sample(torch.zeros(plan.size), torch.ones(plan.size), 50, torch.Generator().manual_seed(0))
    assert torch.all(s[:, -1] >= s[:, -2]) and float(s[:, -2:].min()) >= 0.0  # t2 >= t1 >= 0


def test_rollout_upright_drop_lands_on_the_feet_upside_down_does_not():
    """Nominal joints, no arm motion: dropped upright the feet touch first; upside down they cannot."""
    cfg = lf.compose("none", 2)
    env = lf.make_env(cfg, num_envs=2)
    try:
        plan = lf.Plan(n_arm=0, clip=10.0)
        start = {"height_m": torch.tensor([0.6, 0.6]), "angle_deg": torch.tensor([0.0, 180.0])}
        res = lf.rollout(env, plan, torch.zeros(2, plan.size), start, horizon_s=0.8)
    finally:
        env.close()
    assert res["feet_first"] == [True, False]
    assert res["tilt_td_deg"][0] == pytest.approx(0.0, abs=5.0) and res["tilt_td_deg"][1] > 150.0
    assert res["score"][0] > 100.0 > res["score"][1]


def test_compose_what_ifs_drop_the_leg_rules_and_apply_overrides():
    on = lf.compose("none", 2)
    assert on.task.terminations.torque is not None and on.task.terminations.joint_position is not None
    off = lf.compose("none", 2, leg_rules=False, overrides=("robot.legs.torque_limit.knee=52.0",))
    assert off.task.terminations.torque is None and off.task.terminations.joint_position is None
    assert off.robot.legs.torque_limit.knee == 52.0 and on.robot.legs.torque_limit.knee == 26.0
    assert off.task.terminations.time_out is not None  # the episode still ends
