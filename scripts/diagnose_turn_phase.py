"""Does the turn's push-out depend on the gait's phase at the command, and does the arm win at any phase?

    python scripts/diagnose_turn_phase.py CKPT_OR_FOLDER [...] [--labels a b ...] [--speed 4.5]
        [--repeats 64] [--spread 0.4] [--bins 4] [--out phase.json] [--plot phase.png]
    python scripts/diagnose_turn_phase.py --from-json a.json [...]   (pool earlier --out files)

Session 19 found the evaluation's turns in phase: every world runs up from the same standstill, so at
the fixed command time (3.0 s) all turns start at one phase of the gait, and the shipped policies had
no foot on the floor 0.08–0.16 s after it. Spread over the gait (``eval.turn.command_spread_s``) the
WidowX was pushed out 0.30 m further than the bare robot, against level at the fixed time. This asks
which phases cost what. Each checkpoint runs the evaluation's turn protocol
(tailwarp.eval.protocols.run_turn: its config.yaml with the constraint rules off, mean actions) with
the command time drawn over ``--spread`` seconds (``spread_seed`` 0: the same draws for every
checkpoint), the feet's floor contacts recorded at every control step. Per turn that did not fall:

- ``phase``: where in its stride the reference foot (``--foot``, 0 = front right) was at the command:
  the time since its last touchdown over its stride period (the median time between its touchdowns in
  the 1.5 s before the command), in [0, 1); NaN if it touched down fewer than twice in that window;
- ``feet_at_cmd``: feet on the floor at the command;
- ``air_s``: time with no foot on the floor in the first ``AIR_WINDOW_S`` after the command (the grip
  session 19's in-phase turns missed);
- ``stride_s``: the reference foot's stride period.

Printed: per checkpoint and per robot (pooled over its checkpoints; robot from each config), the median
push-out per phase bin (``--bins`` equal bins over the stride; turns per bin), the two-harmonic fit of
push-out against phase (a + Σ_{h=1,2} b_h cos 2πhφ + c_h sin 2πhφ: its R² and the fitted best and worst
phase's push-out) and the Spearman correlation of push-out with ``air_s``. ``--plot`` draws push-out
against phase, one panel per robot with its bin medians. ``--hold-arm``: the arm held at its nominal
pose, the legs the policy's (``eval.hold_arm``'s what-if: does the arm's motion help at any phase?).
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np
import torch

sys.path.insert(0, str(Path(__file__).resolve().parent))
from diagnose_turn_reward import (checked_labels, config_folder, load_out_files, spearman,  # noqa: E402
                                  turn_checkpoints_parser, write_out_file)

from tailwarp.env import make_env  # noqa: E402
from tailwarp.eval.policy import arm_action_columns, arm_held, build_actor, policy_fn  # noqa: E402
from tailwarp.eval.protocols import TurnSettings, folder_eval_config, run_turn  # noqa: E402
from tailwarp.runs import load_policy_checkpoint  # noqa: E402

AIR_WINDOW_S = 0.2  # air_s counts the flight in this long after the command
STRIDE_WINDOW_S = 1.5  # the stride period is measured over this long before the command
KEYS = ("phase", "feet_at_cmd", "air_s", "stride_s")


def touchdowns(contact: np.ndarray) -> np.ndarray:
    """Indices ``k`` where a foot's contact series (``[T]`` bool) goes from off (k−1) to on (k)."""
    c = np.asarray(contact, bool)
    return np.nonzero(c[1:] & ~c[:-1])[0] + 1


def gait_phase(contact: np.ndarray, k_cmd: int, dt: float, window_s: float = STRIDE_WINDOW_S) -> tuple[float, float]:
    """(phase in [0, 1), stride period s) of one foot at control step ``k_cmd``, from its contact series:
    the steps since its last touchdown at or before ``k_cmd`` over the median interval between its
    touchdowns within ``window_s`` before it. (NaN, NaN) with fewer than two touchdowns there."""
    td = touchdowns(contact[: k_cmd + 1])
    td = td[td >= k_cmd - round(window_s / dt)]
    if td.size < 2:
        return math.nan, math.nan
    period = float(np.median(np.diff(td)))
    return float(((k_cmd - td[-1]) / period) % 1.0), period * dt


def flight_s(feet_down: np.ndarray, k_cmd: int, dt: float, window_s: float = AIR_WINDOW_S) -> float:
    """Time with no foot on the floor in the ``window_s`` from control step ``k_cmd`` on (``feet_down``:
    ``[T]`` number of feet on the floor per step)."""
    w = np.asarray(feet_down)[k_cmd: k_cmd + max(1, round(window_s / dt))]
    return float((w == 0).sum() * dt)


def harmonic_fit(phase, push, harmonics: int = 2) -> dict:
    """Least squares push ≈ a + Σ_h b_h cos 2πhφ + c_h sin 2πhφ: R², and the fit's lowest and highest
    value over φ with where they are. NaN entries are left out; NaNs if too few turns remain or they
    start at fewer than 2·harmonics + 2 distinct phases (the in-phase turns of a fixed command time: a fit
    through a few clustered phases extrapolates to nonsense over the rest of the stride)."""
    phi, y = np.asarray(phase, float), np.asarray(push, float)
    ok = np.isfinite(phi) & np.isfinite(y)
    phi, y = phi[ok], y[ok]
    if y.size < 2 * harmonics + 3 or np.unique(np.round(phi, 3)).size < 2 * harmonics + 2:
        return {"r2": math.nan, "best_phase": math.nan, "best_m": math.nan, "worst_phase": math.nan, "worst_m": math.nan, "n": int(y.size)}

    def design(p):
        cols = [np.ones_like(p)]
        for h in range(1, harmonics + 1):
            cols += [np.cos(2 * math.pi * h * p), np.sin(2 * math.pi * h * p)]
        return np.stack(cols, axis=1)

    coef, *_ = np.linalg.lstsq(design(phi), y, rcond=None)
    resid = y - design(phi) @ coef
    ss = float(((y - y.mean()) ** 2).sum())
    grid = np.linspace(0.0, 1.0, 200, endpoint=False)
    fit = design(grid) @ coef
    return {"r2": 1.0 - float((resid ** 2).sum()) / ss if ss > 0 else math.nan,
            "best_phase": float(grid[fit.argmin()]), "best_m": float(fit.min()),
            "worst_phase": float(grid[fit.argmax()]), "worst_m": float(fit.max()), "n": int(y.size)}


def binned_medians(phase, push, bins: int) -> list[tuple[float, int]]:
    """(median push-out, turns) in each of ``bins`` equal phase bins over [0, 1); NaN for an empty bin."""
    phi, y = np.asarray(phase, float), np.asarray(push, float)
    ok = np.isfinite(phi) & np.isfinite(y)
    idx = np.minimum((phi[ok] * bins).astype(int), bins - 1)
    out = []
    for b in range(bins):
        v = y[ok][idx == b]
        out.append((float(np.median(v)) if v.size else math.nan, int(v.size)))
    return out


def measure(path: Path, speed: float, repeats: int, spread_s: float, foot: int, hold_arm: bool = False) -> dict:
    """Per-turn push-out and gait measures (KEYS) of the checkpoint or folder ``path``; ``hold_arm``: its
    arm held at the nominal pose, the legs the policy's (``eval.hold_arm``'s what-if; robot ``<name>-held``)."""
    cfg = folder_eval_config(config_folder(path))
    env = make_env(cfg, num_envs=repeats)
    try:
        actor, _ = build_actor(load_policy_checkpoint(path), cfg, env.get_observations())
        act = policy_fn(actor)
        if hold_arm:
            columns = arm_action_columns(env)
            if columns.numel() == 0:
                raise SystemExit(f"--hold-arm: {path} has no arm actions to hold")
            act = arm_held(act, columns)
        contacts = []

        def policy(obs):
            contacts.append(env.state.foot_contact.cpu().numpy().copy())  # [N, 4] at t = k·dt
            return act(obs)

        traces, _ = run_turn(env, policy, TurnSettings(speeds_mps=(speed,), repeats=repeats, command_spread_s=spread_s))
        c = np.stack(contacts)  # [T, N, 4]
        rows = {k: [] for k in KEYS}
        push, t_cmd = [], []
        for i, tr in enumerate(traces):
            if tr.fell_at_s is not None:
                continue
            k = int(round(tr.t_cmd / env.dt))
            ph, stride = gait_phase(c[:, i, foot], k, env.dt)
            rows["phase"].append(ph)
            rows["stride_s"].append(stride)
            rows["feet_at_cmd"].append(int(c[k, i].sum()))
            rows["air_s"].append(flight_s(c[:, i].sum(axis=1), k, env.dt))
            push.append(tr.metrics()["pushout_max_m"])
            t_cmd.append(tr.t_cmd)
        robot = str(cfg.robot.name) + ("-locked" if cfg.robot.get("arm_locked", False) else "") + ("-held" if hold_arm else "")
        return {"checkpoint": str(path), "robot": robot, "speed_mps": speed, "spread_s": spread_s, "foot": foot,
                "episodes": len(traces), "falls": len(traces) - len(push), "pushout_m": push, "t_cmd_s": t_cmd, **rows}
    finally:
        env.close()


def _row(label: str, phase, push, air, bins: int, falls: str) -> str:
    fit = harmonic_fit(phase, push)
    cells = " | ".join(f"{m:.2f} ({n})" if n else "– (0)" for m, n in binned_medians(phase, push, bins))
    return (f"| {label} | {falls} | {np.median(push) if len(push) else math.nan:.2f} | {cells} | {fit['r2']:.2f} | "
            f"{fit['best_m']:.2f} @ {fit['best_phase']:.2f} | {fit['worst_m']:.2f} @ {fit['worst_phase']:.2f} | "
            f"{spearman(air, push):+.2f} | {np.mean(air):.3f} |")


def table(results: list[dict], labels: list[str], bins: int) -> str:
    edges = [f"{b / bins:.2f}–{(b + 1) / bins:.2f}" for b in range(bins)]
    head = ("| checkpoint | falls | median push-out (m) | " + " | ".join(f"phase {e}" for e in edges) +
            " | fit R² | fit best (m @ phase) | fit worst (m @ phase) | Spearman air_s | mean air_s (s) |")
    lines = [head, "|" + "---|" * (bins + 8)]
    for r, label in zip(results, labels):
        lines.append(_row(label, r["phase"], r["pushout_m"], r["air_s"], bins, f"{r['falls']}/{r['episodes']}"))
    robots = sorted({r["robot"] for r in results})
    for robot in robots:
        rs = [r for r in results if r["robot"] == robot]
        cat = {k: np.concatenate([np.asarray(r[k], float) for r in rs]) for k in ("phase", "pushout_m", "air_s")}
        falls = f"{sum(r['falls'] for r in rs)}/{sum(r['episodes'] for r in rs)}"
        lines.append(_row(f"**{robot}** ({len(rs)} ckpt)", cat["phase"], cat["pushout_m"], cat["air_s"], bins, falls))
    return "\n".join(lines)


def plot(results: list[dict], path: Path, bins: int) -> None:
    """Push-out against phase, one panel per robot (its checkpoints pooled), with its bin medians."""
    from tailwarp.eval.figures import save_figure  # sets the Agg backend  # noqa: I001

    import matplotlib.pyplot as plt

    robots = sorted({r["robot"] for r in results})
    fig, axes = plt.subplots(1, len(robots), figsize=(4.5 * len(robots), 3.8), sharey=True, squeeze=False)
    for i, (ax, robot) in enumerate(zip(axes[0], robots)):
        rs = [r for r in results if r["robot"] == robot]
        phi = np.concatenate([np.asarray(r["phase"], float) for r in rs])
        y = np.concatenate([np.asarray(r["pushout_m"], float) for r in rs])
        ax.scatter(phi, y, s=8, alpha=0.4, color=f"C{i}")
        med = binned_medians(phi, y, bins)
        ax.step(np.arange(bins + 1) / bins, [m for m, _ in med] + [med[-1][0]], where="post", color="k", lw=1.5,
                label="bin median")
        ax.set_title(f"{robot} ({len(rs)} checkpoints, {int(np.isfinite(phi).sum())} turns)")
        ax.set_xlabel("reference foot's stride phase at the command")
        ax.grid(alpha=0.3)
    axes[0][0].set_ylabel(f"push-out at {results[0]['speed_mps']:g} m/s (m)")
    axes[0][0].legend()
    fig.suptitle("135° turns commanded over the gait (scripts/diagnose_turn_phase.py)")
    print(f"wrote {save_figure(fig, path)}")


def main(argv=None) -> None:
    ap = turn_checkpoints_parser(__doc__, repeats=64)
    ap.add_argument("--spread", type=float, default=0.4, help="command time drawn over this many seconds (s); 0: all at the fixed time")
    ap.add_argument("--foot", type=int, default=0, choices=range(4), help="reference foot: 0 FR, 1 FL, 2 HR, 3 HL")
    ap.add_argument("--bins", type=int, default=4)
    ap.add_argument("--hold-arm", action="store_true", help="hold the arm at its nominal pose (what-if; robot <name>-held)")
    ap.add_argument("--plot", type=Path, help="also draw push-out against phase (PNG)")
    args = ap.parse_args(argv)
    if args.bins < 1:
        raise SystemExit(f"--bins must be >= 1, got {args.bins}")
    if args.from_json:
        if args.checkpoints:
            raise SystemExit("--from-json pools earlier measurements; give no checkpoints with it")
        results, labels = load_out_files(args.from_json, "diagnose_turn_phase.py")
    else:
        if args.spread < 0:
            raise SystemExit(f"--spread must be >= 0 (0: every command at the fixed 3.0 s), got {args.spread}")
        labels = checked_labels(args.checkpoints, args.labels)
        torch.manual_seed(0)
        results = []
        for p, label in zip(args.checkpoints, labels):
            print(f"[phase] {label}: {args.repeats} turns of 135° at {args.speed:g} m/s over {args.spread:g} s ...", flush=True)
            results.append(measure(p, args.speed, args.repeats, args.spread, args.foot, args.hold_arm))
        if args.out:  # first: what was measured is kept whatever the report does
            write_out_file(args.out, labels, results)
    print(table(results, labels, args.bins))
    if args.plot:
        plot(results, args.plot, args.bins)


if __name__ == "__main__":
    main()
