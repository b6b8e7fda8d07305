"""Two balance evaluations, push by push: which pushes only one of them survived, and is that chance?

    python scripts/compare_balance_grids.py A B [--also A2 B2 ...] [--region] [--level-deg 30]

A and B are `mode=eval task=balance` outputs of one checkpoint each: a `metrics.json`, or a folder
holding one (a multi-checkpoint evaluation keeps one folder per label, e.g.
`runs/zoo/compare/balance_walking/widowx`). Both must cover the same grid of impulses (the same
`eval.balance` settings), so each push meets both policies with the same start-state noise (`seed`).

Printed for the whole grid, the training region (50–100 N·s; `--region` prints only that), and its
level pushes (within `--level-deg` of the horizontal, where walking robots differ; session 22): how
many pushes each survived, how many only A or only B survived, and McNemar's exact two-sided p over
those (tailwarp.eval.metrics.paired_survival). A difference of a few points on the 337-push grid
can be significant or not depending on how the outcomes pair up; this says which.

`--also A2 B2` (repeatable) pools more pairs into the test: each pair is the same two policies over
another draw of the start-state noise (e.g. `mode=eval ... seed=1`, `runs/zoo/compare/balance_walking_seed1`),
checked for a common grid pair by pair, then counted push by push with the first (session 29: the
shipped walking policies over three draws, 1011 pushes). Both sides of a pair must share their `seed`:
metrics.json does not record it, results.md's protocol settings do.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

from tailwarp.eval.metrics import in_training_region, paired_survival, push_elevation_deg


def load_grid(path: Path) -> tuple[np.ndarray, np.ndarray]:
    """(impulses ``[P, 3]`` N·s, survived ``[P]``) of one checkpoint's balance evaluation."""
    f = path / "metrics.json" if path.is_dir() else path
    if not f.is_file():
        subs = sorted(p.name for p in path.iterdir() if (p / "metrics.json").is_file()) if path.is_dir() else []
        hint = f"; its checkpoints: {', '.join(subs)} (pass {path}/<label>)" if subs else ""
        raise FileNotFoundError(f"no metrics.json at {path}{hint}")
    m = json.loads(f.read_text())
    if m.get("task") != "balance" or "grid" not in m:
        raise ValueError(f"{f}: not a balance evaluation (task {m.get('task')!r})")
    return (np.array([g["impulse_Ns"] for g in m["grid"]], dtype=float),
            np.array([bool(g["survived"]) for g in m["grid"]], dtype=bool))


def pool(grids: list[tuple[np.ndarray, np.ndarray]]) -> tuple[np.ndarray, np.ndarray]:
    """Several evaluations' grids as one: the impulses ``[sum P, 3]`` and survived flags, in turn."""
    return np.concatenate([j for j, _ in grids]), np.concatenate([s for _, s in grids])


def check_same_grid(ja: np.ndarray, jb: np.ndarray) -> None:
    """Raise ValueError unless two evaluations' impulses ``[P, 3]`` are the same grid, push for push."""
    if ja.shape != jb.shape or not np.allclose(ja, jb):
        raise ValueError("the two evaluations cover different grids of impulses: evaluate both with the "
                         "same eval.balance settings")


def compare(a: tuple[np.ndarray, np.ndarray], b: tuple[np.ndarray, np.ndarray], level_deg: float = 30.0,
            region_only: bool = False) -> list[dict]:
    """Per subset of the grid (all, the training region, its level pushes): the survived counts of A
    and B, the pushes only one survived, and McNemar's exact p."""
    (ja, sa), (jb, sb) = a, b
    check_same_grid(ja, jb)
    region = in_training_region(ja)
    subsets = [("training region, 50-100 N·s", region),
               (f"its level pushes (within {level_deg:g}°)", region & (np.abs(push_elevation_deg(ja)) <= level_deg))]
    if not region_only:
        subsets.insert(0, ("whole grid", np.ones(len(ja), dtype=bool)))
    rows = []
    for name, m in subsets:
        only_a, only_b, p = paired_survival(sa[m], sb[m])
        rows.append({"subset": name, "pushes": int(m.sum()), "a": int(sa[m].sum()), "b": int(sb[m].sum()),
                     "only_a": only_a, "only_b": only_b, "p": p})
    return rows


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("a", type=Path, help="a balance evaluation's metrics.json or its folder")
    ap.add_argument("b", type=Path, help="the other, over the same grid")
    ap.add_argument("--also", nargs=2, action="append", type=Path, default=[], metavar=("A2", "B2"),
                    help="another pair of the same two policies over another draw (seed), pooled with A B; repeatable")
    ap.add_argument("--region", action="store_true", help="the training region only")
    ap.add_argument("--level-deg", type=float, default=30.0, help="level: within this of the horizontal (default 30)")
    args = ap.parse_args(argv)
    try:
        pairs = []
        for pa, pb in [(args.a, args.b), *args.also]:
            a, b = load_grid(pa), load_grid(pb)
            try:
                check_same_grid(a[0], b[0])
            except ValueError as e:
                raise ValueError(f"{pa} against {pb}: {e}") from None
            pairs.append((a, b))
        rows = compare(pool([a for a, _ in pairs]), pool([b for _, b in pairs]), args.level_deg, args.region)
    except (FileNotFoundError, ValueError) as e:
        sys.exit(f"compare_balance_grids: {e}")
    print(f"A: {', '.join(str(a) for a in [args.a, *(x for x, _ in args.also)])}")
    print(f"B: {', '.join(str(b) for b in [args.b, *(y for _, y in args.also)])}")
    if args.also:
        print(f"({len(pairs)} pairs pooled push by push)")
    print()
    print("| pushes | of | A survived | B survived | only A | only B | McNemar exact p |")
    print("|---|---|---|---|---|---|---|")
    for r in rows:
        print(f"| {r['subset']} | {r['pushes']} | {r['a']} ({r['a'] / r['pushes']:.1%}) | {r['b']} ({r['b'] / r['pushes']:.1%}) "
              f"| {r['only_a']} | {r['only_b']} | {r['p']:.4f} |")


if __name__ == "__main__":
    main()
