"""Why do the shipped aerial policies not land? What touches the floor first, when, and at what tilt.

    python scripts/diagnose_landing.py [--zoo runs/zoo] [--robots none,widowx,viperx] [--hold-arm-at S ...]
                                       [--heights 0.6,0.9 --angles 0,20]

For each shipped aerial policy, the evaluation's 12 drops (1.5–2.25 m × 90–120°, the evaluation
config: constraint rules off, mean actions). Per drop it prints the first floor contact of a foot and
of anything else (the body it belongs to: trunk, a leg link, an arm link), with the time and the
body tilt then, and whether the drop is a landing by the evaluation's rule (tailwarp.eval.metrics),
also with the arm's links allowed to touch the floor (the paper's rule, "collision with ground
except for feet", counts them; this shows how much of the failure is the arm's).

`--hold-arm-at S`: a what-if. From S seconds after release the arm's actions are frozen at their
value at S (the legs stay with the policy), to see whether holding the arm where the policy has
swung it would land the robot. Several values may be given; `none` is the policy as trained.
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

import mujoco
import numpy as np
import torch

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from tailwarp.env import make_env  # noqa: E402
from tailwarp.eval import metrics as M  # noqa: E402
from tailwarp.eval.policy import folder_policy  # noqa: E402
from tailwarp.eval.protocols import AerialSettings, folder_eval_config  # noqa: E402


def body_name(mjm, geom: int) -> str:
    return mujoco.mj_id2name(mjm, mujoco.mjtObj.mjOBJ_BODY, int(mjm.geom_bodyid[geom]))


def floor_contacts(env, seen: np.ndarray, step: int, out: dict) -> np.ndarray:
    """Record, per world not yet `seen`, the non-foot bodies touching the floor at this step; return
    `[N] bool`: worlds with a floor contact of a body that is neither a foot nor an arm link."""
    g1, g2, world, valid = (x.cpu() for x in env.sim.contact_pairs())
    floor = int(env.robot.floor_geom_id)
    feet = set(int(g) for g in env.robot.foot_geom_ids)
    other = torch.where(g1 == floor, g2, g1)
    hit = valid & ((g1 == floor) | (g2 == floor))
    mjm = env.robot.mjm
    legs_or_trunk = np.zeros(len(seen), dtype=bool)
    for g, w in zip(other[hit].tolist(), world[hit].tolist()):
        if g in feet:
            continue
        name = body_name(mjm, g)
        legs_or_trunk[w] |= not name.startswith("arm_")
        if not seen[w]:
            out.setdefault(w, (step, set()))[1].add(name)
    for w in out:
        seen[w] = True
    return legs_or_trunk


def arm_lowest(env) -> torch.Tensor:
    """`[N]` height of the arm's lowest point above the floor (m), NaN for the robot without an arm."""
    if len(env.arm_geoms) == 0:
        return torch.full((env.num_envs,), float("nan"))
    return env.arm_geoms.lowest_z(env.sim.geom_xpos, env.sim.geom_xmat).min(dim=1).values.clone()


def run(folder: Path, hold_s: float | None, settings: AerialSettings) -> list[dict]:
    cfg = folder_eval_config(folder)
    # no auto-reset at the first body contact: the contact pool is then read consistently after each
    # step (a reset recomputes it for the reset worlds). The landing verdict is unchanged: a drop whose
    # body touches the floor has failed either way.
    cfg.task.terminations.body_contact = None
    cells = [(h, a) for h in settings.heights_m for a in settings.angles_deg]
    env = make_env(cfg, num_envs=len(cells))
    try:
        act = folder_policy(folder, cfg, env)
        steps = int(round(settings.horizon_s / env.dt))
        env.max_episode_length = steps + 2
        obs = env.reset_all(start={"height_m": torch.tensor([c[0] for c in cells]),
                                   "angle_deg": torch.tensor([c[1] for c in cells])})
        arm = torch.arange(len(env.leg_ids), env.num_actions)
        held = None
        seen = np.zeros(len(cells), dtype=bool)
        nonfoot: dict[int, tuple[int, set]] = {}
        t, tilt, feet, body = [0.0], [env.state.tilt_rad.clone()], [env.state.foot_contact.clone()], [env.state.nonfoot_contact.clone()]
        not_arm = [np.zeros(len(cells), dtype=bool)]
        arm_low = [arm_lowest(env)]
        for k in range(1, steps + 1):
            a = act(obs)
            if hold_s is not None and len(arm) and k * env.dt > hold_s:
                held = a[:, arm].clone() if held is None else held
                a[:, arm] = held
            obs, _, done, extras = env.step(a)
            not_arm.append(floor_contacts(env, seen, k, nonfoot))
            if done.any():
                raise RuntimeError(f"step {k}: a world ended although no failure rule is on")
            t.append(k * env.dt)
            tilt.append(env.state.tilt_rad.clone())
            feet.append(env.state.foot_contact.clone())
            body.append(env.state.nonfoot_contact.clone())
            arm_low.append(arm_lowest(env))
        tilt_a, feet_a, body_a = (torch.stack(x).numpy() for x in (tilt, feet, body))
        t_a, not_arm_a, arm_low_a = np.asarray(t), np.stack(not_arm), torch.stack(arm_low).numpy()
        rows = []
        for i, (h, ang) in enumerate(cells):
            end = len(t_a)
            foot_k = np.flatnonzero(feet_a[:end, i].any(axis=1))
            step, bodies = nonfoot.get(i, (None, set()))
            rows.append({
                "height_m": h, "angle_deg": ang,
                "feet_at_s": float(t_a[foot_k[0]]) if foot_k.size else None,
                "tilt_at_feet_deg": float(np.degrees(tilt_a[foot_k[0], i])) if foot_k.size else None,
                "nonfoot_at_s": float(step * env.dt) if step is not None else None,
                "nonfoot_bodies": sorted(bodies),
                # the arm's lowest point above the floor when the feet first touch (m; NaN without an arm)
                "arm_low_at_feet_m": float(arm_low_a[foot_k[0], i]) if foot_k.size else None,
                "landing": M.landing_success(t_a[:end], tilt_a[:end, i], feet_a[:end, i], body_a[:end, i]),
                # the same rule, with the arm's links allowed to touch the floor
                "landing_arm_may_touch": M.landing_success(t_a[:end], tilt_a[:end, i], feet_a[:end, i], not_arm_a[:end, i]),
            })
        return rows
    finally:
        env.close()


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--zoo", type=Path, default=Path("runs/zoo"))
    ap.add_argument("--robots", default="none,widowx,viperx")
    ap.add_argument("--hold-arm-at", nargs="*", default=["none"], help="seconds, or none")
    ap.add_argument("--heights", default=None, help="drop heights (m), comma-separated; default: the evaluation's")
    ap.add_argument("--angles", default=None, help="drop angles (deg), comma-separated; default: the evaluation's")
    args = ap.parse_args()
    settings = AerialSettings()
    if args.heights:
        settings.heights_m = tuple(float(x) for x in args.heights.split(","))
    if args.angles:
        settings.angles_deg = tuple(float(x) for x in args.angles.split(","))
    torch.manual_seed(0)
    for robot in args.robots.split(","):
        for hold in args.hold_arm_at:
            hold_s = None if hold == "none" else float(hold)
            if hold_s is not None and robot == "none":
                continue
            rows = run(args.zoo / f"aerial-{robot}", hold_s, settings)
            label = "as trained" if hold_s is None else f"arm held from {hold_s:g} s"
            arm_first = sum(any(b.startswith("arm_") for b in r["nonfoot_bodies"]) for r in rows)
            print(f"\n{robot}, {label}: {sum(r['landing'] for r in rows)}/{len(rows)} landings; "
                  f"{sum(r['landing_arm_may_touch'] for r in rows)}/{len(rows)} if the arm may touch the floor; "
                  f"an arm link among the first non-foot contacts in {arm_first}/{len(rows)}")
            print("  drop         | feet touch (s, tilt °, arm's lowest point) | first non-foot contact (s: bodies)")
            for r in rows:
                ft = "–" if r["feet_at_s"] is None else (f"{r['feet_at_s']:.2f} s, {r['tilt_at_feet_deg']:.0f}°, "
                                                         f"arm {r['arm_low_at_feet_m']:.2f} m")
                nf = "–" if r["nonfoot_at_s"] is None else f"{r['nonfoot_at_s']:.2f} s: {', '.join(r['nonfoot_bodies'])}"
                print(f"  {r['height_m']:.2f} m {r['angle_deg']:3.0f}° | {ft:34s} | {nf}{'  LANDED' if r['landing'] else ''}")


if __name__ == "__main__":
    main()
