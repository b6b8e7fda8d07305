"""Is one robot pushed out less than another in the turn evaluation, beyond episode-to-episode noise?

    python scripts/compare_pushout.py runs/zoo/compare/turn_32 [--a none] [--b widowx] [--out F.md]

Reads `<dir>/<robot>/metrics.json` of a `mode=eval task=turn` run with `+eval.turn.repeats=N` and,
per commanded speed, over the episodes that did not fall: the median push-out of each robot, their
difference (a − b) with a bootstrap 95 % interval (4000 resamples, seeded), and the same for the
push-out divided by the speed each episode ran before the command, since push-out grows with speed
and the two robots do not run quite the same speed (session 6's bare robot: 1.01 / 1.22 / 1.48 m at
2.36 / 2.85 / 3.31 m/s, about in proportion, so a first-order correction). Prints a Markdown table (and writes it to --out).
"""

from __future__ import annotations

import argparse
import json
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
    text = table(compare(args.folder, args.a, args.b), args.a, args.b)
    print(text, end="")
    if args.out is not None:
        args.out.write_text(text)


if __name__ == "__main__":
    main()
