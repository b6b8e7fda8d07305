"""Push-out of many checkpoints per robot, one dot per checkpoint: how far apart are the policies?

    python scripts/plot_pushout_checkpoints.py DIR --groups 'none_*' 'widowx_*' 'widowx-locked_*' \
        [--labels none WidowX 'WidowX, arm locked'] [--out F.png]

DIR is a `mode=eval task=turn` folder with `+eval.turn.repeats=N` and several checkpoints (one
subfolder each; the groups are glob patterns over their names, as in scripts/compare_pushout.py). Per
commanded speed, one panel: a dot per checkpoint at its median push-out over the episodes that did not
fall, a bar from its 25th to its 75th percentile, a cross per group at the mean of its checkpoints'
medians, and the paper's 4.5 m/s values (1.74 m without the arm, 1.2 m with it) as lines.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from compare_pushout import checkpoints, episodes  # noqa: E402

PAPER_4_5 = {"without the arm": 1.74, "with the arm": 1.2}


def group_pushouts(folder: Path, patterns: list[str]) -> dict:
    """{speed: {pattern: [(checkpoint name, [push-out of each episode that did not fall])]}}."""
    out: dict = {}
    for pattern in patterns:
        for name in checkpoints(folder, pattern):
            m = json.loads((folder / name / "metrics.json").read_text())
            if "repeats" not in m:
                raise ValueError(f"{folder / name}: no per-episode results; evaluate with +eval.turn.repeats=N")
            for speed in m["repeats"]:
                out.setdefault(float(speed), {}).setdefault(pattern, []).append(
                    (name, [p for p, _ in episodes(m, speed)]))
    return out


def plot(data: dict, patterns: list[str], labels: list[str], out: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    speeds = sorted(data)
    wide = len(labels) > 3  # more groups than fit side by side: wider panels, slanted labels
    fig, axes = plt.subplots(1, len(speeds), figsize=((4.2 + 0.55 * max(0, len(labels) - 3)) * len(speeds), 4.0 + 0.8 * wide),
                             squeeze=False)
    for ax, speed in zip(axes[0], speeds):
        for i, (pattern, label) in enumerate(zip(patterns, labels)):
            ckpts = [(n, np.asarray(p)) for n, p in data[speed].get(pattern, []) if len(p)]
            xs = i + np.linspace(-0.25, 0.25, len(ckpts)) if len(ckpts) > 1 else np.array([float(i)])
            meds = [float(np.median(p)) for _, p in ckpts]
            for x, (_, p), med in zip(xs, ckpts, meds):
                lo, hi = np.percentile(p, [25, 75])
                ax.plot([x, x], [lo, hi], color=f"C{i}", alpha=0.5, lw=1.5)
                ax.plot(x, med, "o", color=f"C{i}", ms=5)
            if meds:
                ax.plot(i, np.mean(meds), "x", color="k", ms=10, mew=2)
        if speed == 4.5:
            for (what, v), style in zip(PAPER_4_5.items(), ("--", ":")):
                ax.axhline(v, color="gray", ls=style, lw=1, label=f"paper, {what}")
            ax.legend(fontsize=8, loc="upper left")
        ax.set_xticks(range(len(labels)), labels, fontsize=9, rotation=30 if wide else 0, ha="right" if wide else "center")
        ax.set_title(f"{speed:g} m/s commanded")
        ax.set_ylabel("push-out (m)")
        ax.grid(axis="y", alpha=0.3)
    fig.suptitle("Turn push-out per checkpoint: median (dot), 25–75 % of episodes (bar), mean of medians (x)",
                 fontsize=10)
    fig.tight_layout()
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=120)
    plt.close(fig)


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("folder", type=Path)
    ap.add_argument("--groups", nargs="+", required=True, help="glob patterns over the checkpoint folders")
    ap.add_argument("--labels", nargs="+", default=None, help="one per group (default: the patterns)")
    ap.add_argument("--out", type=Path, default=Path("pushout_checkpoints.png"))
    args = ap.parse_args(argv)
    labels = args.labels or args.groups
    if len(labels) != len(args.groups):
        raise SystemExit(f"plot_pushout_checkpoints: {len(args.groups)} groups but {len(labels)} labels")
    try:
        data = group_pushouts(args.folder, args.groups)
    except (ValueError, OSError) as e:
        raise SystemExit(f"plot_pushout_checkpoints: {e}") from None
    plot(data, args.groups, labels, args.out)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
