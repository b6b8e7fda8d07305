"""Which joints trip the aerial smoothness termination (‖q_des,t − q_des,t−1‖² > 2), and how much of
it is exploration noise? A diagnosis on the CPU, for docs/training.md.

    python scripts/diagnose_smoothness.py [--zoo runs/zoo] [--robots none,widowx,viperx] [--worlds 256] [--steps 100]

For each shipped aerial policy: its training config (constraint terminations on), actions = the
actor's mean (`mean`) or the mean plus the policy's own Gaussian noise (`sampled`, as in training).
Prints how episodes ended, the share of ‖Δq_des‖² from legs and arm at the steps where the smoothness
rule fired, and the policy's std. Then a Monte Carlo table: for independent noise of std σ on n
joints, the chance per control step that noise alone exceeds the limit.
"""

from __future__ import annotations

import argparse

import numpy as np
import torch
from omegaconf import OmegaConf

from tailwarp.env import make_env
from tailwarp.eval.policy import build_actor
from tailwarp.runs import load_policy_checkpoint


def diagnose(folder: str, worlds: int, steps: int, sample: bool, seed: int = 0) -> dict:
    cfg = OmegaConf.load(f"{folder}/config.yaml")
    cfg.device, cfg.num_envs = "cpu", worlds
    env = make_env(cfg)
    try:
        ckpt = load_policy_checkpoint(folder)
        actor, _ = build_actor(ckpt, cfg, env.get_observations())
        std = ckpt["actor_state_dict"]["distribution.std_param"]
        g = torch.Generator().manual_seed(seed)
        obs = env.get_observations()
        a_prev = torch.zeros(env.num_envs, env.num_actions)
        contrib = torch.zeros(env.num_actions)
        ends: dict[str, int] = {}
        for _ in range(steps):
            with torch.no_grad():
                a = actor(obs)
            if sample:
                a = a + std * torch.randn(a.shape, generator=g)
            a = a.clamp(-env.action_clip, env.action_clip)
            d2 = (env.action_scale * (a - a_prev)) ** 2
            obs, _, done, extras = env.step(a)
            fired = extras["termination"]["smoothness"]
            contrib += d2[fired].sum(0)
            for name, mask in extras["termination"].items():
                ends[name] = ends.get(name, 0) + int(mask.sum())
            a_prev = torch.where(done[:, None], torch.zeros_like(a), a)  # a reset world restarts at nominal
        total = float(contrib.sum())
        legs = len(env.leg_ids)
        return {"ends": ends, "legs_share": float(contrib[:legs].sum()) / total if total else float("nan"),
                "arm_share": float(contrib[legs:].sum()) / total if total else float("nan"),
                "std_legs": float(std[:legs].mean()), "std_arm": float(std[legs:].mean()) if len(std) > legs else None}
    finally:
        env.close()


def noise_table(joints=(12, 18), sigmas=(0.4, 0.5, 0.6, 0.66), scale=0.3, limit=2.0, n=400_000, seed=0):
    rng = np.random.default_rng(seed)
    rows = []
    for nj in joints:
        for s in sigmas:
            d = scale * (rng.normal(0, s, (n, nj)) - rng.normal(0, s, (n, nj)))
            p = float(((d**2).sum(1) > limit).mean())
            rows.append((nj, s, p, (1 - p) ** 30))
    return rows


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--zoo", default="runs/zoo")
    ap.add_argument("--robots", default="none,widowx,viperx")
    ap.add_argument("--worlds", type=int, default=256)
    ap.add_argument("--steps", type=int, default=100)
    args = ap.parse_args()
    for robot in args.robots.split(","):
        for sample in (False, True):
            r = diagnose(f"{args.zoo}/aerial-{robot}", args.worlds, args.steps, sample)
            print(f"{robot:7s} {'sampled' if sample else 'mean   '} ends {r['ends']}; ||dq_des||^2 at smoothness ends: "
                  f"legs {r['legs_share']:.2f}, arm {r['arm_share']:.2f}; std legs {r['std_legs']:.3f}"
                  + (f", arm {r['std_arm']:.3f}" if r["std_arm"] is not None else ""), flush=True)
    print("noise alone: joints, std, P(||dq_des||^2 > 2) per step, P(30 steps without)")
    for nj, s, p, surv in noise_table():
        print(f"  {nj:2d}  {s:.2f}  {p:.4f}  {surv:.3f}")


if __name__ == "__main__":
    main()
