"""Pack run folders for the trip back from the GPU machine (at most 8 files of 16 MiB there).

For every run folder under RUN_ROOT (one with a manifest.json), writes OUT/run-<task>-<robot>-s<k>.tgz
holding config.yaml, manifest.json, the TensorBoard events and the latest checkpoint only (enough to
resume and to evaluate). Usage: python scripts/gpu/pack_runs.py RUN_ROOT OUT [--tag NAME] [--policies]
With --tag the packs are named run-<task>-<robot>-s<k>--NAME.tgz (a job's own run root, train_round.sh).
With --policies the run's other checkpoints come too, as policies only (actor and critic with their
normalisers, no optimizer state: ~1.6 MB each, evaluable, not resumable) in <run>/policies/model_<N>.pt
beside a copy of config.yaml, newest first while the pack stays under MAX_MB (default 15). Why: one
checkpoint's turn push-out at 4.5 m/s differs from the next one's by up to 0.3 m (session 14), so a
comparison of robots needs several checkpoints of each.
"""

import json
import os
import re
import sys
import tarfile
import tempfile
from pathlib import Path

args = sys.argv[1:]
tag = ""
if "--tag" in args:
    i = args.index("--tag")
    tag, args = f"--{args[i + 1]}", args[:i] + args[i + 2:]
policies = "--policies" in args
args = [a for a in args if a != "--policies"]
max_bytes = float(os.environ.get("MAX_MB", "15")) * 2**20
root, out = Path(args[0]), Path(args[1])
out.mkdir(parents=True, exist_ok=True)


def iteration(path: Path) -> int:
    m = re.fullmatch(r"model_(\d+)\.pt", path.name)
    return int(m.group(1)) if m else -1


def policy_copies(run: Path, latest: str, room: float, tmp: Path) -> list[tuple[Path, str]]:
    """(file, name in the pack) of the run's other checkpoints as policies, newest first, within `room` bytes."""
    import torch

    from tailwarp.checkpoints import load_checkpoint

    files = [(run / "config.yaml", "policies/config.yaml")]
    room -= (run / "config.yaml").stat().st_size
    for ckpt in sorted((p for p in run.glob("model_*.pt") if p.name != latest and iteration(p) > 0), key=iteration, reverse=True):
        try:
            c = load_checkpoint(ckpt)
        except Exception as e:  # noqa: BLE001 - a broken file must not cost the round its packs
            print(f"pack_runs: {ckpt}: not packed as a policy ({type(e).__name__}: {str(e).splitlines()[0] if str(e) else ''})")
            continue
        small = tmp / f"{run.name}-{ckpt.name}"
        torch.save({k: c[k] for k in ("actor_state_dict", "critic_state_dict", "iter", "infos") if k in c}, small)
        if small.stat().st_size > room:
            break
        room -= small.stat().st_size
        files.append((small, f"policies/{ckpt.name}"))
    return files if len(files) > 1 else []


def pack(run: Path, tmp: Path) -> None:
    m = json.loads((run / "manifest.json").read_text())
    keep = [(f, str(f.relative_to(root))) for f in [run / "manifest.json", run / "config.yaml", *run.glob("events.out.tfevents*")]]
    if m.get("checkpoint"):
        keep.append((run / m["checkpoint"], str((run / m["checkpoint"]).relative_to(root))))
    if policies and (run / "config.yaml").exists():
        used = sum(f.stat().st_size for f, _ in keep if f.exists())
        rel = run.relative_to(root)
        keep += [(f, str(rel / name)) for f, name in policy_copies(run, m.get("checkpoint") or "", max_bytes - used, tmp)]
    task, robot, stage = run.parts[-4], run.parts[-3], run.parts[-2]
    dest = out / f"run-{task}-{robot}-{stage}{tag}.tgz"
    with tarfile.open(dest, "w:gz") as tar:
        for f, name in keep:
            if f.exists():
                tar.add(f, arcname=name)
    extra = sum(1 for _, name in keep if "/policies/model_" in name)
    print(f"packed {run} ({m.get('iterations_done')} iterations, {m.get('status')}) -> {dest.name} "
          f"{dest.stat().st_size / 1e6:.1f} MB" + (f", {extra} more checkpoints as policies" if extra else ""))


with tempfile.TemporaryDirectory() as tmpdir:
    for manifest in sorted(root.glob("*/*/stage*/*/manifest.json")):
        pack(manifest.parent, Path(tmpdir))
