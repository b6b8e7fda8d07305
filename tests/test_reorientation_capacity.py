"""scripts/reorientation_capacity.py: the open-loop physics check of the drop (docs/tasks.md)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from omegaconf import OmegaConf
from envtools import load_script

REPO = Path(__file__).resolve().parents[1]
rc = load_script("reorientation_capacity")

INF = float("inf")


@pytest.fixture(scope="module")
def widowx():
    from tailwarp.robots import build_robot, load_robot_cfg

    robot = build_robot(load_robot_cfg("widowx"), OmegaConf.load(REPO / "conf" / "sim" / "default.yaml"))
    q0 = robot.mjm.qpos0.copy()
    q0[robot.qpos_adr] = robot.nominal_joint_pos
    q0[2] = 2.0
    a = math.radians(105.0)
    q0[3:7] = [math.cos(a / 2), 0.0, math.sin(a / 2), 0.0]  # pitched
    return robot, q0


def _arm_swing(robot, amount=1.2):
    """Both phases: shoulder and elbow pushed `amount` rad off nominal (a sharp arm swing)."""
    targets = np.tile(robot.nominal_joint_pos, (2, 1))
    shoulder, elbow = robot.arm_ids[1], robot.arm_ids[2]
    targets[:, shoulder] += amount
    targets[:, elbow] -= amount
    return targets


def test_limits_that_never_bind_change_nothing(widowx):
    robot, q0 = widowx
    targets = _arm_swing(robot)
    free = rc.rollout(robot.mjm, robot, q0, targets, 0.25)
    loose = rc.rollout(robot.mjm, robot, q0, targets, 0.25, limits={"smooth": INF, "leg_torque_sq": INF, "leg_pos_sq": INF})
    assert free == pytest.approx(loose, abs=1e-9) and free > 5.0  # the swing does turn the body


def test_smoothness_ramp_slows_the_swing_and_leg_torque_ends_the_plan(widowx):
    robot, q0 = widowx
    targets = _arm_swing(robot, 1.5)  # a jump of ||dq||^2 = 4.5 > 2 at the first control step
    free = rc.rollout(robot.mjm, robot, q0, targets, 0.5)
    ramp = rc.rollout(robot.mjm, robot, q0, targets, 0.5, limits={"smooth": 0.05, "leg_torque_sq": INF, "leg_pos_sq": INF})
    assert ramp < free  # the same targets reached over ~7 control steps turn the body less in 0.5 s
    ended = rc.rollout(robot.mjm, robot, q0, targets, 0.5, limits={"smooth": INF, "leg_torque_sq": 0.0, "leg_pos_sq": INF})
    assert ended < 0.5 * free  # any leg torque ends the plan at the first control step after the start
