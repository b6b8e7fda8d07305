"""scripts/diagnose_turn_arm.py: where the WidowX turn policy puts its arm, and a held-arm what-if."""

from __future__ import annotations

import math
from pathlib import Path

import pytest
import torch
from envtools import load_script, make_small_env

REPO = Path(__file__).resolve().parents[1]
ta = load_script("diagnose_turn_arm")
ZOO = REPO / "runs" / "zoo" / "turn-widowx"


def test_arm_lateral_offset_is_in_the_heading_frame_and_signed_left():
    env = make_small_env("task=turn", "robot=widowx", "stage=2")
    try:
        waist = int(env.state.qpos_adr[env.arm_ids[0]])
        q = env.sim.qpos
        q[:, env.state.qpos_adr] = env.nominal_joint_pos  # no start-state noise: every world the same pose
        q[:, waist] = torch.tensor([0.0, math.pi / 2, -math.pi / 2, math.pi / 2])
        yaw = torch.tensor([0.0, 0.0, 0.0, math.pi / 2])  # world 3: trunk turned left by 90°
        q[:, 3:7] = torch.stack([torch.cos(yaw / 2), torch.zeros(4), torch.zeros(4), torch.sin(yaw / 2)], 1)
        env.sim.forward()
        env.state.update()
        lat = ta.arm_lateral_m(env)
        assert abs(lat[0]) < 0.01  # on the centre line
        assert abs(lat[1]) > 0.02 and abs(lat[1] + lat[2]) < 1e-4  # the waist turned either way: mirrored
        assert float(lat[3]) == pytest.approx(float(lat[1]), abs=1e-4)  # the same in the trunk's heading frame
        # with the trunk at yaw 0 the heading frame's y is the world's: left of the trunk is +
        ids = torch.tensor(env.robot.arm_body_ids.tolist())
        mass = torch.tensor(env.robot.mjm.body_mass[env.robot.arm_body_ids.tolist()], dtype=torch.float32)
        y = (env.sim.xpos[1, ids, 1] * mass).sum() / mass.sum() - env.sim.qpos[1, 1]
        assert float(lat[1]) == pytest.approx(float(y), abs=1e-5)
    finally:
        env.close()


@pytest.mark.skipif(not (ZOO / "policy.pt").is_file(), reason="no shipped turn-widowx policy")
def test_held_arm_stays_on_the_centre_line():
    (row,) = ta.run(str(ZOO), [3.0], 1, hold_arm=True)
    assert row["episodes"] == 1 and row["falls"] in (0, 1)
    assert abs(row["lateral_after_m"]) < 0.01 and abs(row["lateral_before_m"]) < 0.01
    pen = row["penalties"]
    assert pen["arm"]["smoothness"] == 0.0  # held: the arm's q_des never changes
    assert pen["legs"]["smoothness"] < 0 and pen["legs"]["joint_velocity"] < 0 and pen["arm"]["torque"] <= 0


def test_arm_noise_is_added_to_the_arm_columns_only_and_is_seeded():
    mean = torch.zeros(2000, 5)
    noisy = ta.arm_noisy(lambda obs: mean, torch.tensor([3, 4]), std=0.8, seed=1)
    a, b = noisy(None), ta.arm_noisy(lambda obs: mean, torch.tensor([3, 4]), std=0.8, seed=1)(None)
    assert torch.equal(a[:, :3], mean[:, :3]) and torch.equal(a, b)
    assert a[:, 3:].std(0).sub(0.8).abs().max() < 0.05 and a[:, 3:].mean(0).abs().max() < 0.06
    assert torch.equal(mean, torch.zeros(2000, 5))  # the policy's own output is left alone


@pytest.mark.skipif(not (ZOO / "policy.pt").is_file(), reason="no shipped turn-widowx policy")
def test_arm_frozen_at_the_command_stays_where_it_was():
    (trained,) = ta.run(str(ZOO), [3.0], 1, hold_arm=False)
    (row,) = ta.run(str(ZOO), [3.0], 1, hold_arm=False, freeze_arm=True)
    assert row["episodes"] == 1
    # from the step before the command on, the arm's targets never change: all but no smoothness cost after
    # it (the window's first step still holds the last change before the freeze)
    frozen, moving = row["penalties"]["arm"]["smoothness"], trained["penalties"]["arm"]["smoothness"]
    assert moving < -0.1 and -0.01 * abs(moving) < frozen <= 0.0
    assert trained["penalties"]["legs"]["smoothness"] < 0 and row["penalties"]["legs"]["smoothness"] < 0
