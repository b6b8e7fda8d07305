"""Keep a GPU round's trained policies in the repository as soon as the round comes back.

    python scripts/keep_round.py PACK_DIR --round NAME [--out runs/candidates] [--commit SHA] [--note TEXT]

PACK_DIR holds what a round's call brought back (`$OUT` of scripts/gpu/train_round.sh): run-*.tgz packs
(scripts/gpu/pack_runs.py) and packs_<k>.tar bundles of them. Every run folder in them becomes a small
policy folder in scripts/make_zoo.py's format (policy.pt, 1.6-1.7 MB without optimizer state, config.yaml,
manifest.json with a `zoo` block), `<--out>/NAME/<task>-<robot>-seed<k>` (`-2`, `-3` ... when two runs share
those). Then commit that folder: `git add runs/candidates/NAME && git commit`. It prints the command. Exit
status 0 when every run was kept, 1 when some were not (a run without a readable checkpoint is named and
skipped), 2 when PACK_DIR holds no pack with a run or the round's folder is not empty.

Why: the packs come back into a git-ignored folder, and a checkout can be replaced by a fresh clone of
what was committed. Session 32's six balance runs (360 s of H200 training each) were lost that way
before they were judged. A candidate folder is evaluated like a shipped one
(`mode=eval checkpoint=[runs/candidates/NAME/balance-widowx-seed0,...]`), is already in make_zoo.py's format
(to ship it, copy it to `runs/zoo/<task>-<robot>/` and fill in its manifest's `zoo.note`), and is a valid start (`init_from=`) for the next round. It
cannot resume its run (no optimizer state): keep the packs for that. Delete the folder once the round is
judged; git history keeps it.
"""

from __future__ import annotations

import argparse
import json
import sys
import tarfile
import tempfile
from pathlib import Path

import torch

from tailwarp.manifest import read_manifest
from tailwarp.runs import CheckpointError, ship_policy


def unpack(pack_dir: Path, into: Path) -> list[tuple[Path, str]]:
    """Unpack PACK_DIR's run-*.tgz (and those bundled in packs_*.tar) into ``into``. Returns each run folder
    found with where it came from: ``<pack file>:<path in the pack>``."""
    bundled = into / "_bundled"
    bundled.mkdir(parents=True)
    for bundle in sorted(pack_dir.glob("packs_*.tar")):
        with tarfile.open(bundle) as t:
            t.extractall(bundled, filter="data")
    packs = sorted(pack_dir.glob("run-*.tgz")) + sorted(bundled.glob("run-*.tgz"))
    runs = []
    for i, pack in enumerate(packs):
        folder = into / f"pack{i}"
        with tarfile.open(pack) as t:
            t.extractall(folder, filter="data")
        runs += [(m.parent, f"{pack.name}:{m.parent.relative_to(folder).as_posix()}")
                 for m in sorted(folder.glob("**/manifest.json")) if "policies" not in m.parent.parts]
    return runs


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("pack_dir", type=Path)
    ap.add_argument("--round", required=True, help="the round's name, e.g. s33-balance (the folder under --out)")
    ap.add_argument("--out", type=Path, default=Path("runs/candidates"))
    ap.add_argument("--commit", default=None, help="git commit the runs were trained with")
    ap.add_argument("--note", default="", help="where and how they were trained (goes into each manifest)")
    args = ap.parse_args()
    if not args.pack_dir.is_dir():
        print(f"keep_round: {args.pack_dir} is not a folder", file=sys.stderr)
        return 2
    dest_root = args.out / args.round
    if dest_root.exists() and any(dest_root.iterdir()):
        print(f"keep_round: {dest_root} already holds a round: choose another --round, or delete it first", file=sys.stderr)
        return 2
    with tempfile.TemporaryDirectory() as tmp:
        runs = unpack(args.pack_dir, Path(tmp))
        if not runs:
            print(f"keep_round: no run-*.tgz pack with a run folder in {args.pack_dir}", file=sys.stderr)
            return 2
        kept = []
        for run, source in runs:
            m = read_manifest(run) or {}
            base = f"{m.get('task')}-{m.get('robot')}-seed{m.get('seed')}"
            name, k = base, 1
            while (dest_root / name).exists():
                k += 1
                name = f"{base}-{k}"
            try:
                policy = ship_policy(run, dest_root / name, note=args.note, commit=args.commit)
            except CheckpointError as e:
                print(f"keep_round: {source}: not kept ({e})", file=sys.stderr)
                continue
            manifest_path = dest_root / name / "manifest.json"  # the unpacking folder goes: name the pack instead
            manifest = json.loads(manifest_path.read_text())
            manifest["zoo"]["source_run"] = source
            manifest_path.write_text(json.dumps(manifest, indent=2) + "\n")
            iters = manifest["zoo"]["iterations"]
            print(f"{dest_root / name}: {policy.stat().st_size / 1e6:.2f} MB, {iters} iterations, "
                  f"{m.get('status')}, from {manifest['zoo']['source_run']}")
            kept.append(name)
    if not kept:
        return 1
    print(f"kept {len(kept)} of {len(runs)} runs; now: git add {dest_root} && git commit -m 'round {args.round}: candidates'")
    return 0 if len(kept) == len(runs) else 1


if __name__ == "__main__":
    torch.set_grad_enabled(False)
    sys.exit(main())
