#!/usr/bin/env bash
# One round of GPU training: several runs side by side on one GPU, each resumed if its folder exists.
# On the GPU machine, after `. .devkit/b/env.sh`:
#   BUDGET=480 NUM_ENVS=4096 bash scripts/gpu/train_round.sh task:robot:stage:iterations[:override,override] ...
# (a list or dict value keeps its commas: turn:widowx:2:3000:agent.actor.distribution_cfg.std_range=[1e-6,1.0],env_compile=true,
#  'curriculum.gate={term:lin_vel,min_step_mean:0.8}'; quote a job holding {...}, or bash splits it)
# Every run stops at its max_iterations or after BUDGET seconds of training (time_budget_s: a clean stop
# at an iteration boundary, checkpoint saved, run marked "paused"), and is resumed in place by the next
# round; `timeout` (BUDGET + STARTUP s, default 90; allow ~150 on a fresh machine where the runs compile
# the kernels together) is only a backstop. Logs go to $OUT/logs.tgz, runs to
# $OUT/run-*.tgz. Measured on an H200 (README Results): runs side by side share the GPU's throughput
# (7 runs x 31 k = one run's 216 k env steps/s at 4096 worlds), so prefer one run with more worlds.
set -u
BUDGET=${BUDGET:-480}; NUM_ENVS=${NUM_ENVS:-4096}; RUN_ROOT=${RUN_ROOT:-runs}; STARTUP=${STARTUP:-90}
# Two jobs for one run folder would train it twice at once. It is also what an unquoted dict value does:
# bash's brace expansion turns 'turn:none:2:9:c.g={a:1,b:2}' into two jobs, '...c.g=a:1' and '...c.g=b:2'
# (session 5 lost both turn runs of a round to it). Quote every job that holds {...}.
seen=" "
for job in "$@"; do
  IFS=: read -r task robot stage _ <<< "$job"
  key="$task/$robot/stage$stage"
  case "$seen" in *" $key "*)
    echo "[round] error: two jobs for $key. Quote a job holding {...}: bash's brace expansion splits it into one job per item." >&2
    exit 2;;
  esac
  seen="$seen$key "
done
mkdir -p "$OUT/logs"
# UNPACK=DIR: first unpack DIR/run-*.tgz (what an earlier round packed) into RUN_ROOT, to resume on a fresh
# machine. Carry DIR with `.devkit/b/env.sh` alone once the kit is installed (docs/training.md).
if [ -n "${UNPACK:-}" ]; then
  for f in "$UNPACK"/run-*.tgz; do [ -e "$f" ] || continue; tar xzf "$f" -C "$RUN_ROOT" && echo "[round] unpacked $f"; done
fi
pids=()
for job in "$@"; do
  IFS=: read -r task robot stage iters extra <<< "$job"
  dir="$RUN_ROOT/$task/$robot/stage$stage"
  resume=false; ls "$dir"/*/manifest.json >/dev/null 2>&1 && resume=true
  log="$OUT/logs/$task-$robot-s$stage.log"
  echo "[round] $task/$robot/stage$stage iterations=$iters resume=$resume extra=${extra:-}"
  # overrides are comma-separated; commas inside [...] or {...} belong to a list or dict value (std_range=[1e-6,1.0])
  extra_args=()
  [ -n "${extra:-}" ] && mapfile -t extra_args < <(python -c 'import re, sys
for a in re.split(r",(?![^\[\]{}]*[\]}])", sys.argv[1]):
    if a: print(a)' "$extra")
  timeout -s INT "$((BUDGET + STARTUP))" python -m tailwarp task="$task" robot="$robot" stage="$stage" device=cuda \
    num_envs="$NUM_ENVS" max_iterations="$iters" run_root="$RUN_ROOT" resume=$resume \
    time_budget_s="$BUDGET" agent.save_interval=25 "${extra_args[@]}" > "$log" 2>&1 &
  pids+=($!)
done
for p in "${pids[@]}"; do wait "$p"; echo "[round] pid $p exit $?"; done
for f in "$OUT"/logs/*.log; do echo "== $f"; tail -n 4 "$f"; done
python scripts/gpu/pack_runs.py "$RUN_ROOT" "$OUT"
tar czf "$OUT/logs.tgz" -C "$OUT" logs && rm -rf "$OUT/logs"
