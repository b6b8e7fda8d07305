"""The centre of mass's finite-difference velocity and acceleration (tailwarp/tasks/com_motion.py)."""

from __future__ import annotations

import pytest
import torch

from envtools import make_small_env
from tailwarp.tasks.com_motion import ComMotion


def test_constant_acceleration_is_recovered_and_a_reset_forgets_its_world():
    dt, a = 0.02, torch.tensor([1.0, -2.0, 0.5])
    motion = ComMotion(2, "cpu", dt)
    x0, v0 = torch.tensor([0.3, 0.1, 0.2]), torch.tensor([4.0, 0.0, 0.0])
    pos = lambda k: x0 + v0 * k * dt + 0.5 * a * (k * dt) ** 2  # noqa: E731
    base_vel = torch.full((2, 3), 7.0)  # stands in only for the first step after a reset
    seen = []
    for k in range(5):
        motion.update(pos(k).expand(2, 3), base_vel)
        seen.append((motion.valid.clone(), motion.vel_w.clone(), motion.acc_w.clone()))
    assert [bool(v[0]) for v, _, _ in seen] == [False, False, True, True, True]
    assert torch.equal(seen[0][1], base_vel) and torch.equal(seen[1][2], torch.zeros(2, 3))
    for valid, vel, acc in seen[2:]:
        assert torch.allclose(acc, a.expand(2, 3), atol=1e-3)
    assert torch.allclose(seen[-1][1][0], v0 + a * 3.5 * dt, atol=1e-5)  # the mean velocity over the last step

    motion.reset(torch.tensor([True, False]))
    assert motion.valid.tolist() == [False, True] and torch.equal(motion.acc_w[0], torch.zeros(3))
    motion.update(pos(5).expand(2, 3), base_vel)
    assert torch.equal(motion.vel_w[0], base_vel[0])  # the reset world starts over
    assert torch.allclose(motion.acc_w[1], a, atol=1e-3)  # the other world goes on


def test_in_free_fall_the_centre_of_mass_falls_at_g_while_the_arm_swings():
    """A dropped WidowX robot swinging its joints: the centre of mass accelerates at (0, 0, −g) until the
    floor is near, whatever the arm does to the trunk (the reason off_path_braking reads it)."""
    rules = ("~task.terminations.smoothness", "~task.terminations.torque", "~task.terminations.joint_position")
    env = make_small_env("robot=widowx", "task=aerial", "task.start.height_m=[2.0,2.0]", *rules)
    try:
        env.reset_all()
        phase = torch.linspace(0.0, 3.0, env.num_envs)[:, None] + torch.arange(env.num_actions)[None, :]
        com_err, trunk_err = [], []
        vel_prev = env.state.base_lin_vel_w.clone()
        for k in range(12):  # 0.24 s: the trunk falls ~0.3 m from 2 m; smooth swings (the constraint rules off)
            _, _, dones, _ = env.step(2.0 * torch.sin(2 * torch.pi * 2.0 * k * env.dt + phase))
            assert not dones.any()
            assert not env.state.nonfoot_contact.any() and not env.state.foot_contact.any()
            trunk_acc = (env.state.base_lin_vel_w - vel_prev) / env.dt
            vel_prev = env.state.base_lin_vel_w.clone()
            if env.com.valid.all():
                fall = torch.tensor([0.0, 0.0, -9.81])
                com_err.append((env.com.acc_w - fall).norm(dim=-1).max().item())
                trunk_err.append((trunk_acc - fall).norm(dim=-1).max().item())
        assert len(com_err) >= 9
        # measured: 0.17 m/s² at most (the joints' armature is rotor inertia no body carries, and damping is
        # integrated implicitly), against 7.9 m/s² for the trunk's own acceleration
        assert max(com_err) < 0.3, com_err
        assert max(trunk_err) > 3.0, trunk_err  # the swinging joints shake the trunk: the test could fail
    finally:
        env.close()
