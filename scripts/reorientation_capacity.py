"""How far can each robot turn its body toward upright in the first 0.5 s of a drop, by its joints alone?

A physics check, independent of any policy: the robot is released at rest, pitched by ANGLE about its
body y axis (as `task=aerial`; `--axis x`: rolled), and its PD targets follow open-loop two-phase joint targets
(nominal + δ₁ until t_switch, then nominal + δ₂) found by random search. Reported per robot: the
largest rotation of body z toward world z within 0.5 s (the paper's Fig. 5 quantity; paper: 15°, 50°,
65° for none, WidowX, ViperX, reached by its trained policies).

    python scripts/reorientation_capacity.py [--angle 105] [--samples 400] [--joints arm|legs|all] [--axis x|y]
        [--set arm.dynamics=servo ...] [--paper-terminations [--limit leg_torque_sq=inf ...]]

C MuJoCo on the CPU (same assembled model as training); deterministic for a given --seed.
"""

from __future__ import annotations

import argparse
import math

import mujoco
import numpy as np
from omegaconf import OmegaConf

from tailwarp.robots import build_robot
from tailwarp.robots.assembly import load_robot_cfg

HORIZON_S = 0.5


PAPER_LIMITS = {"smooth": 2.0, "leg_torque_sq": 180.0, "leg_pos_sq": 5.0}  # conf/task/aerial.yaml terminations


def rollout(mjm, robot, q0, targets, t_switch, dt_ctrl=0.02, limits=None):
    """Best rotation toward upright (deg) within HORIZON_S. With `limits` (PAPER_LIMITS), the plan obeys
    the aerial task's constraint terminations: the PD targets move toward the plan's targets by at most
    ‖Δq_des‖² = smooth per control step (a ramp, instead of a jump), and a plan whose legs exceed
    ‖τ‖² > leg_torque_sq or ‖q − q_nominal‖² > leg_pos_sq at a control step ends there (as training would)."""
    d = mujoco.MjData(mjm)
    d.qpos[:] = q0
    d.ctrl[:] = robot.nominal_joint_pos
    mujoco.mj_forward(mjm, d)
    tilt0 = math.acos(np.clip(d.xmat[robot.trunk_body_id][8], -1, 1))
    best = 0.0
    steps = int(round(HORIZON_S / mjm.opt.timestep))
    per_ctrl = int(round(dt_ctrl / mjm.opt.timestep))
    legs = robot.leg_ids
    for k in range(steps):
        if k % per_ctrl == 0:
            if limits is not None and k > 0:
                tau, q = d.actuator_force[legs], d.qpos[robot.qpos_adr[legs]]
                if (tau @ tau > limits["leg_torque_sq"]
                        or np.sum((q - robot.nominal_joint_pos[legs]) ** 2) > limits["leg_pos_sq"]):
                    break  # terminated
            goal = targets[0] if k * mjm.opt.timestep < t_switch else targets[1]
            step = goal - d.ctrl
            if limits is not None:
                norm_sq = float(step @ step)
                if norm_sq > limits["smooth"]:
                    step = step * math.sqrt(limits["smooth"] / norm_sq)
            d.ctrl[:] = d.ctrl + step
        mujoco.mj_step(mjm, d)
        tilt = math.acos(np.clip(d.xmat[robot.trunk_body_id][8], -1, 1))
        best = max(best, tilt0 - tilt)
    return math.degrees(best)


def capacity(name, angle_deg, samples, joints, rng, sim_cfg, axis="y", overrides=(), limits=None):
    robot_cfg = OmegaConf.merge(load_robot_cfg(name), OmegaConf.from_dotlist(list(overrides)))
    robot = build_robot(robot_cfg, sim_cfg)
    mjm = robot.mjm
    q0 = mjm.qpos0.copy()
    q0[robot.qpos_adr] = robot.nominal_joint_pos
    q0[2] = 2.0
    a = math.radians(angle_deg)
    s = math.sin(a / 2)
    q0[3:7] = [math.cos(a / 2), s, 0.0, 0.0] if axis == "x" else [math.cos(a / 2), 0.0, s, 0.0]  # roll / pitch
    ids = {"arm": robot.arm_ids, "legs": robot.leg_ids, "all": np.arange(len(robot.nominal_joint_pos))}[joints]
    if len(ids) == 0:
        return 0.0, None
    lo, hi = robot.joint_range[:, 0], robot.joint_range[:, 1]
    best, best_plan = -1.0, None
    for _ in range(samples):
        targets = np.tile(robot.nominal_joint_pos, (2, 1))
        targets[:, ids] = rng.uniform(lo[ids], hi[ids], size=(2, len(ids)))
        t_switch = rng.uniform(0.0, HORIZON_S)
        r = rollout(mjm, robot, q0, targets, t_switch, limits=limits)
        if r > best:
            best, best_plan = r, (targets[:, ids].round(2).tolist(), round(t_switch, 3))
    return best, best_plan


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--angle", type=float, default=105.0)
    ap.add_argument("--samples", type=int, default=400)
    ap.add_argument("--joints", choices=("arm", "legs", "all"), default="all")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--robots", default="none,widowx,viperx")
    ap.add_argument("--axis", choices=("x", "y"), default="y", help="y: pitch (task.start.axis default), x: roll")
    ap.add_argument("--set", nargs="*", default=[], metavar="KEY=VALUE",
                    help="robot config overrides, e.g. arm.dynamics=servo (robots without an arm ignore arm.*)")
    ap.add_argument("--paper-terminations", action="store_true",
                    help="obey the aerial constraint terminations (smoothness ramp, leg torque and position limits)")
    ap.add_argument("--limit", nargs="*", default=[], metavar="KEY=VALUE",
                    help=f"with --paper-terminations: change one limit, e.g. leg_torque_sq=inf (keys {sorted(PAPER_LIMITS)})")
    args = ap.parse_args()
    limits = None
    if args.paper_terminations:
        limits = dict(PAPER_LIMITS)
        for item in args.limit:
            key, _, value = item.partition("=")
            if key not in limits:
                ap.error(f"--limit {item}: unknown key {key!r}; keys: {sorted(limits)}")
            limits[key] = float(value)
    elif args.limit:
        ap.error("--limit needs --paper-terminations")
    sim_cfg = OmegaConf.load(__file__.rsplit("/scripts/", 1)[0] + "/conf/sim/default.yaml")
    for name in args.robots.split(","):
        rng = np.random.default_rng(args.seed)
        overrides = [o for o in args.set if name != "none" or not o.startswith("arm.")]
        best, plan = capacity(name, args.angle, args.samples, args.joints, rng, sim_cfg, args.axis, overrides, limits)
        print(f"{name:7s} joints={args.joints:4s} axis={args.axis}{' limits ' + str(limits) if limits else ''} drop {args.angle:.0f}°: best rotation toward upright in 0.5 s "
              f"{best:5.1f}° over {args.samples} open-loop plans (switch at {plan[1] if plan else '-'} s)", flush=True)


if __name__ == "__main__":
    main()
