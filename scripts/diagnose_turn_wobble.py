"""Where does a turn policy earn the yaw-rate reward r_w: while turning, or wobbling about the heading
it has already reached? A diagnosis on the CPU, for docs/tasks.md (the turn section's end).

    python scripts/diagnose_turn_wobble.py [--zoo runs/zoo] [--robots none,widowx] [--worlds 128] [--steps 500]

Each shipped turn policy runs its training config with mean actions. Every world-step is put in one
of three phases: `run` (no turn command yet), `turning` (commanded, heading not yet within
`--reached-deg`), `reached` (within it once since the command, latched as `task.sections.turn_ends_deg`
does). Prints the world-steps and the mean k_w·f of r_w (k_w = 3, the turn section's coefficient) in
each: a policy that earns as much in `reached` as in `turning` is paid for yaw wobble.
"""

from __future__ import annotations

import argparse
import math

import torch
from omegaconf import OmegaConf

from tailwarp.env import make_env
from tailwarp.eval.policy import build_actor
from tailwarp.math3d import wrap_to_pi
from tailwarp.runs import load_policy_checkpoint
from tailwarp.terms.rewards import yaw_rate

PHASES = ("run", "turning", "reached")


def diagnose(folder: str, worlds: int, steps: int, reached_deg: float = 10.0, k_w: float = 3.0) -> dict:
    """`{phase: {"steps": int, "k_w_f": float}}` over `worlds × steps` world-steps of mean actions."""
    cfg = OmegaConf.load(f"{folder}/config.yaml")
    cfg.device, cfg.num_envs = "cpu", worlds
    env = make_env(cfg)
    try:
        actor, _ = build_actor(load_policy_checkpoint(folder), cfg, env.get_observations())
        params = dict(cfg.task.rewards.objective.yaw_rate.get("params") or {})
        obs = env.get_observations()
        sums = torch.zeros(len(PHASES), dtype=torch.float64)
        counts = torch.zeros(len(PHASES), dtype=torch.long)
        reached = torch.zeros(env.num_envs, dtype=torch.bool)
        for _ in range(steps):
            with torch.no_grad():
                obs, _, done, _ = env.step(actor(obs))
            r = k_w * yaw_rate(env, **params)  # after the step, before the next: the state of this step
            err = wrap_to_pi(env.commands.heading - env.state.base_yaw).abs()
            turned = env.commands.turned
            reached = turned & (reached | (err < math.radians(reached_deg)))
            for i, mask in enumerate((~turned, turned & ~reached, reached)):
                sums[i] += r[mask].double().sum()
                counts[i] += int(mask.sum())
            reached &= ~done
        return {p: {"steps": int(counts[i]), "k_w_f": float(sums[i] / counts[i]) if counts[i] else float("nan")}
                for i, p in enumerate(PHASES)}
    finally:
        env.close()


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--zoo", default="runs/zoo")
    ap.add_argument("--robots", default="none,widowx")
    ap.add_argument("--worlds", type=int, default=128)
    ap.add_argument("--steps", type=int, default=500)
    ap.add_argument("--reached-deg", type=float, default=10.0)
    args = ap.parse_args(argv)
    print(f"| policy | {' | '.join(f'{p}: world-steps, mean k_w·f' for p in PHASES)} |")
    print("|---|" + "---|" * len(PHASES))
    for robot in args.robots.split(","):
        out = diagnose(f"{args.zoo}/turn-{robot}", args.worlds, args.steps, args.reached_deg)
        print(f"| turn-{robot} | " + " | ".join(f"{out[p]['steps']}, {out[p]['k_w_f']:.2f}" for p in PHASES) + " |")


if __name__ == "__main__":
    main()
