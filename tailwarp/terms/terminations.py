"""Termination terms `f(env, **params) -> Tensor[N] bool`.

Config gives each rule an optional `penalty` (reward added on the step it fires) and marks the one
rule that is a time-out (`time_out: true`), which rsl_rl bootstraps instead of treating as failure.
"""

from __future__ import annotations

import math

import torch

from tailwarp.terms.registry import get_term, register


@register("termination")
def episode_time_out(env) -> torch.Tensor:
    """The episode reached `max_episode_length` control steps."""
    return env.episode_length_buf >= env.max_episode_length


@register("termination")
def nonfoot_ground_contact(env) -> torch.Tensor:
    """Anything but a foot touches the floor (trunk, thighs, shanks, arm)."""
    return env.state.nonfoot_contact


@register("termination")
def trunk_ground_contact(env) -> torch.Tensor:
    """The trunk itself touches the floor (thighs, shanks and the arm may): a narrower fall than
    `nonfoot_ground_contact`, for asking how much a survival figure owes to the fall rule (docs/evaluation.md)."""
    return env.state.trunk_contact


@register("termination")
def tilt_beyond(env, max_deg: float = 60.0) -> torch.Tensor:
    """angle(body z, world z) > max_deg."""
    return env.state.tilt_rad > math.radians(max_deg)


@register("termination")
def base_below(env, min_height_m: float = 0.12) -> torch.Tensor:
    """Trunk origin below `min_height_m` (a collapse the contact rule might miss)."""
    return env.state.base_pos_w[:, 2] < min_height_m


@register("termination")
def constraint_exceeds(env, term: str, limit: float, params: dict | None = None) -> torch.Tensor:
    """A constraint term's unscaled value (a squared norm) exceeds `limit`.

    The paper's aerial rules are "r_s > −2.0·k_s, r_τ > −180·k_τ, r_p > −5.0·k_p". With r = k·‖·‖² and
    k < 0 these can never hold as written (r ≤ 0 < −c·k). We read them as "the penalty is larger than
    c times its coefficient", i.e. r < c·k, i.e. ‖·‖² > c: `limit` = c (2 for smoothness, 180 for
    torque, 5 for joint position).
    """
    return get_term("reward", term)(env, **(params or {})) > limit
