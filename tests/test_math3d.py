"""Rotation helpers against C MuJoCo's own conventions (w, x, y, z; body → world)."""

import math

import mujoco
import numpy as np
import torch

from tailwarp.math3d import heading_frame, quat_from_axis_angle, quat_mul, quat_to_matrix, rotate_inverse, wrap_to_pi, yaw_quat


def _random_quats(n, seed=0):
    q = torch.randn(n, 4, generator=torch.Generator().manual_seed(seed), dtype=torch.float64)
    return q / q.norm(dim=1, keepdim=True)


def test_quat_to_matrix_and_product_match_mujoco():
    q, p = _random_quats(16), _random_quats(16, seed=1)
    R = quat_to_matrix(q).numpy()
    qp = quat_mul(q, p).numpy()
    for i in range(16):
        m = np.zeros(9)
        mujoco.mju_quat2Mat(m, q[i].numpy())
        np.testing.assert_allclose(R[i], m.reshape(3, 3), atol=1e-12)
        out = np.zeros(4)
        mujoco.mju_mulQuat(out, q[i].numpy(), p[i].numpy())
        np.testing.assert_allclose(qp[i], out, atol=1e-12)


def test_axis_angle_yaw_wrap_and_frames():
    q = quat_from_axis_angle(torch.tensor([[1.0, 0.0, 0.0]]), torch.tensor([math.pi / 2]))
    R = quat_to_matrix(q)[0]
    assert torch.allclose(R @ torch.tensor([0.0, 0.0, 1.0]), torch.tensor([0.0, -1.0, 0.0]), atol=1e-6)  # z → −y
    assert torch.allclose(quat_to_matrix(yaw_quat(torch.tensor([0.3])))[0, :2, :2],
                          torch.tensor([[math.cos(0.3), -math.sin(0.3)], [math.sin(0.3), math.cos(0.3)]]), atol=1e-6)
    assert torch.allclose(wrap_to_pi(torch.tensor([3 * math.pi / 2, -3 * math.pi / 2, 0.5])),
                          torch.tensor([-math.pi / 2, math.pi / 2, 0.5]), atol=1e-6)
    v = torch.tensor([[1.0, 2.0, 3.0]])
    assert torch.allclose(heading_frame(v, torch.tensor([math.pi / 2])), torch.tensor([[2.0, -1.0, 3.0]]), atol=1e-6)
    rot = quat_to_matrix(yaw_quat(torch.tensor([math.pi / 2])))
    assert torch.allclose(rotate_inverse(rot, v), torch.tensor([[2.0, -1.0, 3.0]]), atol=1e-6)
