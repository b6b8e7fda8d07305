"""Training curves of one or more run folders, from their TensorBoard events, on one figure.

    python scripts/plot_training.py RUN_DIR [RUN_DIR ...] [--out curves.png] [--tags TAG,TAG,...] [--labels A,B,...]

Every event file of a run is read (a resumed run writes one per round) and merged by iteration, the
later file winning. Iterations in which no episode ended carry no per-episode means
(`Episode_Reward/*`, `Episode_Termination/*`, `Episode/length_s`); logs written before session 6
held zeros there, which are dropped (`drop_empty_iterations`). One panel per tag (default: mean step reward, policy std, mean episode length,
survival, and every `Curriculum/*` value found), one line per run, labelled `<task>/<robot>/stage<k>`
from the run's manifest (runs sharing a label get their run root's name appended) or by `--labels`. Rounds are marked with thin vertical lines where a run was resumed.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

DEFAULT_TAGS = ["Train/mean_step_reward", "Policy/mean_std", "Episode/length_s", "Episode/episode_survival"]


def read_scalars(run_dir: Path) -> dict[str, dict[int, float]]:
    """``{tag: {iteration: value}}`` over all event files of ``run_dir`` (sorted by name: time order)."""
    from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

    files = sorted(Path(run_dir).glob("events.out.tfevents.*"))
    if not files:
        raise FileNotFoundError(f"{run_dir}: no TensorBoard event files (events.out.tfevents.*)")
    out: dict[str, dict[int, float]] = {}
    for f in files:
        acc = EventAccumulator(str(f), size_guidance={"scalars": 0})
        acc.Reload()
        for tag in acc.Tags()["scalars"]:
            series = out.setdefault(tag, {})
            for e in acc.Scalars(tag):
                series[int(e.step)] = float(e.value)
    return out


EPISODE_PREFIXES = ("Episode_Reward/", "Episode_Termination/", "Episode/length_s")


def drop_empty_iterations(scalars: dict[str, dict[int, float]]) -> dict[str, dict[int, float]]:
    """Remove the per-episode means of iterations in which no episode ended.

    Such an iteration has `Episode/ended` 0 (logs from session 6 on), or, in older logs, which logged
    zeros there, `Episode/length_s` exactly 0 (a real episode lasts at least one control step)."""
    ended = scalars.get("Episode/ended", {})  # a run resumed across sessions has both kinds of iterations
    empty = {i for i, v in ended.items() if v == 0.0}
    empty |= {i for i, v in scalars.get("Episode/length_s", {}).items() if v == 0.0 and i not in ended}
    return {tag: ({i: v for i, v in series.items() if i not in empty} if tag.startswith(EPISODE_PREFIXES) else series)
            for tag, series in scalars.items()}


def run_label(run_dir: Path) -> str:
    m = Path(run_dir) / "manifest.json"
    if m.is_file():
        d = json.loads(m.read_text())
        return f"{d.get('task')}/{d.get('robot')}/stage{d.get('stage')}"
    return Path(run_dir).name


def run_labels(runs: list[Path]) -> list[str]:
    """One label per run: ``run_label``, and where several runs share one, the name of each one's run
    root (its config's ``run_root``: ``runs_armstd``), then its run folder's name, appended."""
    labels = [run_label(r) for r in runs]
    for extra in (_run_root_name, lambda r: Path(r).name):
        seen = [labels.count(lb) for lb in labels]
        labels = [f"{lb} ({extra(r)})" if n > 1 else lb for lb, n, r in zip(labels, seen, runs)]
    return labels


def _run_root_name(run_dir: Path) -> str:
    cfg = Path(run_dir) / "config.yaml"
    if cfg.is_file():
        from omegaconf import OmegaConf

        root = OmegaConf.load(cfg).get("run_root")
        if root:
            return Path(str(root)).name
    return Path(run_dir).parents[3].name if len(Path(run_dir).parents) > 3 else "?"


def resume_points(run_dir: Path) -> list[int]:
    m = Path(run_dir) / "manifest.json"
    return [int(r["at_iteration"]) for r in json.loads(m.read_text()).get("resumes", [])] if m.is_file() else []


def plot(runs: list[Path], out: Path, tags: list[str] | None = None, labels: list[str] | None = None) -> list[str]:
    """Write the figure (one line per run, labelled ``labels`` or ``run_labels``); return the tags drawn."""
    import matplotlib.pyplot as plt

    from tailwarp.eval.figures import save_figure  # sets the Agg backend

    if labels is not None and len(labels) != len(runs):
        raise ValueError(f"{len(labels)} labels for {len(runs)} runs")
    names = dict(zip(runs, labels if labels is not None else run_labels(runs)))
    data = {r: drop_empty_iterations(read_scalars(r)) for r in runs}
    if tags is None:
        found = set().union(*(d.keys() for d in data.values()))
        tags = [t for t in DEFAULT_TAGS if t in found] + sorted(t for t in found if t.startswith("Curriculum/"))
    if not tags:
        raise ValueError("none of the requested tags is in these runs")
    cols = min(3, len(tags))
    rows = (len(tags) + cols - 1) // cols
    fig, axes = plt.subplots(rows, cols, figsize=(5.2 * cols, 3.4 * rows), squeeze=False)
    for ax, tag in zip(axes.flat, tags):
        for r, d in data.items():
            series = d.get(tag)
            if not series:
                continue
            it = sorted(series)
            (line,) = ax.plot(it, [series[i] for i in it], lw=1.2, label=names[r])
            for p in resume_points(r):
                ax.axvline(p, color=line.get_color(), lw=0.5, alpha=0.3)
        ax.set_title(tag, fontsize=10)
        ax.set_xlabel("PPO iteration")
        ax.grid(alpha=0.3)
    for ax in list(axes.flat)[len(tags):]:
        ax.axis("off")
    axes.flat[0].legend(fontsize=7)
    save_figure(fig, out)
    return tags


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("runs", nargs="+", type=Path)
    ap.add_argument("--out", type=Path, default=Path("training_curves.png"))
    ap.add_argument("--tags", default=None, help="comma-separated TensorBoard tags (default: see above)")
    ap.add_argument("--labels", default=None,
                    help="comma-separated legend labels, one per run (default: task/robot/stage, made unique)")
    args = ap.parse_args()
    tags = plot(args.runs, args.out, args.tags.split(",") if args.tags else None,
                args.labels.split(",") if args.labels else None)
    print(f"wrote {args.out} ({len(args.runs)} runs; {', '.join(tags)})")


if __name__ == "__main__":
    main()
