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
import shutil
from pathlib import Path

import torch

from tailwarp.checkpoints import save_checkpoint
from tailwarp.runner import load_policy_checkpoint, run_checkpoint


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("run_dir", type=Path)
    ap.add_argument("--zoo", type=Path, default=Path("runs/zoo"))
    ap.add_argument("--name", default=None, help="suffix of the folder name: <task>-<robot>-NAME")
    ap.add_argument("--checkpoint", default=None, help="a checkpoint file of RUN_DIR (default: the run's own)")
    ap.add_argument("--note", default="")
    ap.add_argument("--commit", default=None, help="git commit the run was trained with")
    args = ap.parse_args()

    ckpt_path = run_checkpoint(args.run_dir) if args.checkpoint is None else args.run_dir / args.checkpoint
    if not ckpt_path.is_file():
        raise SystemExit(f"make_zoo: {ckpt_path} is not a checkpoint file of {args.run_dir}")
    ckpt = load_policy_checkpoint(ckpt_path)
    manifest = json.loads((args.run_dir / "manifest.json").read_text())
    dest = args.zoo / (f"{manifest['task']}-{manifest['robot']}" + (f"-{args.name}" if args.name else ""))
    dest.mkdir(parents=True, exist_ok=True)
    infos = {k: v for k, v in (ckpt.get("infos") or {}).items() if k != "path"}
    policy = {"actor_state_dict": ckpt["actor_state_dict"], "critic_state_dict": ckpt["critic_state_dict"],
              "iter": ckpt.get("iter"), "infos": infos}
    save_checkpoint(dest / "policy.pt", policy)
    shutil.copyfile(args.run_dir / "config.yaml", dest / "config.yaml")
    manifest.update(checkpoint="policy.pt", checkpoints=["policy.pt"])
    manifest["zoo"] = {
        "source_run": str(args.run_dir), "source_checkpoint": ckpt_path.name,
        "iterations": ckpt.get("iter"), "commit": args.commit, "note": args.note,
    }
    (dest / "manifest.json").write_text(json.dumps(manifest, indent=2) + "\n")
    size = (dest / "policy.pt").stat().st_size / 1e6
    print(f"{dest}: policy.pt {size:.2f} MB from {ckpt_path} ({ckpt.get('iter')} iterations)")


if __name__ == "__main__":
    torch.set_grad_enabled(False)
    main()
