"""Can any arm motion cut the turn's push-out, with the legs of a trained policy? A search.

    python scripts/turn_arm_search.py [--folder runs/zoo/turn-widowx] [--speed 4.5] [--population 32]
        [--phases 8] [--generations 12] [--knots 6] [--window-s 1.2] [--base policy|frozen]
        [--holdout 64] [--init-plan EARLIER.json] [--out F.json] [--plot F.png]

The WidowX turn policies do not cut the push-out at 4.5 m/s (README, Results): is that the training,
or can the arm not do it here? This keeps a trained policy's legs (closed loop, mean actions) and
searches over *open-loop* arm motions after the 135° command with the cross-entropy method:
- a plan is ``knots`` arm-action offsets (policy units, ``q = q_nominal + scale·a``; one per arm joint)
  at equal times over ``window_s`` from the step before the command (where ``eval.freeze_arm`` freezes),
  linear between them and back to 0 at the window's end;
- ``--base policy``: added to the policy's own arm actions (the zero plan is the policy as trained, so
  the search asks what it could gain *beyond* the policy's answer); ``--base frozen``: added to the arm
  frozen at the command (the zero plan is ``eval.freeze_arm``'s arm; the arm's whole answer is the plan);
- each candidate runs the turn at ``speed`` with its command at ``phases`` times over two strides (the
  evaluation's ``command_spread_s = 0.4``, draws of ``--search-seed``, the same for every candidate); its
  cost is the mean over them of the push-out (the evaluation's definition), a fall counting
  ``--fall-cost-m``;
- the best mean plan is then measured against the zero plan on ``--holdout`` turns with the evaluation's
  own command spread (``spread_seed = 0``, the turn protocol of ``mode=eval +eval.turn.repeats=64``),
  both in one batch: falls, median and mean push-out, paired by command time (a sign test), and the
  arm's lateral offset (diagnose_turn_arm.arm_lateral_m, + = the inside of the turn).

About 20 s a generation on 2 CPU cores at the defaults (256 worlds); the first call compiles (~40 s).
The open-loop arm cannot react to the legs' state, so what it finds is a lower bound on what an arm
could give these legs; the legs, trained with the policy's own arm, do not adapt to it.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from pathlib import Path

import numpy as np
import torch

sys.path.insert(0, str(Path(__file__).resolve().parent))
from diagnose_turn_arm import arm_lateral_m  # noqa: E402

from tailwarp.env import make_env  # noqa: E402
from tailwarp.eval.metrics import sign_test_p  # noqa: E402
from tailwarp.eval.policy import arm_action_columns, arm_frozen_from, folder_policy  # noqa: E402
from tailwarp.eval.protocols import TurnSettings, folder_eval_config, run_turn, turn_freeze_steps  # noqa: E402


def plan_offsets(plans: torch.Tensor, window_steps: int) -> torch.Tensor:
    """`[P, window_steps, A]` per-step offsets of ``plans`` `[P, K, A]`: knot j at step
    j·window_steps/K, linear between knots and from the last knot down to 0 at ``window_steps``."""
    P, K, A = plans.shape
    knots = torch.cat([plans, torch.zeros(P, 1, A, dtype=plans.dtype)], 1)  # [P, K+1, A]
    u = torch.arange(window_steps, dtype=plans.dtype) * K / window_steps  # knot coordinate of each step
    j = u.floor().long().clamp(max=K - 1)
    w = (u - j).view(1, -1, 1)
    return knots[:, j] * (1 - w) + knots[:, j + 1] * w


def with_plan(policy, arm_columns: torch.Tensor, offsets: torch.Tensor, start) -> callable:
    """``policy`` whose arm actions in world i get ``offsets[i, k - start[i]]`` (`[N, W, A]`) at call
    k for ``start[i] <= k < start[i] + W``: batched, no host sync."""
    start_t, state = torch.as_tensor(start, dtype=torch.long), {"k": 0}
    W = offsets.shape[1]

    def act(obs):
        a = policy(obs).clone()
        cols = arm_columns.to(a.device)
        idx = state["k"] - start_t.to(a.device)
        inside = ((idx >= 0) & (idx < W)).unsqueeze(1)
        off = offsets.to(a.device)[torch.arange(a.shape[0], device=a.device), idx.clamp(0, W - 1)]
        a[:, cols] = a[:, cols] + torch.where(inside, off, torch.zeros_like(off))
        state["k"] += 1
        return a

    return act


class Turns:
    """One batch of turns with the legs of ``folder``'s policy and open-loop arm plans."""

    def __init__(self, folder: str, speed: float, worlds: int, base: str, after_s: float):
        self.cfg = folder_eval_config(folder)
        self.env = make_env(self.cfg, num_envs=worlds)
        self.policy = folder_policy(folder, self.cfg, self.env)
        self.arm = arm_action_columns(self.env)
        if self.arm.numel() == 0:
            raise ValueError(f"{folder}: its robot has no moving arm (robot none, or robot.arm_locked)")
        self.speed, self.base, self.after_s = speed, base, after_s

    def run(self, plans: torch.Tensor, repeat_of_world, s: TurnSettings, window_s: float, lateral: bool = False):
        """Each world i runs plan ``plans[i]`` `[N, K, A]` with its command at repeat ``repeat_of_world[i]``'s
        time; returns (push-out m `[N]`, fell `[N]` bool, arm lateral offset in the second after the
        command `[N]`, or None)."""
        env, s = self.env, TurnSettings(speeds_mps=(self.speed,), repeats=max(repeat_of_world) + 1,
                                        command_spread_s=s.command_spread_s, spread_seed=s.spread_seed,
                                        after_s=self.after_s)
        start = turn_freeze_steps(env, s, repeat_of_world)  # where eval.freeze_arm freezes
        act = self.policy
        if self.base == "frozen":
            act = arm_frozen_from(act, self.arm, start)
        act = with_plan(act, self.arm, plan_offsets(plans, int(round(window_s / env.dt))), start)
        lat = []
        if lateral:
            inner = act

            def act(obs):  # noqa: F811 - the same policy, recording the state each action is chosen in
                lat.append(arm_lateral_m(env))
                return inner(obs)

        traces, _ = run_turn(env, act, s, worlds=[(self.speed, r) for r in repeat_of_world])
        push = np.array([tr.metrics()["pushout_max_m"] for tr in traces])
        fell = np.array([tr.fell_at_s is not None for tr in traces])
        side = None
        if lateral:
            L = torch.stack(lat).numpy() * math.copysign(1.0, s.turn_angle_deg)  # [T, N]
            t = env.dt * np.arange(L.shape[0])
            side = np.array([L[(t >= tr.t_cmd) & (t < tr.t_cmd + 1.0), i].mean() for i, tr in enumerate(traces)])
        return push, fell, side


def search(turns: Turns, args) -> dict:
    A, K, P, R = turns.arm.numel(), args.knots, args.population, args.phases
    gen = torch.Generator().manual_seed(args.seed)
    mean, std = torch.zeros(K, A), torch.full((K, A), args.init_std)
    if args.init_plan:  # go on from an earlier search's plan (its --out file)
        mean = torch.tensor(json.loads(Path(args.init_plan).read_text())["plan"], dtype=torch.float32)
        if mean.shape != (K, A):
            raise ValueError(f"{args.init_plan}: its plan is {tuple(mean.shape)} (knots × arm joints), this search's {(K, A)}")
    spread = TurnSettings(command_spread_s=0.4, spread_seed=args.search_seed)
    repeats = [r for _ in range(P) for r in range(R)]  # world c·R + r: candidate c at phase r
    history, n_elite = [], max(2, int(round(args.elite_frac * P)))
    for g in range(args.generations):
        t0 = time.time()
        cand = mean + std * torch.randn(P, K, A, generator=gen)
        cand[0] = mean  # the current mean is always measured
        push, fell, _ = turns.run(cand.repeat_interleave(R, 0), repeats, spread, args.window_s)
        cost = np.where(fell, args.fall_cost_m, push).reshape(P, R).mean(1)
        order = np.argsort(cost)
        elite = cand[torch.as_tensor(order[:n_elite])]
        mean, std = elite.mean(0), elite.std(0).clamp(min=args.min_std)
        row = {"generation": g, "mean_plan_cost_m": float(cost[0]), "best_cost_m": float(cost[order[0]]),
               "elite_cost_m": float(cost[order[:n_elite]].mean()), "falls": int(fell.sum()),
               "std": float(std.mean()), "seconds": round(time.time() - t0, 1)}
        history.append(row)
        print(f"gen {g:2d}: mean plan {row['mean_plan_cost_m']:.3f} m, best {row['best_cost_m']:.3f}, "
              f"elite {row['elite_cost_m']:.3f}, falls {row['falls']}/{P * R}, std {row['std']:.2f} "
              f"({row['seconds']} s)", flush=True)
    return {"plan": mean, "history": history}


def holdout(turns: Turns, plan: torch.Tensor, n: int, window_s: float) -> dict:
    """The zero plan (worlds 0..n-1) and ``plan`` (n..2n-1), each over the evaluation's n spread turns."""
    s = TurnSettings(command_spread_s=0.4, spread_seed=0)
    plans = torch.cat([torch.zeros(n, *plan.shape), plan.expand(n, *plan.shape)])
    push, fell, side = turns.run(plans, list(range(n)) * 2, s, window_s, lateral=True)
    out = {}
    for name, sl in (("zero_plan", slice(0, n)), ("best_plan", slice(n, 2 * n))):
        p, f = push[sl], fell[sl]
        out[name] = {"falls": int(f.sum()), "episodes": n, "median_pushout_m": float(np.median(p[~f])) if (~f).any() else math.nan,
                     "mean_pushout_m": float(np.mean(p[~f])) if (~f).any() else math.nan,
                     "arm_lateral_after_m": float(np.nanmean(side[sl][~f])) if (~f).any() else math.nan}
    both = ~fell[:n] & ~fell[n:]
    d = push[n:][both] - push[:n][both]
    lower = int((d < 0).sum())
    out["paired"] = {"pairs": int(both.sum()), "best_lower": lower, "mean_diff_m": float(d.mean()) if d.size else math.nan,
                     "sign_test_p": sign_test_p(lower, int(d.size))}
    out["pushout_m"] = {"zero_plan": push[:n].tolist(), "best_plan": push[n:].tolist(),
                        "fell_zero": fell[:n].tolist(), "fell_best": fell[n:].tolist()}
    return out


def plot(result: dict, path: str, dt: float) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(1, 2, figsize=(11, 3.8))
    h = result["history"]
    g = [r["generation"] for r in h]
    ax[0].plot(g, [r["mean_plan_cost_m"] for r in h], "o-", label="mean plan")
    ax[0].plot(g, [r["elite_cost_m"] for r in h], "s--", label="elite mean")
    ax[0].axhline(h[0]["mean_plan_cost_m"], color="gray", lw=0.8, label="zero plan (generation 0)")
    ax[0].set(xlabel="generation", ylabel="cost: mean push-out, a fall = fall cost (m)", title="search")
    ax[0].legend(fontsize=8)
    plan = torch.tensor(result["plan"])
    W = int(round(result["settings"]["window_s"] / dt))
    off = plan_offsets(plan[None], W)[0].numpy()
    t = dt * np.arange(W)
    for j in range(off.shape[1]):
        ax[1].plot(t, off[:, j] * result["settings"]["action_scale"], label=f"arm joint {j + 1}")
    ax[1].set(xlabel="time from the step before the command (s)", ylabel="joint-target offset (rad)",
              title="best plan (offset on the " + result["settings"]["base"] + " arm)")
    ax[1].legend(fontsize=7, ncol=2)
    fig.tight_layout()
    fig.savefig(path, dpi=120)


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--folder", default="runs/zoo/turn-widowx", help="a turn policy with a moving arm")
    ap.add_argument("--speed", type=float, default=4.5, help="commanded speed (m/s)")
    ap.add_argument("--base", choices=("policy", "frozen"), default="policy",
                    help="the plan's offsets go on the policy's own arm actions, or on the arm frozen at the command")
    ap.add_argument("--population", type=int, default=32)
    ap.add_argument("--phases", type=int, default=8, help="command times per candidate (over two strides)")
    ap.add_argument("--generations", type=int, default=12)
    ap.add_argument("--elite-frac", type=float, default=0.25)
    ap.add_argument("--knots", type=int, default=6)
    ap.add_argument("--window-s", type=float, default=1.2, help="the plan's length from the command (s)")
    ap.add_argument("--init-std", type=float, default=2.0, help="initial std of the offsets (policy units; ×0.3 rad)")
    ap.add_argument("--min-std", type=float, default=0.1)
    ap.add_argument("--init-plan", help="start from the plan of an earlier --out file (same --knots), with --init-std around it")
    ap.add_argument("--fall-cost-m", type=float, default=4.0, help="a fall's cost (m; ~2× the worst push-out)")
    ap.add_argument("--after-s", type=float, default=2.0, help="seconds run after the command in the search")
    ap.add_argument("--holdout", type=int, default=64, help="turns in the final comparison (0: none)")
    ap.add_argument("--seed", type=int, default=0, help="the search's sampling")
    ap.add_argument("--search-seed", type=int, default=1, help="spread_seed of the search's command times (holdout: 0)")
    ap.add_argument("--out", help="write the result as JSON")
    ap.add_argument("--plot", help="write the search curve and the best plan (PNG)")
    args = ap.parse_args(argv)
    if args.population < 4 or args.phases < 1 or args.knots < 1 or args.window_s <= 0:
        ap.error("need --population >= 4, --phases >= 1, --knots >= 1 and --window-s > 0")
    torch.manual_seed(0)
    turns = Turns(args.folder, args.speed, args.population * args.phases, args.base, args.after_s)
    found = search(turns, args)
    result = {"settings": {**vars(args), "action_scale": turns.env.action_scale}, "history": found["history"],
              "plan": found["plan"].tolist()}
    turns.env.close()
    if args.holdout > 0:
        full = Turns(args.folder, args.speed, 2 * args.holdout, args.base, after_s=TurnSettings().after_s)
        result["holdout"] = h = holdout(full, found["plan"], args.holdout, args.window_s)
        full.env.close()
        print(f"\nholdout, {args.holdout} turns at {args.speed:g} m/s (the evaluation's command spread), base {args.base}:")
        print("| plan | falls | median push-out (m) | mean push-out (m) | arm lateral, 1 s after (m, + = inside) |")
        print("|---|---|---|---|---|")
        for name in ("zero_plan", "best_plan"):
            r = h[name]
            print(f"| {name.replace('_', ' ')} | {r['falls']}/{r['episodes']} | {r['median_pushout_m']:.3f} | "
                  f"{r['mean_pushout_m']:.3f} | {r['arm_lateral_after_m']:+.3f} |")
        p = h["paired"]
        print(f"paired by command time ({p['pairs']} pairs, neither fell): best plan lower in {p['best_lower']}, "
              f"mean difference {p['mean_diff_m']:+.3f} m, sign test p = {p['sign_test_p']:.3g}")
    if args.out:
        Path(args.out).write_text(json.dumps(result, indent=1))
    if args.plot:
        plot(result, args.plot, turns.env.dt)


if __name__ == "__main__":
    main()
