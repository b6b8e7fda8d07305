"""Can the robot land on its feet at all, by an open-loop joint plan? A search, independent of any policy.

    python scripts/landing_feasibility.py [--robot viperx] [--height 1.5] [--angle 105] [--worlds 256]
        [--rounds 12] [--leg-std 0.5] [--seed 0] [--out plan.json] [--leg-rules on|off] [--set KEY=VALUE ...]

The aerial env of the robot (its training config: `conf/task/aerial.yaml`, `experiment=paper_aerial`),
on the CPU, releases every world from the same drop. Each world follows one open-loop plan, in the
policy's action space: arm actions A1 until t1, A2 until t2, A3 after; leg actions L1 until t2, L2
after (per leg joint, the same for the four legs). The change of the PD targets is clipped to the
smoothness rule (‖Δq_des‖² ≤ 2 per control step) so a plan never trips it; the leg torque and
joint-position rules stay on as in training and end a world that breaks them. The body-contact rule
is off, to see what happens after the first contact.

A cross-entropy search (`--rounds`, keeping the best 10 % each round) maximises
    score = 100·(touch-down with the feet only) + 100·(feet-only time after it, up to 0.5 s)/0.5 − tilt at it (°),
and the best plans are then judged by the evaluation's landing rule (tailwarp.eval.metrics.landing_success:
only the feet touch for 2 s after touch-down and the body then stands within 30° of upright). Open
loop cannot balance after the touch-down, so it prints the relaxed counts too (feet only for 0.3 s).
A plan that lands shows the physics allow it; none found is no proof that none exists.

What-ifs: `--leg-rules off` drops the leg torque and joint-position rules too (only the physics
limits the legs), and `--set KEY=VALUE` (repeatable) overrides the composed config like the command
line, e.g. `--set robot.legs.torque_limit.knee=52` (twice the hardware clamp).
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

import numpy as np
import torch

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from tailwarp.env import make_env  # noqa: E402
from tailwarp.eval import metrics as M  # noqa: E402

LEG_JOINTS = 3  # abad, hip, knee per leg (robots/mini_cheetah: leg joints in groups of three)
CLEAR_S = 0.5   # feet-only time after touch-down that earns the full score
SMOOTH = 2.0    # the smoothness rule's limit on ||dq_des||^2 per control step (conf/task/aerial.yaml)


def compose(robot: str, worlds: int, leg_rules: bool = True, overrides: tuple[str, ...] = ()):
    from tailwarp.config import normalize_overrides
    from tailwarp.runner import _compose

    cfg = _compose(normalize_overrides(["experiment=paper_aerial", f"robot={robot}", "device=cpu", f"num_envs={worlds}",
                                        *overrides]))
    cfg.task.terminations.body_contact = None
    cfg.task.terminations.smoothness = None  # the plans obey it by construction (the ramp below)
    if not leg_rules:
        cfg.task.terminations.torque = None
        cfg.task.terminations.joint_position = None
    cfg.task.start.joint_noise_rad = 0.0
    return cfg


class Plan:
    """Open-loop plans as a parameter matrix `[W, P]`: A1, A2, A3 (arm), L1, L2 (one leg), t1, t2."""

    def __init__(self, n_arm: int, clip: float):
        self.n_arm, self.clip = n_arm, clip
        self.size = 3 * n_arm + 2 * LEG_JOINTS + 2

    def actions(self, p: torch.Tensor, t: float, n_legs: int) -> torch.Tensor:
        a = self.n_arm
        arm = torch.where((t < p[:, -2:-1]), p[:, 0:a], torch.where(t < p[:, -1:], p[:, a:2 * a], p[:, 2 * a:3 * a]))
        l1, l2 = p[:, 3 * a:3 * a + LEG_JOINTS], p[:, 3 * a + LEG_JOINTS:3 * a + 2 * LEG_JOINTS]
        leg = torch.where(t < p[:, -1:], l1, l2).repeat(1, n_legs // LEG_JOINTS)
        return torch.cat([leg, arm], dim=1).clamp(-self.clip, self.clip)

    def sample(self, mean: torch.Tensor, std: torch.Tensor, n: int, gen: torch.Generator) -> torch.Tensor:
        p = mean + std * torch.randn(n, self.size, generator=gen)
        p[:, -2:] = p[:, -2:].clamp(0.0, 1.2)
        p[:, -1] = torch.maximum(p[:, -1], p[:, -2])  # t2 >= t1
        return p


def rollout(env, plan: Plan, params: torch.Tensor, start: dict, horizon_s: float) -> dict:
    """Every world follows its plan from the same drop; per world the touch-down, the tilt then, and
    the feet-only time after it. The PD targets move by at most ||dq_des||^2 = SMOOTH per step."""
    n_legs = len(env.leg_ids)
    env.reset_all(start=start)
    steps = int(round(horizon_s / env.dt))
    ended = torch.zeros(env.num_envs, dtype=torch.bool)
    prev = torch.zeros(env.num_envs, env.num_actions)
    t_a, tilt, feet, body = [0.0], [env.state.tilt_rad.clone()], [env.state.foot_contact.clone()], [env.state.nonfoot_contact.clone()]
    for k in range(1, steps + 1):
        goal = plan.actions(params, (k - 1) * env.dt, n_legs)
        step = goal - prev
        norm_sq = (env.action_scale * step).pow(2).sum(dim=1, keepdim=True)
        step = step * torch.sqrt((SMOOTH * 0.999 / norm_sq).clamp(max=1.0))
        prev = prev + step
        _, _, done, extras = env.step(prev)
        ended |= done & ~extras["time_outs"]  # a leg rule fired (the env resets the world: ignore it from here)
        t_a.append(k * env.dt)
        tilt.append(torch.where(ended, torch.full_like(tilt[-1], math.pi), env.state.tilt_rad))
        feet.append(env.state.foot_contact & ~ended[:, None])
        body.append(env.state.nonfoot_contact | ended)
    t_np = np.asarray(t_a)
    tilt_np, feet_np, body_np = (torch.stack(x).numpy() for x in (tilt, feet, body))
    out = {"score": [], "tilt_td_deg": [], "feet_first": [], "clear_s": [], "landing": [], "landing_0_3s": [],
           "ended_by_rule": ended.tolist()}
    for w in range(env.num_envs):
        k = M.touchdown_index(feet_np[:, w], body_np[:, w])
        if k is None:
            out["score"].append(-1e3)
            out["tilt_td_deg"].append(None)
            out["feet_first"].append(False)
            out["clear_s"].append(0.0)
            out["landing"].append(False)
            out["landing_0_3s"].append(False)
            continue
        feet_first = bool(feet_np[k, w].any() and not body_np[k, w])
        later = np.flatnonzero(body_np[k:, w])
        clear = (t_np[k + later[0]] - t_np[k]) if later.size else (t_np[-1] - t_np[k])
        td = math.degrees(float(tilt_np[k, w]))
        out["score"].append(100.0 * feet_first + 100.0 * min(clear, CLEAR_S) / CLEAR_S * feet_first - td)
        out["tilt_td_deg"].append(td)
        out["feet_first"].append(feet_first)
        out["clear_s"].append(float(clear))
        out["landing"].append(M.landing_success(t_np, tilt_np[:, w], feet_np[:, w], body_np[:, w]))
        out["landing_0_3s"].append(M.landing_success(t_np, tilt_np[:, w], feet_np[:, w], body_np[:, w], settle_s=0.3,
                                                     max_tilt_deg=60.0))
    return out


def search(robot: str, height: float, angle: float, worlds: int, rounds: int, seed: int, leg_std: float = 0.5,
           log=print, leg_rules: bool = True, overrides: tuple[str, ...] = ()) -> dict:
    cfg = compose(robot, worlds, leg_rules, overrides)
    env = make_env(cfg, num_envs=worlds)
    try:
        n_arm = env.num_actions - len(env.leg_ids)
        plan = Plan(n_arm, float(cfg.task.action.clip))
        gen = torch.Generator().manual_seed(seed)
        mean = torch.zeros(plan.size)
        mean[-2:] = torch.tensor([0.25, 0.45])
        std = torch.full((plan.size,), 4.0)  # arm: 1.2 rad of PD target at action scale 0.3
        std[3 * n_arm:3 * n_arm + 2 * LEG_JOINTS] = leg_std  # legs: near nominal, or the leg torque rule ends the drop
        std[-2:] = 0.2
        start = {"height_m": torch.full((worlds,), height), "angle_deg": torch.full((worlds,), angle)}
        horizon = math.sqrt(2 * height / 9.81) + 2.3  # touch-down, then the 2 s of the landing rule
        best = None
        for r in range(rounds):
            params = plan.sample(mean, std, worlds, gen)
            res = rollout(env, plan, params, start, horizon)
            score = torch.tensor(res["score"])
            elite = torch.topk(score, max(2, worlds // 10)).indices
            mean, std = params[elite].mean(dim=0), params[elite].std(dim=0) + 0.05
            i = int(elite[0])
            if best is None or res["score"][i] > best["score"]:
                best = {k: v[i] for k, v in res.items()} | {"params": params[i].tolist(), "round": r}
                best["ended_by_rule"] = bool(best["ended_by_rule"])
            log(f"[{robot} {height:g} m {angle:g}°] round {r + 1}/{rounds}: best score {float(score.max()):7.1f}  "
                f"feet first {sum(res['feet_first'])}/{worlds}  ended by a leg rule {sum(res['ended_by_rule'])}  "
                f"landings {sum(res['landing'])} "
                f"(feet only for 0.3 s, tilt < 60°: {sum(res['landing_0_3s'])})  "
                f"tilt at touch-down of the best {res['tilt_td_deg'][i] if res['tilt_td_deg'][i] is not None else float('nan'):.0f}°")
        return best
    finally:
        env.close()


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--robot", default="viperx")
    ap.add_argument("--height", type=float, default=1.5)
    ap.add_argument("--angle", type=float, default=105.0)
    ap.add_argument("--worlds", type=int, default=256)
    ap.add_argument("--rounds", type=int, default=12)
    ap.add_argument("--leg-std", type=float, default=0.5, help="initial search std of the leg actions (x 0.3 rad)")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--out", type=Path, default=None, help="write the best plan and its verdicts as JSON")
    ap.add_argument("--leg-rules", choices=["on", "off"], default="on",
                    help="off: no leg torque or joint-position rule (a what-if: only the physics limits the legs)")
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                    help="a config override, as on the command line (repeatable)")
    args = ap.parse_args()
    best = search(args.robot, args.height, args.angle, args.worlds, args.rounds, args.seed, args.leg_std,
                  leg_rules=args.leg_rules == "on", overrides=tuple(args.set))
    print(json.dumps({k: v for k, v in best.items() if k != "params"}))
    if args.out is not None:
        args.out.write_text(json.dumps(best, indent=1))


if __name__ == "__main__":
    main()
