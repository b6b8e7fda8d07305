"""When does a 135° turn's push-out happen: while the turn section's rewards apply, or after?

    python scripts/diagnose_turn_timing.py [--zoo runs/zoo] [--robots none,widowx] [--speeds 3.0,4.5] [--repeats 8]

The turn section (Table II's "turn" column: the yaw-rate reward on, the orientation and arm-position
penalties off) ends, with `task.sections.turn_ends_deg` (ours, session 6), once the heading is within
that many degrees of the commanded one. The push-out (tailwarp.eval.metrics.pushout_max_m) keeps
growing while the robot still carries its old velocity. This prints per policy and commanded speed,
as medians over the episodes without a fall (the evaluation's turn protocol, mean actions):
- when the turn section ends (s after the command; the heading's first time within turn_ends_deg);
- when the push-out reaches its maximum (s after the command);
- the push-out at the section's end and its maximum (m), and the share of it accrued after the end.
A large share after the end means the policy must kill most of its sideways momentum under the run
section's rewards, where the arm is pulled back to its nominal pose (k_arm −15) and the body held
level (k_ori −100): the paper's tail motion would be penalised just when it could help.
"""

from __future__ import annotations

import argparse
import math

import numpy as np
import torch

from tailwarp.env import make_env
from tailwarp.eval import metrics as M
from tailwarp.eval.policy import folder_policy
from tailwarp.eval.protocols import TurnSettings, folder_eval_config, run_turn


def timing(t, xy, yaw, t_cmd: float, heading_after_rad: float, ends_deg: float) -> dict:
    """Of one turn trace: the section's end and the push-out's maximum (s after the command), the
    push-out at the end and at its maximum (m). The end is NaN if the heading never came within
    `ends_deg` of the command (then the whole push-out counts as during the section)."""
    t = np.asarray(t, dtype=float)
    xy = np.asarray(xy, dtype=float).reshape(-1, 2)
    after = t >= t_cmd
    p_cmd = M.interp_at(t, xy, t_cmd)
    d = M.distance_to_ray(xy[after], p_cmd, heading_after_rad)
    err = np.abs(M.wrap_angle(np.asarray(yaw, dtype=float)[after] - heading_after_rad))
    inside = np.nonzero(err <= math.radians(ends_deg))[0]
    ta = t[after] - t_cmd
    k_max = int(np.argmax(d))
    if inside.size == 0:
        return {"end_s": math.nan, "max_s": float(ta[k_max]), "at_end_m": float(d.max()), "max_m": float(d.max())}
    k_end = int(inside[0])
    return {"end_s": float(ta[k_end]), "max_s": float(ta[k_max]), "at_end_m": float(d[: k_end + 1].max()),
            "max_m": float(d.max())}


def run(folder: str, speeds: list[float], repeats: int) -> list[dict]:
    cfg = folder_eval_config(folder)
    ends = cfg.task.sections.get("turn_ends_deg")
    ends_deg = 180.0 if ends is None else float(ends)  # open section: never ends within the episode
    s = TurnSettings(speeds_mps=tuple(speeds), repeats=repeats)
    env = make_env(cfg, num_envs=len(speeds) * repeats)
    try:
        traces, _ = run_turn(env, folder_policy(folder, cfg, env), s)
    finally:
        env.close()
    rows = []
    for v in speeds:
        ok = [tr for tr in traces if tr.speed_mps == v and tr.fell_at_s is None]
        each = [timing(tr.t, tr.xy, tr.yaw, tr.t_cmd, tr.heading_after_rad, ends_deg) for tr in ok]
        med = {k: float(np.nanmedian([e[k] for e in each])) if each else math.nan for k in ("end_s", "max_s", "at_end_m", "max_m")}
        share = [1.0 - e["at_end_m"] / e["max_m"] for e in each if e["max_m"] > 0]
        rows.append({"speed": v, "episodes": repeats, "falls": repeats - len(ok), "ends_deg": ends,
                     "share_after": float(np.median(share)) if share else math.nan, **med})
    return rows


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--zoo", default="runs/zoo")
    ap.add_argument("--robots", default="none,widowx")
    ap.add_argument("--speeds", default="3.0,4.5")
    ap.add_argument("--repeats", type=int, default=8)
    args = ap.parse_args(argv)
    speeds = [float(v) for v in args.speeds.split(",")]
    torch.manual_seed(0)
    print("| policy | commanded (m/s) | falls | turn section ends (s after the command) | push-out max at (s) | "
          "push-out at the end / max (m) | share of the push-out after the end |")
    print("|---|---|---|---|---|---|---|")
    for robot in args.robots.split(","):
        for r in run(f"{args.zoo}/turn-{robot}", speeds, args.repeats):
            print(f"| {robot} (turn_ends_deg {r['ends_deg']}) | {r['speed']:g} | {r['falls']}/{r['episodes']} | "
                  f"{r['end_s']:.2f} | {r['max_s']:.2f} | {r['at_end_m']:.2f} / {r['max_m']:.2f} | {100 * r['share_after']:.0f} % |")


if __name__ == "__main__":
    main()
