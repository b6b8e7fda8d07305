"""Observation terms `f(env) -> Tensor[N, D]` (the paper's Method/Base/Observation).

Frames: see `tailwarp.state`. Joint positions are given relative to the nominal pose
(p − p_nominal: the same information as absolute angles, centred for the network).
"""

from __future__ import annotations

import torch

from tailwarp.math3d import wrap_to_pi
from tailwarp.terms.registry import register


@register("observation")
def joint_pos(env) -> torch.Tensor:
    """p_t − p_nominal, actuated joints `[N, nu]` (rad)."""
    return env.state.joint_pos - env.nominal_joint_pos


@register("observation")
def joint_vel(env) -> torch.Tensor:
    """ṗ_t `[N, nu]` (rad/s)."""
    return env.state.joint_vel


@register("observation")
def base_ang_vel(env) -> torch.Tensor:
    """Trunk angular velocity w_xyz in the body frame `[N, 3]` (rad/s)."""
    return env.state.base_ang_vel_b


@register("observation")
def base_lin_vel(env) -> torch.Tensor:
    """Trunk linear velocity v_xyz in the body frame `[N, 3]` (m/s)."""
    return env.state.base_lin_vel_b


@register("observation")
def base_orientation(env) -> torch.Tensor:
    """The body x and z axes in the world frame, φ_x and φ_z `[N, 6]`."""
    return torch.cat((env.state.body_x_w, env.state.body_z_w), dim=1)


@register("observation")
def joint_pos_history(env) -> torch.Tensor:
    """p_{t−1} − p_nominal and p_{t−2} − p_nominal `[N, 2·nu]`."""
    return torch.cat((env.joint_pos_hist[0], env.joint_pos_hist[1]), dim=1) - env.nominal_joint_pos.repeat(2)


@register("observation")
def velocity_heading_command(env) -> torch.Tensor:
    """(V_x, V_y, φ_cmd) `[N, 3]`: commanded speeds (m/s, commanded-heading frame) and the commanded
    heading as the yaw error φ_cmd − yaw wrapped to [−π, π) (rad), so it does not depend on world yaw."""
    c = env.commands
    return torch.stack((c.vx, c.vy, wrap_to_pi(c.heading - env.state.base_yaw)), dim=1)
