"""Pack run folders for the trip back from the GPU machine (at most 8 files of 16 MiB there).

For every run folder under RUN_ROOT (one with a manifest.json), writes OUT/run-<task>-<robot>-s<k>.tgz
holding config.yaml, manifest.json, the TensorBoard events and the latest checkpoint only (enough to
resume and to evaluate). Usage: python scripts/gpu/pack_runs.py RUN_ROOT OUT [--tag NAME]
With --tag the packs are named run-<task>-<robot>-s<k>--NAME.tgz (a job's own run root, train_round.sh).
"""

import json
import sys
import tarfile
from pathlib import Path

args = sys.argv[1:]
tag = ""
if "--tag" in args:
    i = args.index("--tag")
    tag, args = f"--{args[i + 1]}", args[:i] + args[i + 2:]
root, out = Path(args[0]), Path(args[1])
out.mkdir(parents=True, exist_ok=True)
for manifest in sorted(root.glob("*/*/stage*/*/manifest.json")):
    run = manifest.parent
    m = json.loads(manifest.read_text())
    keep = [run / "manifest.json", run / "config.yaml", *run.glob("events.out.tfevents*")]
    if m.get("checkpoint"):
        keep.append(run / m["checkpoint"])
    task, robot, stage = run.parts[-4], run.parts[-3], run.parts[-2]
    dest = out / f"run-{task}-{robot}-{stage}{tag}.tgz"
    with tarfile.open(dest, "w:gz") as tar:
        for f in keep:
            if f.exists():
                tar.add(f, arcname=str(f.relative_to(root)))
    print(f"packed {run} ({m.get('iterations_done')} iterations, {m.get('status')}) -> {dest.name} "
          f"{dest.stat().st_size / 1e6:.1f} MB")
