"""Reward terms: unscaled values `[N]`; the coefficient k (per section) comes from config.

The total reward is r = r_pos · exp(reward_factor · r_neg) (paper eq. 1, after Ji et al.), with
r_pos = Σ k_i f_i over the task's objective terms and r_neg = Σ k_j f_j over the general (Table I)
and task constraint terms. Constraint terms below return the positive quantity (a squared norm);
their coefficients are negative, as in the paper's tables.
"""

from __future__ import annotations

import torch

from tailwarp.math3d import heading_frame, wrap_to_pi
from tailwarp.terms.registry import register


def _joint_slice(env, joints: str) -> torch.Tensor:
    """Indices into the actuated joints: `all`, `legs` or `arm`."""
    if joints == "all":
        return env.all_ids
    if joints == "legs":
        return env.leg_ids
    if joints == "arm":
        return env.arm_ids
    raise ValueError(f"joints must be all|legs|arm, got {joints!r}")


# ----------------------------------------------------------------------------- objective terms
@register("reward")
def lin_vel_tracking(env, scale: float = 1.0) -> torch.Tensor:
    """exp(−scale·((Vx_cmd − Vx)² + (Vy_cmd − Vy)²)), velocities in the commanded-heading frame.

    Turn/balance (Table II): scale 1. Aerial (Table III): scale 5 with a zero command.
    """
    v = heading_frame(env.state.base_lin_vel_w, env.commands.heading)
    err = (env.commands.vx - v[:, 0]) ** 2 + (env.commands.vy - v[:, 1]) ** 2
    return torch.exp(-scale * err)


@register("reward")
def heading_tracking(env, scale: float = 2.5) -> torch.Tensor:
    """exp(−scale·angle(φ_x^cmd, φ_x)) (Table II): φ_x the body x axis, angle taken in the ground plane (yaw)."""
    return torch.exp(-scale * wrap_to_pi(env.commands.heading - env.state.base_yaw).abs())


@register("reward")
def velocity_heading_tracking(env, scale: float = 2.5, full_speed_mps: float = 1.0) -> torch.Tensor:
    """exp(−scale·angle(φ_x^cmd, v̂)) · min(1, ‖v_xy‖ / full_speed_mps): `heading_tracking` scored on the
    direction the base moves (its horizontal velocity) instead of the way its body x axis points.

    Not in the paper (ours, session 17; off unless configured). Every turn policy turns its body well
    before its path (docs/results/turn-fall-penalty-cpu-pilot-session16/), and Table II's heading term
    pays for the body. This pays for turning the path. A standing base has no direction of motion, so
    the pay ramps in linearly with speed and is full from `full_speed_mps` on: braking to a stop earns 0.
    """
    v = env.state.base_lin_vel_w[:, :2]
    speed = v.norm(dim=-1)
    angle = wrap_to_pi(env.commands.heading - torch.atan2(v[:, 1], v[:, 0])).abs()
    return torch.exp(-scale * angle) * (speed / full_speed_mps).clamp(max=1.0)


@register("reward")
def yaw_rate(env, form: str = "saturating", gain: float = 0.5, top: float = 3.0, offset: float = 12.0) -> torch.Tensor:
    """Angular-velocity reward of Table II, w = ω_z (world) signed toward the commanded heading.

    - `paper`: top − offset·exp(−gain·w) = 3 − 12 exp(−0.5 w). As written it is −9 at w = 0 and below
      −9 when turning the wrong way: a negative objective inside r_pos·exp(·) flips the sign of every
      constraint's effect, so it cannot work as written in the multiplicative total.
    - `clipped`: max(0, paper form): positive, but flat (no gradient) below w = ln(4)/0.5 ≈ 2.8 rad/s.
    - `saturating` (default): top·(1 − exp(−gain·max(w, 0))): 0 at rest, rises to the same ceiling 3
      with the same rate 0.5, never negative.
    """
    return yaw_rate_form(yaw_rate_toward_command(env), form, gain, top, offset)


def yaw_rate_toward_command(env) -> torch.Tensor:
    """`[N]` ω_z (world, rad/s) signed + toward the commanded heading: the w that :func:`yaw_rate` reads."""
    direction = torch.sign(wrap_to_pi(env.commands.heading - env.state.base_yaw))
    wz = (env.state.rot @ env.state.base_ang_vel_b.unsqueeze(-1))[:, 2, 0]
    return wz * direction


def yaw_rate_form(w: torch.Tensor, form: str = "saturating", gain: float = 0.5, top: float = 3.0,
                  offset: float = 12.0) -> torch.Tensor:
    """:func:`yaw_rate`'s value at a signed yaw rate ``w`` (rad/s, + toward the commanded heading)."""
    if form == "paper":
        return top - offset * torch.exp(-gain * w)
    if form == "clipped":
        return (top - offset * torch.exp(-gain * w)).clamp_min(0.0)
    if form == "saturating":
        return top * (1.0 - torch.exp(-gain * w.clamp_min(0.0)))
    raise ValueError(f"yaw_rate form must be paper|clipped|saturating, got {form!r}")


@register("reward")
def foot_air_time(env, max_phase_s: float = 0.25, floor_s: float = 0.2) -> torch.Tensor:
    """Σ_feet max(T_s, T_a, 0.2) if max(T_s, T_a) < 0.25 else 0 (Table II, read literally).

    T_s, T_a: how long the foot has been in its current stance / air phase. One of the two is 0
    at any time, so the term pays 0.2–0.25 per foot whose phase is shorter than 0.25 s: it rewards
    feet that keep stepping, and nothing for a foot planted (or in the air) longer than that.
    """
    phase = torch.maximum(env.feet.stance_time, env.feet.air_time)
    per_foot = torch.where(phase < max_phase_s, phase.clamp_min(floor_s), torch.zeros_like(phase))
    return per_foot.sum(dim=1)


@register("reward")
def upright(env, scale: float = 2.5, power: float = 2.0) -> torch.Tensor:
    """exp(−scale·angle(φ_z^world, φ_z^body)^power) (Table III orientation: align the body z with world z).

    `power: 2` is the paper's form. At the drop angles (90–120°) it is worth only 0.002–0.00002, so it
    says almost nothing until the body is nearly upright; `power: 1` (0.02–0.005 there) is a shaped
    variant to try (not the paper's)."""
    return torch.exp(-scale * env.state.tilt_rad**power)


@register("reward")
def base_height(env, scale: float = 10.0) -> torch.Tensor:
    """exp(−scale·|p_z^nominal − p_z|) (Table III), p_z^nominal the robot's nominal standing height."""
    return torch.exp(-scale * (env.nominal_base_height - env.state.base_pos_w[:, 2]).abs())


# ----------------------------------------------------------------------------- constraint terms
@register("reward")
def joint_pos_deviation(env, joints: str = "legs") -> torch.Tensor:
    """‖p_t − p_nominal‖² (Table I r_p; `legs` by default since the arm has its own term r_arm)."""
    ids = _joint_slice(env, joints)
    return ((env.state.joint_pos - env.nominal_joint_pos)[:, ids] ** 2).sum(dim=1)


@register("reward")
def joint_vel_sq(env, joints: str = "all") -> torch.Tensor:
    """‖ṗ_t‖² (Table I r_ṗ)."""
    return (env.state.joint_vel[:, _joint_slice(env, joints)] ** 2).sum(dim=1)


@register("reward")
def torque_sq(env, joints: str = "all") -> torch.Tensor:
    """‖τ‖² of the PD torques actually applied (after clipping) (Table I r_τ)."""
    return (env.state.torque[:, _joint_slice(env, joints)] ** 2).sum(dim=1)


@register("reward")
def action_smoothness(env, joints: str = "all") -> torch.Tensor:
    """‖q_t^des − q_{t−1}^des‖² (Table I r_s)."""
    ids = _joint_slice(env, joints)
    return ((env.q_des - env.q_des_prev)[:, ids] ** 2).sum(dim=1)


@register("reward")
def foot_clearance(env, height_m: float = 0.06, swing_only: bool = True) -> torch.Tensor:
    """Σ_feet (foot p_z − p_z^thres)² (Tables II/III), foot height = sphere bottom above the floor.

    The paper does not say which feet; `swing_only` (default for running) sums over feet not in
    contact, so stance feet are not punished for touching the ground; aerial's ground section uses
    all feet with a threshold of 0 (keep the feet down).
    """
    z = env.state.foot_pos_w[:, :, 2] - env.foot_radius
    err = (z - height_m) ** 2
    if swing_only:
        err = err * (~env.state.foot_contact).float()
    return err.sum(dim=1)


@register("reward")
def base_vertical_vel_sq(env) -> torch.Tensor:
    """V_z² of the trunk in the world frame (Table II base stability)."""
    return env.state.base_lin_vel_w[:, 2] ** 2


@register("reward")
def tilt_sq(env) -> torch.Tensor:
    """angle(φ_z^world, φ_z^body)² (Table II orientation constraint)."""
    return env.state.tilt_rad**2


@register("reward")
def roll_outward_sq(env) -> torch.Tensor:
    """max(0, the trunk's roll toward the outside of the commanded turn)² (rad²); 0 while it leans in.

    Not in the paper (ours, session 18; off unless configured). Over 15 turn checkpoints at 4.5 m/s the
    peak outward roll ranks the push-out (Spearman +0.74; docs/results/turn-grip-session18/), while the
    best turns lean in; Table II drops the orientation term in the turn section. Roll is the ZYX angle
    about the body's x axis (+: the left side up, leaning right: the outside of a left turn,
    `commands.turn_angle` > 0); the side is the commanded turn's, so before a command it is a lean away
    from the turn to come.
    """
    rot = env.state.rot
    roll = torch.atan2(rot[:, 2, 1], rot[:, 2, 2])
    return (torch.sign(env.commands.turn_angle) * roll).clamp_min(0.0) ** 2


@register("reward")
def arm_pos_deviation(env) -> torch.Tensor:
    """‖p_t^arm − p_nominal^arm‖² (Tables II/III); identically 0 on the robot without an arm."""
    return joint_pos_deviation(env, joints="arm")


@register("reward")
def arm_floor_clearance(env, height_m: float = 0.25) -> torch.Tensor:
    """Σ_arm geoms max(0, height_m − z_lowest)² (m²): how far the arm reaches below `height_m` above the floor.

    Not in the paper (ours, session 7; off unless configured). The aerial rule "collision with ground
    except for feet" ends a drop whose arm, swung below the body to turn it, reaches the floor after the
    feet; Table III has no arm term in the air. This term says so before the contact; `experiment=
    aerial_arm_clearance` weights it in both sections, since the air section (p_z > 0.4 m) ends before the
    feet touch. Identically 0 on the robot without an arm. Lowest points: `tailwarp/tasks/clearance.py`.
    """
    if len(env.arm_geoms) == 0:
        return torch.zeros(env.num_envs, device=env.device)
    z = env.arm_geoms.lowest_z(env.sim.geom_xpos, env.sim.geom_xmat)
    return (height_m - z).clamp_min(0.0).pow(2).sum(dim=1)


def _off_heading(x: torch.Tensor, heading: torch.Tensor) -> torch.Tensor:
    """`[N, 2]` horizontal vectors less their forward part along ``heading`` (a backward part stays): the
    offset of a point from the half-line along the heading, or a velocity's part off that path."""
    u = torch.stack([torch.cos(heading), torch.sin(heading)], dim=-1)
    return x - (x * u).sum(dim=-1, keepdim=True).clamp_min(0.0) * u


@register("reward")
def pushout_distance(env) -> torch.Tensor:
    """Distance (m) of the base from the ideal path after the turn command, 0 before it: the ideal path is
    the half-line from where the turn was issued (`commands.turn_origin`) along the commanded heading;
    points behind its start count their distance to it (the per-step form of the evaluation's push-out,
    tailwarp.eval.metrics.distance_to_ray).

    Not in the paper (ours, session 16; off unless configured). Every turn policy turns by braking, and
    no term of Table II pays for braking sooner or harder (docs/results/turn-fall-penalty-cpu-pilot-
    session16/); this one is the push-out itself, for a constraint coefficient k < 0.
    """
    c = env.commands
    d = env.state.base_pos_w[:, :2] - c.turn_origin
    return torch.where(c.turned, _off_heading(d, c.heading).norm(dim=-1), torch.zeros_like(d[:, 0]))


@register("reward")
def off_path_speed(env) -> torch.Tensor:
    """Speed (m/s) at which the base leaves the ideal path after the turn command, 0 before it: the norm of
    its horizontal velocity less the forward part along the commanded heading (a backward part counts).
    Summed over a turn it is the path the base runs off the ideal line, so a constraint k < 0 on it
    charges the push-out as it grows and stops once the base runs along the new heading.

    Not in the paper (ours, session 18; off unless configured). Over 20 turn checkpoints the share of the
    feet's friction pushing against this velocity ranks the push-out best (Spearman −0.75;
    docs/results/turn-grip-session18/). Unlike `pushout_distance`, which keeps charging while the base
    runs parallel to the ideal line, this is 0 on any path along the new heading.
    """
    c = env.commands
    v = env.state.base_lin_vel_w[:, :2]
    return torch.where(c.turned, _off_heading(v, c.heading).norm(dim=-1), torch.zeros_like(v[:, 0]))


@register("reward")
def off_path_braking(env, mu: float | None = None, g: float = 9.81, min_speed_mps: float = 0.05, power: float = 2.0,
                     window_s: float | None = None) -> torch.Tensor:
    """(clip(a_brake / (μ·g), 0, 1))^power after the turn command, 0 before it: a_brake the centre of
    mass's deceleration (m/s², `env.com`) against its velocity off the ideal path (`off_path_speed`'s
    velocity, taken from the centre of mass), so 1 while the floor's whole friction cone brakes that
    velocity; μ is `sim.floor_friction` unless given. 0 while the off-path speed is below `min_speed_mps`
    (no direction to brake) and for the first two steps after a reset (no acceleration measured yet).

    Not in the paper (ours, session 19; off unless configured). An objective term (k > 0). Over 22 turn
    checkpoints the share of the feet's friction that pushes against this velocity (`useful`, 0.43–0.52 of
    μF_n) ranks the push-out best (Spearman −0.76; docs/results/turn-grip-session18/): the robots brake
    the wrong way gently, well inside the cone. Summed over a turn the plain deceleration (power 1) is the
    off-path speed removed, the same for any braking rate; `power` 2 pays braking at the cone's edge over
    the same braking spread thin. The centre of mass, not the trunk: the arm's swing cannot pay it.
    `window_s` pays only that long after the command (null: to the episode's end): a turn that brakes
    for longer then cannot collect more (rescored, docs/results/turn-braking-session19/).
    """
    mu = float(env.cfg.sim.floor_friction) if mu is None else float(mu)
    c = env.commands
    w = _off_heading(env.com.vel_w[:, :2], c.heading)
    speed = w.norm(dim=-1)
    decel = -(env.com.acc_w[:, :2] * w).sum(dim=-1) / speed.clamp_min(1e-6)
    value = (decel / (mu * g)).clamp(0.0, 1.0) ** power
    on = c.turned & env.com.valid & (speed > min_speed_mps)
    if window_s is not None:
        on = on & (env.episode_length_buf - c.turn_step < round(float(window_s) / env.dt))  # control steps
    return torch.where(on, value, torch.zeros_like(value))
