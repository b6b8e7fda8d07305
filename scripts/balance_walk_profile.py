"""How fast does each balance policy walk at each commanded speed, with no push?

    python scripts/balance_walk_profile.py FOLDER_OR_CKPT [...] [--labels a b ...] [--speeds 0.5 1 2 3]
        [--worlds 16] [--at-s 2.5 4.5] [--seed 0] [--out table.json] [--plot figure.png]
    python scripts/balance_walk_profile.py --from-json a.json [...] [--plot figure.png] [--panels "bare s0" ...]

Session 25 found the walking balance policies walking slower as they trained on (0.68–0.93 → 0.45–0.55 m/s
at 1 m/s commanded, one bare run standing), and session 26's runs, whose impulse curriculum was gated on
the training's mean `lin_vel` reward, walking 0.05–0.59 m/s at 1 m/s but 0.76–1.50 m/s at 2 m/s. The
`mode=eval` balance protocol measures the walk at one commanded speed (`eval.balance.speed_mps`), on
337 worlds that are then pushed. This measures it over the training's whole command range at once: per
checkpoint one env of ``--worlds`` worlds per commanded speed (the checkpoint's config.yaml with the
constraint rules off, as in ``mode=eval``; mean actions; start-state noise from ``--seed``), every world
walking from the same standstill with its command held and no push, and the walked speed of each world
as in ``mode=eval``: the straight-line ground speed over the 0.5 s before each time of ``--at-s``
(tailwarp.eval.metrics.speed_before_mps; 2.5 s is the evaluation's push time). Printed per commanded
speed: the median walked speed over the worlds (and its quartiles in the JSON), and how many fell.
The figure has one panel per time of ``--at-s``, or with ``--panels`` one panel per text, holding the
profiles whose label contains it (at the first time of ``--at-s``).

Why it matters: the paper's linear-velocity reward exp(−(V_cmd − V)²) (Table II, scale 1) pays a
standing robot exp(−V_cmd²) of its maximum: 0.78 at 0.5 m/s, 0.37 at 1 m/s, 0.02 at 2 m/s. A policy
that survives more pushes standing gives up little of it at the low commands, and the profile shows
whether that is where it slowed down.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from tailwarp.config import robot_label  # noqa: E402
from tailwarp.env import make_env  # noqa: E402
from tailwarp.eval.metrics import speed_before_mps  # noqa: E402
from tailwarp.eval.policy import build_actor, policy_fn  # noqa: E402
from tailwarp.eval.protocols import folder_eval_config, rollout  # noqa: E402
from tailwarp.runs import load_policy_checkpoint  # noqa: E402

WINDOW_S = 0.5  # as mode=eval's "walked"


def walked_speeds(t: np.ndarray, xy: np.ndarray, fell_at_s: float | None, at_s: list[float]) -> list[float]:
    """One world's walked speed (m/s) over the 0.5 s before each time of ``at_s``; nan where it had
    fallen by then (``fell_at_s``) or the recording does not cover the window."""
    out = []
    for a in at_s:
        if fell_at_s is not None and fell_at_s <= a:
            out.append(float("nan"))
        else:
            out.append(speed_before_mps(t, xy, a, WINDOW_S))
    return out


def summarise(speeds: np.ndarray, fell: np.ndarray, commanded: list[float], at_s: list[float]) -> dict:
    """Per commanded speed and time: median and quartiles of the walked speed over the worlds that stood
    (``speeds [S, W, A]``, nan for a fallen world), and how many of the W fell (``fell [S, W]``)."""
    rows = []
    for i, v in enumerate(commanded):
        row = {"commanded_mps": float(v), "worlds": int(speeds.shape[1]), "fell": int(fell[i].sum())}
        for j, a in enumerate(at_s):
            w = speeds[i, :, j]
            w = w[np.isfinite(w)]
            q = np.percentile(w, [25, 50, 75]) if w.size else [float("nan")] * 3
            row[f"walked_{a:g}s"] = {"q25": float(q[0]), "median": float(q[1]), "q75": float(q[2])}
        rows.append(row)
    return {"rows": rows}


def measure(path: Path, commanded: list[float], worlds: int, at_s: list[float], seed: int = 0) -> dict:
    """The walk profile of the checkpoint or folder ``path``: ``worlds`` worlds per commanded speed."""
    import torch

    cfg = folder_eval_config(path if path.is_dir() else path.parent)
    if cfg.task.get("events") is None or cfg.task.events.get("impulse") is None:
        raise ValueError(f"{path}: not a balance policy (its task has no impulse event)")
    n = worlds * len(commanded)
    vx = np.repeat(np.asarray(commanded, dtype=float), worlds)
    np.random.seed(seed)
    env = make_env(cfg, num_envs=n, seed=seed)
    try:
        actor, _ = build_actor(load_policy_checkpoint(path), cfg, env.get_observations().to("cpu"))
        act = policy_fn(actor.to(env.device))
        env.reset_all()
        dev = env.device
        env.commands.set(vx=torch.as_tensor(vx, dtype=torch.float32, device=dev), vy=torch.zeros(n, device=dev),
                         turn_angle_rad=torch.zeros(n, device=dev), turn_step=torch.full((n,), -1, device=dev))
        env.events.schedule_impulse(torch.zeros(n, 3, device=dev), torch.full((n,), -1, device=dev))  # no push
        ro = rollout(env, act, int(round(max(at_s) / env.dt)) + 1)
        speeds = np.array([walked_speeds(ro.world_t(i), ro.world("base_pos_w", i)[:, :2], ro.fell_at_s(i), at_s)
                           for i in range(n)]).reshape(len(commanded), worlds, len(at_s))
        fell = (ro.fell_step >= 0).reshape(len(commanded), worlds)
    finally:
        env.close()
    return {"checkpoint": str(path), "robot": robot_label(cfg), "seed": seed, "at_s": list(at_s),
            **summarise(speeds, fell, commanded, at_s)}


def table(results: list[dict], labels: list[str]) -> str:
    at_s = results[0]["at_s"]
    head = "| policy | commanded (m/s) | " + " | ".join(f"walked before {a:g} s (m/s)" for a in at_s) + " | fell |"
    lines = [head, "|" + "---|" * (3 + len(at_s))]
    for label, r in zip(labels, results):
        for row in r["rows"]:
            cells = [f"{row[f'walked_{a:g}s']['median']:.2f}" for a in at_s]
            lines.append(f"| {label} | {row['commanded_mps']:g} | " + " | ".join(cells) + f" | {row['fell']} of {row['worlds']} |")
    return "\n".join(lines)


def panels_of(results: list[dict], labels: list[str], panels: list[str] | None) -> list[tuple[str, float, list[int], str | None]]:
    """(title, time, indices of the profiles drawn, panel text) per panel: one per --at-s time with every
    profile (text None), or one per text of ``panels`` with the profiles whose label holds it, at the first time."""
    at_s = results[0]["at_s"]
    if not panels:
        return [(f"walked over the 0.5 s before {a:g} s", a, list(range(len(results))), None) for a in at_s]
    out = []
    for text in panels:
        hit = [i for i, label in enumerate(labels) if text in label]
        if not hit:
            raise ValueError(f"--panels {text!r}: no profile's label holds it (labels: {', '.join(labels)})")
        out.append((f"{text} (before {at_s[0]:g} s)", at_s[0], hit, text))
    return out


def _kind(label: str, panel_text: str | None) -> str:
    return " ".join(label.replace(panel_text, " ").split()) if panel_text else label


def plot(results: list[dict], labels: list[str], path: Path, panels: list[str] | None = None) -> None:
    import matplotlib.pyplot as plt

    from tailwarp.eval.figures import save_figure  # sets the Agg backend

    layout = panels_of(results, labels, panels)
    cols = min(len(layout), 3)
    rows_n = -(-len(layout) // cols)
    fig, axes = plt.subplots(rows_n, cols, figsize=(5.2 * cols, 4.4 * rows_n), squeeze=False)
    top = max(row["commanded_mps"] for r in results for row in r["rows"])
    for ax in axes.flat[len(layout):]:
        ax.set_visible(False)
    # with --panels, a profile's colour is that of its label less the panel's text (e.g. "shipped" in
    # "shipped WidowX s0" under "WidowX s0"), the same in every panel
    kinds = list(dict.fromkeys(_kind(labels[i], text) for _, _, idx, text in layout for i in idx))
    for ax, (title, a, idx, text) in zip(axes.flat, layout):
        ax.plot([0, top], [0, top], color="0.7", lw=1, ls="--", label="as commanded")
        for label, r in ((labels[i], results[i]) for i in idx):
            v = [row["commanded_mps"] for row in r["rows"]]
            m = [row[f"walked_{a:g}s"]["median"] for row in r["rows"]]
            lo = [row[f"walked_{a:g}s"]["q25"] for row in r["rows"]]
            hi = [row[f"walked_{a:g}s"]["q75"] for row in r["rows"]]
            colour = f"C{kinds.index(_kind(label, text)) % 10}"
            ax.plot(v, m, marker="o", label=label, color=colour)
            ax.fill_between(v, lo, hi, color=colour, alpha=0.15)
        ax.set_xlabel("commanded speed (m/s)")
        ax.set_title(title, fontsize=10)
        ax.set_ylabel("walked (m/s; median and quartiles of the worlds)")
        ax.set_xlim(0, top * 1.05)
        ax.set_ylim(0, top * 1.05)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    fig.suptitle("Balance policies walking without a push")
    save_figure(fig, path)


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0], formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("checkpoints", nargs="*", type=Path, help="balance run or zoo folders, or model_<k>.pt files")
    ap.add_argument("--labels", nargs="*", help="one label per checkpoint (default: the folder's or file's name)")
    ap.add_argument("--speeds", nargs="+", type=float, default=[0.5, 1.0, 1.5, 2.0, 2.5, 3.0],
                    help="commanded speeds, m/s (default: the training's range 0.5-3)")
    ap.add_argument("--worlds", type=int, default=16, help="worlds per commanded speed")
    ap.add_argument("--at-s", nargs="+", type=float, default=[2.5, 4.5], help="times the walked speed is taken before (s)")
    ap.add_argument("--seed", type=int, default=0, help="the env's seed (start-state noise)")
    ap.add_argument("--out", type=Path, help="write the profiles as JSON")
    ap.add_argument("--from-json", nargs="*", type=Path, default=[], help="earlier --out files to print or plot")
    ap.add_argument("--plot", type=Path, help="write a figure of walked against commanded speed")
    ap.add_argument("--panels", nargs="+", help="one panel per text, of the profiles whose label holds it")
    args = ap.parse_args(argv)
    if not args.checkpoints and not args.from_json:
        ap.error("give checkpoints, or --from-json files")
    if args.worlds < 1 or any(a <= WINDOW_S for a in args.at_s) or any(v < 0 for v in args.speeds):
        ap.error("--worlds must be >= 1, every --at-s above 0.5 s, every --speeds >= 0")
    results, labels = [], []
    for f in args.from_json:
        data = json.loads(f.read_text())
        results += data["results"]
        labels += data["labels"]
    if args.checkpoints:
        names = args.labels or [p.stem if p.is_file() else p.name for p in args.checkpoints]
        if len(names) != len(args.checkpoints):
            ap.error(f"{len(args.checkpoints)} checkpoints but {len(names)} labels")
        for p, name in zip(args.checkpoints, names):
            if not p.exists():
                ap.error(f"no such checkpoint or folder: {p}")
            print(f"[walk profile] {name}: {p}", flush=True)
            results.append(measure(p, args.speeds, args.worlds, args.at_s, args.seed))
            labels.append(name)
    if len({tuple(r["at_s"]) for r in results}) > 1:
        sys.exit("the profiles were taken at different --at-s times; print or plot them separately")
    print(table(results, labels))
    if args.out:
        args.out.parent.mkdir(parents=True, exist_ok=True)
        args.out.write_text(json.dumps({"labels": labels, "results": results}, indent=1))
    if args.plot:
        plot(results, labels, args.plot, args.panels)
        print(f"wrote {args.plot}")


if __name__ == "__main__":
    main()
