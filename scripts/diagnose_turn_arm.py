"""What does the WidowX turn policy do with its arm in a 135° turn, and what is that worth?

    python scripts/diagnose_turn_arm.py [--zoo runs/zoo] [--speeds 3.0,4.5] [--repeats 8] [--arm-noise 0.8]
        [--command-spread-s 0.4]

The paper (Fig. dis1): while turning, the arm swings to the side opposite the centrifugal force (the
inside of the turn) and back to the centre after it. For the shipped WidowX turn policy, in the
evaluation's turn protocol (tailwarp.eval.protocols.run_turn, its config, mean actions), this prints
per commanded speed:
- the arm's lateral offset: the mass-weighted mean of the arm bodies' origins relative to the trunk,
  along the trunk's heading-frame y axis, signed so that + is the inside of the turn; averaged over the
  0.5 s before the command and over the 1 s after it, and its peak in that second (mean over episodes);
- falls and the median push-out (the evaluation's definition), as trained and with the arm held at
  its nominal pose (its actions set to 0, the legs still the policy's). A what-if: the legs' policy
  was trained with the arm moving, so holding it is off their training distribution;
- and with the arm frozen at the command (tailwarp.eval.policy.arm_frozen_from: from the command on its
  actions stay at those chosen just before it, a pose of the running gait): the arm stops answering the
  turn, without being put where the legs never saw it;
- with `--arm-noise STD`, also with noise of that std added to the arm's actions (the legs' mean
  actions unchanged): the arm as PPO samples it in training (the preset's cap, 0.8), which the legs
  learn to ride;
- what the arm's motion costs: Table I's joint-velocity, torque and smoothness penalties (k·f per
  step, the task's coefficients) over the legs' and the arm's joints, in the second after the command.
"""

from __future__ import annotations

import argparse
import math

import numpy as np
import torch

from tailwarp.env import make_env
from tailwarp.eval.policy import arm_action_columns, arm_frozen_from, arm_held, folder_policy
from tailwarp.eval.protocols import TurnSettings, folder_eval_config, run_turn, turn_freeze_steps
from tailwarp.terms.rewards import action_smoothness, joint_vel_sq, torque_sq

PENALTIES = (("joint_velocity", joint_vel_sq), ("torque", torque_sq), ("smoothness", action_smoothness))


def arm_lateral_m(env) -> torch.Tensor:
    """`[N]` lateral offset (m) of the arm's mass-weighted body origins from the trunk, along the
    trunk's heading-frame y axis (left +)."""
    ids = torch.tensor(np.array(env.robot.arm_body_ids), dtype=torch.long)
    mass = torch.tensor(env.robot.mjm.body_mass[np.array(env.robot.arm_body_ids)], dtype=torch.float32)
    p = (env.sim.xpos[:, ids].cpu() * mass[None, :, None]).sum(1) / mass.sum()
    d = p - env.state.base_pos_w.cpu()
    yaw = env.state.base_yaw.cpu()
    return -torch.sin(yaw) * d[:, 0] + torch.cos(yaw) * d[:, 1]


def arm_noisy(policy, arm_columns: torch.Tensor, std: float, seed: int = 0):
    """``policy`` with Gaussian noise of ``std`` (policy units) added to the arm's actions, as PPO samples
    them in training (the legs keep their mean actions): what the legs ride while they learn."""
    gen = torch.Generator().manual_seed(seed)

    def act(obs):
        a = policy(obs).clone()
        cols = arm_columns.to(a.device)
        a[:, cols] += std * torch.randn(a.shape[0], len(cols), generator=gen).to(a.device)
        return a

    return act


def run(folder: str, speeds: list[float], repeats: int, hold_arm: bool = False, arm_noise: float = 0.0,
        freeze_arm: bool = False, command_spread_s: float = 0.0) -> list[dict]:
    cfg = folder_eval_config(folder)
    s = TurnSettings(speeds_mps=tuple(speeds), repeats=repeats, command_spread_s=command_spread_s)
    env = make_env(cfg, num_envs=len(speeds) * repeats)
    try:
        act = folder_policy(folder, cfg, env)
        if hold_arm:
            act = arm_held(act, arm_action_columns(env))
        if arm_noise > 0:
            act = arm_noisy(act, arm_action_columns(env), arm_noise)
        if freeze_arm:  # from the step before the command (the policy's arm answers it at once), as eval.freeze_arm
            act = arm_frozen_from(act, arm_action_columns(env), turn_freeze_steps(env, s))
        lateral, penalties = [], []
        general = cfg.task.rewards.general
        k = [float(general[name].k) for name, _ in PENALTIES]

        def policy(obs):
            lateral.append(arm_lateral_m(env))  # the state the action is chosen in
            penalties.append(torch.stack([torch.stack([ki * fn(env, joints=j) for ki, (_, fn) in zip(k, PENALTIES)])
                                          for j in ("legs", "arm")]))  # [2, 3, N]
            return act(obs)

        traces, _ = run_turn(env, policy, s)
        lat = torch.stack(lateral).numpy()  # [T, N]; step k's state is t = k·dt
        pen = torch.stack(penalties).numpy()  # [T, 2 (legs, arm), 3 (PENALTIES), N]
        t = env.dt * np.arange(lat.shape[0])
        sign = math.copysign(1.0, s.turn_angle_deg)  # + = toward the inside of the turn
        rows = []
        for v in speeds:
            idx = [i for i, tr in enumerate(traces) if tr.speed_mps == v]
            ok = [i for i in idx if traces[i].fell_at_s is None]
            # each world's own windows (its command time differs with a spread)
            before = {i: (t >= traces[i].t_cmd - 0.5) & (t < traces[i].t_cmd) for i in ok}
            after = {i: (t >= traces[i].t_cmd) & (t < traces[i].t_cmd + 1.0) for i in ok}
            push = [traces[i].metrics()["pushout_max_m"] for i in ok]

            def mean(x, window):  # x [T, ..., N]: the mean of ok worlds' samples in their windows
                return float(np.mean(np.concatenate([x[window[i], ..., i].ravel() for i in ok]))) if ok else math.nan

            rows.append({
                "speed": v, "falls": len(idx) - len(ok), "episodes": len(idx),
                "pushout_m": float(np.median(push)) if push else math.nan,
                "lateral_before_m": sign * mean(lat, before),
                "lateral_after_m": sign * mean(lat, after),
                "lateral_peak_m": float(np.mean([(sign * lat[after[i], i]).max() for i in ok])) if ok else math.nan,
                "penalties": {part: {name: mean(pen[:, p, j], after) for j, (name, _) in enumerate(PENALTIES)}
                              for p, part in enumerate(("legs", "arm"))},
            })
        return rows
    finally:
        env.close()


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--zoo", default="runs/zoo")
    ap.add_argument("--speeds", default="3.0,4.5")
    ap.add_argument("--repeats", type=int, default=8)
    ap.add_argument("--command-spread-s", type=float, default=0.0,
                    help="draw each repeat's command time over this many seconds (eval.turn.command_spread_s; 0.4 is two strides)")
    ap.add_argument("--arm-noise", type=float, default=0.0,
                    help="also run with this std of noise on the arm's actions (the preset's 0.8: training's)")
    args = ap.parse_args(argv)
    speeds = [float(v) for v in args.speeds.split(",")]
    torch.manual_seed(0)
    print("| policy | commanded (m/s) | falls | median push-out (m) | arm lateral offset, 0.5 s before / 1 s after the command / peak after (m, + = inside) |")
    print("|---|---|---|---|---|")
    variants = [("as trained", {}), ("arm held at nominal", {"hold_arm": True}),
                ("arm frozen at the command", {"freeze_arm": True})]
    if args.arm_noise > 0:
        variants.append((f"arm noise std {args.arm_noise:g}", {"arm_noise": args.arm_noise}))
    rows = {label: run(f"{args.zoo}/turn-widowx", speeds, args.repeats, command_spread_s=args.command_spread_s, **kw)
            for label, kw in variants}
    for label, _ in variants:
        for r in rows[label]:
            print(f"| {label} | {r['speed']:g} | {r['falls']}/{r['episodes']} | {r['pushout_m']:.2f} | "
                  f"{r['lateral_before_m']:+.3f} / {r['lateral_after_m']:+.3f} / {r['lateral_peak_m']:+.3f} |")
    names = [name for name, _ in PENALTIES]
    print(f"\nTable I penalties, k·f per step in the second after the command, legs / arm ({', '.join(names)}):")
    print("| policy | commanded (m/s) | " + " | ".join(names) + " |")
    print("|---|---|" + "---|" * len(names))
    for label, _ in variants:
        for r in rows[label]:
            pen = r["penalties"]
            print(f"| {label} | {r['speed']:g} | " + " | ".join(f"{pen['legs'][n]:.3f} / {pen['arm'][n]:.3f}" for n in names) + " |")


if __name__ == "__main__":
    main()
