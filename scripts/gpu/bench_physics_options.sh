#!/usr/bin/env bash
# What the physics options cost (README Throughput, "Where the time goes"): `mode=bench` for one robot
# at NUM_ENVS worlds under the shipped solver settings and under one change each: pyramidal friction
# cones, no joint frictionloss (18 always-active constraint rows per world), the CG solver, the lower
# Newton caps 10 / 20. The shipped policies trained with the defaults (conf/sim/default.yaml); this
# measures speed only, not whether a policy behaves the same (docs/robots.md says what the defaults buy).
# The baseline runs first and last, so drift of the card between jobs shows.
# Other jobs change the training side instead (set TRAIN_ITERS > 0 to time it; TRAIN_LOGGER=tailwarp as in
# `mode=train`): `nonan` turns off rsl_rl's check_for_nan (four host reads per env step; the env checks its
# observations itself once per iteration), `syncfree` runs tailwarp.ppo:SyncFreePPO (rsl_rl's update without
# its 80 host reads), `syncfree_nonan` both; `graphed` runs tailwarp.ppo_graphed:GraphedPPO (that update replayed
# as one CUDA graph), `graphed_nonan` with check_for_nan off too; `gauss` samples actions with
# tailwarp.distributions:SyncFreeGaussian (rsl_rl's Gaussian without torch.normal's host read per env step),
# `fast` all three (GraphedPPO, no check_for_nan, SyncFreeGaussian; agent=ppo_fast), `fast_nofriction` that with no
# joint frictionloss (a case that may reach the 400 k target at 4096 worlds; it changes the dynamics). PROFILE_ITERS=K
# (needs TRAIN_ITERS > 0) adds 2K+1 iterations to each job (bench.profile_iterations: host time per phase of rsl_rl's
# loop, GPU busy against wall time, host syncs; tailwarp/bench_profile.py) and a column with the GPU's busy share (the profiler's kernel intervals: a lower bound, session 34). For example:
#   JOBS="base nonan syncfree syncfree_nonan base_again" TRAIN_ITERS=10 TRAIN_LOGGER=tailwarp ENV_COMPILE=true ...
# Usage (GPU machine, after `. .devkit/b/env.sh`):  OUT=$OUT ROBOT=widowx NUM_ENVS=4096 bash scripts/gpu/bench_physics_options.sh
# On this machine's CPU (a hint only; CPU cost is per-world work, the GPU's launch count):
#   DEVICE=cpu NUM_ENVS=256 STEPS=50 OUT=/tmp/pb bash scripts/gpu/bench_physics_options.sh
set -u
out=${OUT:?set OUT to the folder for the JSON files}
robot=${ROBOT:-widowx}; n=${NUM_ENVS:-4096}; steps=${STEPS:-200}; dev=${DEVICE:-cuda}; task=${TASK:-balance}
mkdir -p "$out"
nofric="robot.legs.frictionloss=0"; [ "$robot" = none ] || nofric="$nofric robot.arm.frictionloss=0"
job() {
  local name=$1; shift
  echo "[bench_physics_options] $name: $*"
  python -m tailwarp mode=bench task="$task" robot="$robot" device="$dev" num_envs="$n" bench.steps="$steps" \
    bench.train_iterations="${TRAIN_ITERS:-0}" bench.train_logger="${TRAIN_LOGGER:-none}" bench.profile_iterations="${PROFILE_ITERS:-0}" env_compile="${ENV_COMPILE:-false}" out="$out/physics-$robot-$n-$name.json" "$@" \
    > "$out/physics-$robot-$n-$name.log" 2>&1 || echo "[bench_physics_options] $name failed (see its .log)"
}
declare -A opts=(
  [base]="" [pyramidal]="sim.cone=pyramidal" [nofriction]="$nofric"
  [pyramidal_nofriction]="sim.cone=pyramidal $nofric" [cg]="sim.solver=cg"
  [caps10]="sim.iterations=10 sim.ls_iterations=20" [base_again]=""
  [nonan]="agent.check_for_nan=false" [syncfree]="agent.algorithm.class_name=tailwarp.ppo:SyncFreePPO"
  [syncfree_nonan]="agent.check_for_nan=false agent.algorithm.class_name=tailwarp.ppo:SyncFreePPO"
  [graphed]="agent.algorithm.class_name=tailwarp.ppo_graphed:GraphedPPO"
  [graphed_nonan]="agent.check_for_nan=false agent.algorithm.class_name=tailwarp.ppo_graphed:GraphedPPO"
  [gauss]="agent.actor.distribution_cfg.class_name=tailwarp.distributions:SyncFreeGaussian"
  [fast]="agent=ppo_fast" [fast_nofriction]="agent=ppo_fast $nofric"
)
# JOBS: which of them, in order (default: the three options that matter between two baselines; on the CPU cg
# and caps10 gained nothing). Every name is checked before the first job runs.
jobs=${JOBS:-base pyramidal nofriction pyramidal_nofriction base_again}
for name in $jobs; do
  [ -n "${opts[$name]+x}" ] || { echo "[bench_physics_options] error: unknown job '$name' (known: ${!opts[*]})" >&2; exit 2; }
done
for name in $jobs; do job "$name" ${opts[$name]}; done
# the table: this call's jobs in the order run (not older files left in OUT); a failed job has no JSON
python - "$out" "$robot" "$n" $jobs <<'PY'
import json, sys
from pathlib import Path
out, robot, n, names = Path(sys.argv[1]), sys.argv[2], sys.argv[3], sys.argv[4:]
print(f"{'option':22s} {'physics/s':>10s} {'env/s':>9s} {'physics in step ms':>19s} {'step ms':>8s} "
      f"{'train/s':>9s} {'collect s':>9s} {'learn s':>8s} {'GPU busy':>8s}")
for name in names:
    f = out / f"physics-{robot}-{n}-{name}.json"
    if not f.is_file():
        print(f"{name:22s} failed (see {f.with_suffix('.log')})")
        continue
    d = json.loads(f.read_text())
    print(f"{name:22s} {d['physics_steps_per_s']:10.0f} {d['env_steps_per_s']:9.0f} "
          f"{d['step_breakdown_ms']['physics']:19.2f} {d['env_step_ms']:8.2f}", end="")
    split = d.get("train_iteration_s") or {}
    busy = (d.get("profile") or {}).get("gpu_idle_fraction")
    print((f" {d['train_steps_per_s']:9.0f} {split.get('collect_s', float('nan')):9.3f} {split.get('learn_s', float('nan')):8.3f}"
           + (f" {100 * (1 - busy):7.0f}%" if busy is not None else "")) if d.get("train_steps_per_s") else "")
PY
