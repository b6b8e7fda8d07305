"""Batched rotation helpers in MuJoCo's conventions (quaternions w, x, y, z; frames body → world)."""

from __future__ import annotations

import math

import torch


def quat_to_matrix(q: torch.Tensor) -> torch.Tensor:
    """`q [..., 4]` (w, x, y, z, need not be normalised) → rotation matrices `[..., 3, 3]` body → world."""
    q = q / q.norm(dim=-1, keepdim=True).clamp_min(1e-9)
    w, x, y, z = q.unbind(-1)
    return torch.stack(
        (
            1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y),
            2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x),
            2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y),
        ),
        dim=-1,
    ).reshape(q.shape[:-1] + (3, 3))


def quat_from_axis_angle(axis: torch.Tensor, angle: torch.Tensor) -> torch.Tensor:
    """`axis [..., 3]` (unit), `angle [...]` rad → quaternion `[..., 4]` (w, x, y, z)."""
    half = 0.5 * angle
    return torch.cat((torch.cos(half)[..., None], axis * torch.sin(half)[..., None]), dim=-1)


def quat_mul(a: torch.Tensor, b: torch.Tensor) -> torch.Tensor:
    """Hamilton product `a ⊗ b` of `[..., 4]` quaternions (w, x, y, z): rotate by b, then by a."""
    aw, ax, ay, az = a.unbind(-1)
    bw, bx, by, bz = b.unbind(-1)
    return torch.stack(
        (
            aw * bw - ax * bx - ay * by - az * bz,
            aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw,
        ),
        dim=-1,
    )


def yaw_quat(yaw: torch.Tensor) -> torch.Tensor:
    """Rotation about world z by `yaw [...]` rad as a quaternion `[..., 4]`."""
    z = torch.zeros_like(yaw)
    return torch.stack((torch.cos(0.5 * yaw), z, z, torch.sin(0.5 * yaw)), dim=-1)


def wrap_to_pi(angle: torch.Tensor) -> torch.Tensor:
    """Wrap angles to [−π, π)."""
    return torch.remainder(angle + math.pi, 2 * math.pi) - math.pi


def rotate_inverse(rot: torch.Tensor, v: torch.Tensor) -> torch.Tensor:
    """Express world vectors `v [N, 3]` in the frames of `rot [N, 3, 3]` (body → world): Rᵀ v."""
    return torch.einsum("nji,nj->ni", rot, v)


def heading_frame(v_world: torch.Tensor, yaw: torch.Tensor) -> torch.Tensor:
    """Rotate world vectors `[N, 3]` into the frame turned by `yaw [N]` about world z (x forward, y left)."""
    c, s = torch.cos(yaw), torch.sin(yaw)
    x = c * v_world[:, 0] + s * v_world[:, 1]
    y = -s * v_world[:, 0] + c * v_world[:, 1]
    return torch.stack((x, y, v_world[:, 2]), dim=-1)
