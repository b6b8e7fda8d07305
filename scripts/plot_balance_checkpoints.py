"""Balance survival and walking speed against training iteration, one line per run, from `mode=eval` outputs.

    python scripts/plot_balance_checkpoints.py EVAL_DIR [EVAL_DIR ...] --out FIG.png [--csv points.csv] [--ref LABEL=RATE ...]
        [--from-csv earlier.csv ...] [--offset PATTERN=N ...]

Every `<label>/metrics.json` of the EVAL_DIRs (`mode=eval task=balance` with several checkpoints of
several runs) is one point: its checkpoint's run (the folder holding `model_<k>.pt`, or holding its
`policies/` folder: a pack of scripts/gpu/pack_runs.py) and iteration k. Runs are labelled
`<robot folder> <run folder>` (e.g. `widowx-locked 20261215-001113-seed0`): copies of one run (its pack
unpacked elsewhere) share a line, two runs of one robot and seed do not. Two panels: survival over the grid, and the
median speed walked before the push (a policy that stops walking has not done the task). `--ref`
draws a horizontal reference line on the survival panel, e.g. `--ref "paper, WidowX=0.815"`.
`--csv` writes the points (run, iteration, survival, survival in 50–100 N·s, walked, checkpoint).
`--from-csv` adds the points of earlier `--csv` files (a run's evaluations of earlier sessions, whose
eval folders are gone); a point of the EVAL_DIRs replaces one of the same run and iteration.
`--offset PATTERN=N` adds N to the iterations of every run whose label contains PATTERN (of the
EVAL_DIRs' points, before merging): a run started with `init_from` from another run's checkpoint counts
its iterations from 0, and N (its manifest's `init_from.iterations`) puts it where its policy's training
stands, beside the run it continues (session 26: `--offset 20261215-110218=850`).
"""

from __future__ import annotations

import argparse
import csv
import json
import re
import sys
from pathlib import Path


def checkpoint_point(metrics_path: Path) -> dict:
    """Run label, iteration and the survival numbers of one balance metrics.json."""
    m = json.loads(metrics_path.read_text())
    if m.get("task") != "balance":
        raise ValueError(f"{metrics_path}: not a balance evaluation (task {m.get('task')!r})")
    ckpt = Path(m["checkpoint"])
    it = re.fullmatch(r"model_(\d+)\.pt", ckpt.name)
    if not it:
        raise ValueError(f"{metrics_path}: checkpoint {ckpt} is not a model_<iteration>.pt of a run folder")
    run = ckpt.parent.parent if ckpt.parent.name == "policies" else ckpt.parent
    return {"run": f"{run.parent.parent.name} {run.name}", "iteration": int(it.group(1)), "survival": m["survival_rate"],
            "survival_50_100": m["survival_rate_in_training_region"],
            "walked_mps": m.get("speed_before_impulse_mps_median"), "checkpoint": str(ckpt)}


def collect(eval_dirs: list[Path]) -> list[dict]:
    files = [f for d in eval_dirs for f in sorted(Path(d).glob("*/metrics.json"))]
    if not files:
        raise FileNotFoundError(f"no <label>/metrics.json under {', '.join(map(str, eval_dirs))}")
    return sorted((checkpoint_point(f) for f in files), key=lambda p: (p["run"], p["iteration"]))


def read_points_csv(path: Path) -> list[dict]:
    """The points of an earlier ``--csv`` file."""
    with Path(path).open(newline="") as f:
        rows = list(csv.DictReader(f))
    missing = {"run", "iteration", "survival", "survival_50_100", "walked_mps", "checkpoint"} - set(rows[0] if rows else {})
    if not rows or missing:
        raise ValueError(f"{path}: not a points file of --csv (no rows, or missing {sorted(missing)})")
    num = lambda v: float(v) if v not in ("", "None") else None  # noqa: E731
    return [{"run": r["run"], "iteration": int(r["iteration"]), "survival": float(r["survival"]),
             "survival_50_100": num(r["survival_50_100"]), "walked_mps": num(r["walked_mps"]),
             "checkpoint": r["checkpoint"]} for r in rows]


def merge(*point_lists: list[dict]) -> list[dict]:
    """The points of all lists, one per (run, iteration), later lists winning; sorted."""
    out = {(p["run"], p["iteration"]): p for points in point_lists for p in points}
    return sorted(out.values(), key=lambda p: (p["run"], p["iteration"]))


def parse_offset(text: str) -> tuple[str, int]:
    pattern, sep, value = text.rpartition("=")
    if not sep or not pattern or not value.isdigit():
        raise argparse.ArgumentTypeError(f"--offset wants PATTERN=N with N a whole number of iterations, got {text!r}")
    return pattern, int(value)


def offset_points(points: list[dict], offsets: list[tuple[str, int]]) -> list[dict]:
    """``points`` with each offset's N added to the iteration of the runs whose label holds its pattern;
    a run matched by two patterns is refused (which N would be meant is not clear)."""
    out = []
    for p in points:
        hits = [n for pattern, n in offsets if pattern in p["run"]]
        if len(hits) > 1:
            raise ValueError(f"run {p['run']!r} matches {len(hits)} --offset patterns")
        out.append({**p, "iteration": p["iteration"] + hits[0]} if hits else p)
    return out


def parse_ref(text: str) -> tuple[str, float]:
    label, sep, value = text.rpartition("=")
    try:
        rate = float(value)
    except ValueError:
        rate = float("nan")
    if not sep or not label or not 0.0 <= rate <= 1.0:
        raise argparse.ArgumentTypeError(f"--ref wants LABEL=RATE with RATE a fraction in [0, 1], got {text!r}")
    return label, rate


def colours_key(run: str) -> tuple[str, str]:
    """(robot folder, seed) of a run label ``<robot folder> <run folder>``: runs that share it share a colour."""
    seed = re.search(r"seed\d+$", run)
    return run.split(" ")[0], seed.group(0) if seed else run


def plot(points: list[dict], out: Path, refs: list[tuple[str, float]]) -> None:
    import matplotlib.pyplot as plt

    from tailwarp.eval.figures import save_figure  # sets the Agg backend

    fig, (ax_s, ax_v) = plt.subplots(1, 2, figsize=(12, 4.5))
    # one colour per robot and seed; a second run of them (one continued from another's checkpoint,
    # e.g. with --offset) is dashed in that colour, a third dotted
    by_key: dict[tuple[str, str], list[str]] = {}
    for run in dict.fromkeys(p["run"] for p in points):
        by_key.setdefault(colours_key(run), []).append(run)
    colours = {run: f"C{k % 10}" for k, runs in enumerate(by_key.values()) for run in runs}
    styles = {run: ("-", "--", ":", "-.")[min(j, 3)] for runs in by_key.values() for j, run in enumerate(runs)}
    for run in colours:
        mine = [p for p in points if p["run"] == run]
        its = [p["iteration"] for p in mine]
        ax_s.plot(its, [100 * p["survival"] for p in mine], marker="o", ls=styles[run], color=colours[run], label=run)
        ax_v.plot(its, [p["walked_mps"] for p in mine], marker="o", ls=styles[run], color=colours[run], label=run)
    for j, (label, rate) in enumerate(refs):  # grey, one dash pattern each: not a run's colour
        ax_s.axhline(100 * rate, ls=(0, (4 + 2 * j, 2 + j)), lw=1, color="0.35", label=label)
    ax_s.set_ylabel("survival over the impulse grid (%)")
    ax_v.set_ylabel("walked before the push (m/s)")
    for ax in (ax_s, ax_v):
        ax.set_xlabel("PPO iteration")
        ax.grid(alpha=0.3)
    ax_s.legend(fontsize=7)
    save_figure(fig, out)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("eval_dirs", nargs="*", type=Path)
    ap.add_argument("--out", type=Path, required=True)
    ap.add_argument("--csv", type=Path, default=None)
    ap.add_argument("--ref", type=parse_ref, action="append", default=[])
    ap.add_argument("--from-csv", type=Path, action="append", default=[], help="points of an earlier --csv file")
    ap.add_argument("--offset", type=parse_offset, action="append", default=[],
                    help="PATTERN=N: add N to the iterations of the runs whose label holds PATTERN")
    args = ap.parse_args(argv)
    if not args.eval_dirs and not args.from_csv:
        ap.error("give EVAL_DIRs or --from-csv files")
    new = offset_points(collect(args.eval_dirs), args.offset) if args.eval_dirs else []
    points = merge(*(read_points_csv(f) for f in args.from_csv), new)
    plot(points, args.out, args.ref)
    if args.csv:
        args.csv.parent.mkdir(parents=True, exist_ok=True)
        with args.csv.open("w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=list(points[0]))
            w.writeheader()
            w.writerows(points)
    for p in points:
        walked = "–" if p["walked_mps"] is None else f"{p['walked_mps']:.2f} m/s"  # older metrics lack it
        print(f"{p['run']:>40} {p['iteration']:>5}  survival {100 * p['survival']:5.1f} %  walked {walked}")
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
