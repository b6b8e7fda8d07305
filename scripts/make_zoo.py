"""Turn a training run folder into a small shipped policy: runs/zoo/<task>-<robot>/.

    python scripts/make_zoo.py RUN_DIR [--zoo runs/zoo] [--name NAME] [--checkpoint model_K.pt] [--note "trained on ..."] [--commit SHA]

Writes `policy.pt` (actor and critic with their observation normalisers, plus the checkpoint's
`infos`: observation layout, task, robot, stage, curriculum state; no optimizer state: ~1.6 MB; a
valid rsl_rl checkpoint, so `init_from=runs/zoo/<task>-<robot>` fine-tunes from it),
`config.yaml` (the run's resolved config, which evaluation reads for the robot and sim) and
`manifest.json` (the run's manifest with `checkpoint: policy.pt` and a `zoo` block saying where it
came from). `--name` replaces the folder name `<task>-<robot>` with `<task>-<robot>-NAME` (a second
policy of one task and robot, e.g. `balance-widowx-standing`; the default-checkpoint fallback below
finds `<task>-<robot>` only). `--checkpoint` ships that file of the run folder instead of the one the
manifest names (e.g. two runs compared at equal iterations). `mode=eval` / `mode=play` then take
`checkpoint=runs/zoo/<task>-<robot>`, and fall back to it by default when no finished run of that task
and robot exists under `run_root`.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import torch

from tailwarp.manifest import read_manifest
from tailwarp.runs import CheckpointError, ship_policy


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("run_dir", type=Path)
    ap.add_argument("--zoo", type=Path, default=Path("runs/zoo"))
    ap.add_argument("--name", default=None, help="suffix of the folder name: <task>-<robot>-NAME")
    ap.add_argument("--checkpoint", default=None, help="a checkpoint file of RUN_DIR (default: the run's own)")
    ap.add_argument("--note", default="")
    ap.add_argument("--commit", default=None, help="git commit the run was trained with")
    args = ap.parse_args()

    manifest = read_manifest(args.run_dir) or {}
    if not manifest:
        raise SystemExit(f"make_zoo: {args.run_dir} has no manifest.json: not a run folder")
    dest = args.zoo / (f"{manifest['task']}-{manifest['robot']}" + (f"-{args.name}" if args.name else ""))
    try:
        policy = ship_policy(args.run_dir, dest, checkpoint=args.checkpoint, note=args.note, commit=args.commit)
    except CheckpointError as e:
        raise SystemExit(f"make_zoo: {e}") from None
    zoo = json.loads((dest / "manifest.json").read_text())["zoo"]
    print(f"{dest}: policy.pt {policy.stat().st_size / 1e6:.2f} MB from {args.run_dir / zoo['source_checkpoint']} "
          f"({zoo['iterations']} iterations)")


if __name__ == "__main__":
    torch.set_grad_enabled(False)
    main()
