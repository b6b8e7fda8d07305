"""Is one robot pushed out less than another in the turn evaluation, beyond episode-to-episode noise?

    python scripts/compare_pushout.py runs/zoo/compare/turn_32 [--a none] [--b widowx] [--out F.md]
    python scripts/compare_pushout.py DIR --a 'none_*' --b 'widowx_*'     (several checkpoints each)

Reads `<dir>/<robot>/metrics.json` of a `mode=eval task=turn` run with `+eval.turn.repeats=N` and,
per commanded speed, over the episodes that did not fall: the median push-out of each robot, their
difference (a − b) with a bootstrap 95 % interval (4000 resamples, seeded), and the same for the
push-out divided by the speed each episode ran before the command, since push-out grows with speed
and the two robots do not run quite the same speed (session 6's bare robot: 1.01 / 1.22 / 1.48 m at
2.36 / 2.85 / 3.31 m/s, about in proportion, so a first-order correction). Prints a Markdown table (and writes it to --out).

--a / --b may be glob patterns over the folder's subfolders (one per checkpoint of a `mode=eval` with
several checkpoints). When either names more than one checkpoint the comparison is of policies, not of
one checkpoint each: the statistic is the mean over a group's checkpoints of each checkpoint's median
push-out, and its interval comes from a two-level bootstrap (checkpoints resampled, then each chosen
checkpoint's episodes). Why: from one training run, checkpoints ~100 iterations apart with the same
training reward differ by up to 0.3 m at 4.5 m/s (session 14), as much as the robots do.
"""

from __future__ import annotations

import argparse
import fnmatch
import json
import re
import statistics
from pathlib import Path

import numpy as np


def bootstrap_median_diff(x: list[float], y: list[float], resamples: int = 4000, seed: int = 0) -> tuple[float, float, float]:
    """median(x) − median(y) and its bootstrap 95 % interval (percentiles 2.5 / 97.5)."""
    rng = np.random.default_rng(seed)
    xa, ya = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    mx = np.median(xa[rng.integers(0, len(xa), (resamples, len(xa)))], axis=1)
    my = np.median(ya[rng.integers(0, len(ya), (resamples, len(ya)))], axis=1)
    lo, hi = np.percentile(mx - my, [2.5, 97.5])
    return statistics.median(x) - statistics.median(y), float(lo), float(hi)


def episodes(metrics: dict, speed: str) -> list[tuple[float, float]]:
    """(push-out, speed run) of each episode at `speed` that did not fall."""
    r = metrics["repeats"][speed]
    return [(p, s) for p, s, fell in zip(r["pushout_max_m_each"], r["speed_at_cmd_mps_each"], r["fell_each"])
            if not fell and p is not None and s is not None]


def compare(folder: Path, a: str = "none", b: str = "widowx") -> list[dict]:
    ma = json.loads((folder / a / "metrics.json").read_text())
    mb = json.loads((folder / b / "metrics.json").read_text())
    if "repeats" not in ma or "repeats" not in mb:
        raise ValueError(f"{folder}: no per-episode results; evaluate with +eval.turn.repeats=N")
    rows = []
    for speed in sorted(set(ma["repeats"]) & set(mb["repeats"]), key=float):
        ea, eb = episodes(ma, speed), episodes(mb, speed)
        if len(ea) < 2 or len(eb) < 2:
            continue
        row = {"speed": float(speed), "n": (len(ea), len(eb)),
               "falls": (ma["repeats"][speed]["fell"], mb["repeats"][speed]["fell"]),
               "median": (statistics.median(p for p, _ in ea), statistics.median(p for p, _ in eb)),
               "speed_run": (statistics.median(s for _, s in ea), statistics.median(s for _, s in eb))}
        row["diff"] = bootstrap_median_diff([p for p, _ in ea], [p for p, _ in eb])
        row["diff_per_speed"] = bootstrap_median_diff([p / s for p, s in ea], [p / s for p, s in eb])
        rows.append(row)
    return rows


def checkpoints(folder: Path, pattern: str) -> list[str]:
    """The subfolders of `folder` whose name matches `pattern` (a name or a glob) and hold metrics.json,
    in natural order (numbers compared as numbers: run folders by time, checkpoints by iteration)."""
    names = sorted((d.name for d in folder.iterdir() if (d / "metrics.json").is_file() and fnmatch.fnmatch(d.name, pattern)),
                   key=lambda n: [int(t) if t.isdigit() else t for t in re.split(r"(\d+)", n)])  # model_50 before model_133
    if not names:
        have = sorted(d.name for d in folder.iterdir() if (d / "metrics.json").is_file())
        raise ValueError(f"{folder}: no checkpoint folder matches {pattern!r}; there are {have}")
    return names


def bootstrap_group_mean_median(groups: list[np.ndarray], resamples: int, rng) -> np.ndarray:
    """`resamples` draws of the mean over checkpoints of each checkpoint's median: the checkpoints are
    resampled with replacement, then the episodes of each chosen checkpoint."""
    k = len(groups)
    med = np.stack([np.median(g[rng.integers(0, len(g), (resamples, len(g)))], axis=1) for g in groups])  # (k, R)
    pick = rng.integers(0, k, (resamples, k))
    return med[pick, np.arange(resamples)[:, None]].mean(axis=1)


def compare_groups(folder: Path, a: str, b: str, resamples: int = 4000, seed: int = 0) -> list[dict]:
    """Like `compare`, for groups of checkpoints (`checkpoints(folder, a)` against `checkpoints(folder, b)`)."""
    names = {"a": checkpoints(folder, a), "b": checkpoints(folder, b)}
    if set(names["a"]) & set(names["b"]):
        raise ValueError(f"{folder}: {a!r} and {b!r} both match {sorted(set(names['a']) & set(names['b']))}")
    metrics = {g: [json.loads((folder / n / "metrics.json").read_text()) for n in ns] for g, ns in names.items()}
    for g, ms in metrics.items():
        for n, m in zip(names[g], ms):
            if "repeats" not in m:
                raise ValueError(f"{folder / n}: no per-episode results; evaluate with +eval.turn.repeats=N")
    speeds = set.intersection(*(set(m["repeats"]) for ms in metrics.values() for m in ms))
    rng = np.random.default_rng(seed)
    rows = []
    for speed in sorted(speeds, key=float):
        eps = {g: [episodes(m, speed) for m in ms] for g, ms in metrics.items()}
        if any(len(e) < 2 for es in eps.values() for e in es):
            continue
        row = {"speed": float(speed), "names": names,
               "checkpoint_medians": {g: [statistics.median(p for p, _ in e) for e in es] for g, es in eps.items()},
               "n": tuple(sum(len(e) for e in eps[g]) for g in "ab"),
               "falls": tuple(sum(m["repeats"][speed]["fell"] for m in metrics[g]) for g in "ab")}
        for key, value in (("diff", lambda p, s: p), ("diff_per_speed", lambda p, s: p / s)):
            groups = {g: [np.array([value(p, s) for p, s in e]) for e in es] for g, es in eps.items()}
            point = {g: float(np.mean([np.median(x) for x in gs])) for g, gs in groups.items()}
            draws = (bootstrap_group_mean_median(groups["a"], resamples, rng)
                     - bootstrap_group_mean_median(groups["b"], resamples, rng))
            lo, hi = np.percentile(draws, [2.5, 97.5])
            row[key] = (point["a"] - point["b"], float(lo), float(hi))
            if key == "diff":
                row["mean_median"] = (point["a"], point["b"])
        rows.append(row)
    return rows


def group_table(rows: list[dict], a: str, b: str) -> str:
    out = [f"| commanded (m/s) | checkpoints {a} / {b} | episodes | falls | mean of checkpoint medians {a} / {b} (m) | "
           f"range {a} / {b} (m) | {a} − {b}, push-out (m) [95 %] | {a} − {b}, per m/s run [95 %] |",
           "|---|---|---|---|---|---|---|---|"]
    for r in rows:
        d, q, cm = r["diff"], r["diff_per_speed"], r["checkpoint_medians"]
        out.append(f"| {r['speed']:g} | {len(cm['a'])} / {len(cm['b'])} | {r['n'][0]} / {r['n'][1]} | "
                   f"{r['falls'][0]} / {r['falls'][1]} | {r['mean_median'][0]:.2f} / {r['mean_median'][1]:.2f} | "
                   f"{min(cm['a']):.2f}–{max(cm['a']):.2f} / {min(cm['b']):.2f}–{max(cm['b']):.2f} | "
                   f"{d[0]:+.3f} [{d[1]:+.3f}, {d[2]:+.3f}] | {q[0]:+.3f} [{q[1]:+.3f}, {q[2]:+.3f}] |")
    out.append("")
    for g, label in (("a", a), ("b", b)):
        for i, n in enumerate(rows[0]["names"][g] if rows else []):
            meds = " / ".join(f"{r['checkpoint_medians'][g][i]:.2f}" for r in rows)
            out.append(f"- {label}: `{n}` median push-out {meds} m")
    return "\n".join(out) + "\n"


def table(rows: list[dict], a: str, b: str) -> str:
    out = [f"| commanded (m/s) | episodes {a} / {b} | falls | median push-out {a} / {b} (m) | speed run (m/s) | "
           f"{a} − {b}, push-out (m) [95 %] | {a} − {b}, push-out per m/s run [95 %] |",
           "|---|---|---|---|---|---|---|"]
    for r in rows:
        d, q = r["diff"], r["diff_per_speed"]
        out.append(f"| {r['speed']:g} | {r['n'][0]} / {r['n'][1]} | {r['falls'][0]} / {r['falls'][1]} | "
                   f"{r['median'][0]:.2f} / {r['median'][1]:.2f} | {r['speed_run'][0]:.2f} / {r['speed_run'][1]:.2f} | "
                   f"{d[0]:+.3f} [{d[1]:+.3f}, {d[2]:+.3f}] | {q[0]:+.3f} [{q[1]:+.3f}, {q[2]:+.3f}] |")
    return "\n".join(out) + "\n"


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("folder", type=Path)
    ap.add_argument("--a", default="none")
    ap.add_argument("--b", default="widowx")
    ap.add_argument("--out", type=Path, default=None)
    args = ap.parse_args(argv)
    try:
        if len(checkpoints(args.folder, args.a)) > 1 or len(checkpoints(args.folder, args.b)) > 1:
            text = group_table(compare_groups(args.folder, args.a, args.b), args.a, args.b)
        else:
            text = table(compare(args.folder, checkpoints(args.folder, args.a)[0], checkpoints(args.folder, args.b)[0]),
                         args.a, args.b)
    except (ValueError, OSError) as e:
        raise SystemExit(f"compare_pushout: {e}") from None
    print(text, end="")
    if args.out is not None:
        args.out.write_text(text)


if __name__ == "__main__":
    main()
