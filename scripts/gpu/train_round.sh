#!/usr/bin/env bash
# One round of GPU training: several runs side by side on one GPU, each resumed if its folder exists.
# On the GPU machine, after `. .devkit/b/env.sh`:
#   BUDGET=480 NUM_ENVS=4096 bash scripts/gpu/train_round.sh task:robot:stage:iterations[:override,override] ...
# (a list or dict value keeps its commas: turn:widowx:2:3000:agent.actor.distribution_cfg.std_range=[1e-6,1.0],env_compile=true,
#  'curriculum.gate={term:lin_vel,min_step_mean:0.8}'; quote a job holding {...}, or bash splits it)
# A job's own `run_root=NAME` (a plain folder name runs_<something>, no /) puts its run in NAME next to RUN_ROOT, so that two
# variants of one task/robot/stage can train side by side (aerial:viperx:1:3000:run_root=runs_armclear,...);
# its pack comes back as run-<task>-<robot>-stage<k>--NAME.tgz and UNPACK puts it back there.
# Every run stops at its max_iterations or after BUDGET seconds of training (time_budget_s: a clean stop
# at an iteration boundary, checkpoint saved, run marked "paused"), and is resumed in place by the next
# round; `timeout` (BUDGET + STARTUP s, default 90; allow ~200 on a fresh machine where the runs compile
# the kernels together) is only a backstop: its SIGINT pauses a run at the end of its iteration like the
# budget (tailwarp/stop_signals.py), and a run still going 30 s later is killed. Logs go to $OUT/logs.tgz, runs to
# $OUT/run-*.tgz. Measured on an H200 (README Results): runs side by side share the GPU's throughput
# (7 runs x 31 k = one run's 216 k env steps/s at 4096 worlds), so prefer one run with more worlds.
set -u
BUDGET=${BUDGET:-480}; NUM_ENVS=${NUM_ENVS:-4096}; RUN_ROOT=${RUN_ROOT:-runs}; STARTUP=${STARTUP:-90}; MARGIN=${MARGIN:-40}
# Each run also pauses at DEADLINE (time_deadline_unix), MARGIN s before the backstop: a run whose start
# took longer than STARTUP (session 13: five WidowX runs of eight began training 90 s after the bare
# robot's, all compiling at once on a fresh machine) still pauses cleanly instead of being killed.
DEADLINE=$(( $(date +%s) + BUDGET + STARTUP - MARGIN ))
# Two jobs for one run folder would train it twice at once. It is also what an unquoted dict value does:
# bash's brace expansion turns 'turn:none:2:9:c.g={a:1,b:2}' into two jobs, '...c.g=a:1' and '...c.g=b:2'
# (session 5 lost both turn runs of a round to it). Quote every job that holds {...}. Two seeds of one
# task/robot/stage need two run roots (session 26: seed=1 jobs with run_root=runs_<name>_b).
job_root() {  # the run root of a job: RUN_ROOT, or NAME next to it for a job holding run_root=NAME
  local name
  name=$(grep -oE '(^|[,:])run_root=[^,]*' <<< "$1" | tail -n 1 | sed -E 's/^[,:]?run_root=//')
  if [ -z "$name" ]; then echo "$RUN_ROOT"; return; fi
  case "$name" in */*) echo "[round] error: a job's run_root must be a plain folder name, got $name" >&2; return 1;; esac
  # The device keeps the git-ignored folders of its copy between calls and deletes what this checkout
  # lacks and does not ignore: a run root outside .gitignore's /runs_*/ is gone by the next round, whose
  # jobs then start afresh (session 9 lost a round of three resumes to it).
  case "$name" in runs_?*) ;; *) echo "[round] error: a job's run_root must be named runs_<something> (git-ignored, so the device keeps it between calls), got $name" >&2; return 1;; esac
  echo "$(dirname "$RUN_ROOT")/$name"
}
job_robot() {  # the robot part of a job's run folder: ROBOT, or ROBOT-locked for robot.arm_locked=true
  # (tailwarp.config.robot_label), so that a locked-arm job resumes its own folder and not the arm's one
  local robot=$2 locked
  locked=$(grep -oE '(^|[,:])robot\.arm_locked=[^,]*' <<< "$1" | tail -n 1 | sed -E 's/^[,:]?robot\.arm_locked=//')
  case "${locked,,}" in true|1|yes|on) echo "$robot-locked";; *) echo "$robot";; esac
}
seen=" "
roots=()
for job in "$@"; do
  IFS=: read -r task robot stage _ <<< "$job"
  root=$(job_root "$job") || exit 2
  robot=$(job_robot "$job" "$robot")
  key="$root:$task/$robot/stage$stage"
  case "$seen" in *" $key "*)
    echo "[round] error: two jobs for $task/$robot/stage$stage in $root. A round resumes one run folder per task/robot/stage and run root: give a second seed or variant its own run_root=runs_<name>. Quote a job holding {...}: bash's brace expansion splits it into one job per item." >&2
    exit 2;;
  esac
  seen="$seen$key "
  case " ${roots[*]:-} " in *" $root "*) ;; *) roots+=("$root");; esac
done
mkdir -p "$OUT/logs"
# UNPACK=DIR: first unpack DIR/run-*.tgz (what an earlier round packed) into RUN_ROOT, to resume on a fresh
# machine. Carry DIR with `.devkit/b/env.sh` alone once the kit is installed (docs/training.md).
if [ -n "${UNPACK:-}" ]; then
  bundled=$(mktemp -d)  # packs bundled three to a tar by an earlier round (below)
  for t in "$UNPACK"/packs_*.tar; do [ -e "$t" ] && tar xf "$t" -C "$bundled"; done
  for f in "$UNPACK"/run-*.tgz "$bundled"/run-*.tgz; do
    [ -e "$f" ] || continue
    dest="$RUN_ROOT"
    case "$f" in *--*.tgz) tag=${f##*--}; dest="$(dirname "$RUN_ROOT")/${tag%.tgz}";; esac
    mkdir -p "$dest" && tar xzf "$f" -C "$dest" && echo "[round] unpacked $f into $dest"
  done
fi
pids=()
for job in "$@"; do
  IFS=: read -r task robot stage iters extra <<< "$job"
  root=$(job_root "$job")
  label=$(job_robot "$job" "$robot")
  dir="$root/$task/$label/stage$stage"
  resume=false; ls "$dir"/*/manifest.json >/dev/null 2>&1 && resume=true
  tag=""; [ "$root" != "$RUN_ROOT" ] && tag="--$(basename "$root")"
  log="$OUT/logs/$task-$label-s$stage$tag.log"
  echo "[round] $task/$label/stage$stage$tag iterations=$iters resume=$resume extra=${extra:-}"
  # overrides are comma-separated; commas inside [...] or {...} belong to a list or dict value (std_range=[1e-6,1.0])
  extra_args=()
  # A resumed job drops its init_from= (the run continues with its own weights; tailwarp refuses both
  # together), so that every round can send the same job list.
  [ -n "${extra:-}" ] && mapfile -t extra_args < <(python -c 'import re, sys
for a in re.split(r",(?![^\[\]{}]*[\]}])", sys.argv[1]):
    if sys.argv[2] == "true" and a.startswith("init_from="):
        print(f"[round] resuming: {a} dropped", file=sys.stderr); continue
    if a and not a.startswith("run_root="): print(a)' "$extra" "$resume")
  timeout -s INT -k 30 "$((BUDGET + STARTUP))" python -m tailwarp task="$task" robot="$robot" stage="$stage" device=cuda \
    num_envs="$NUM_ENVS" max_iterations="$iters" run_root="$root" resume=$resume \
    time_budget_s="$BUDGET" time_deadline_unix="$DEADLINE" agent.save_interval=25 "${extra_args[@]}" > "$log" 2>&1 &
  pids+=($!)
done
for p in "${pids[@]}"; do wait "$p"; echo "[round] pid $p exit $?"; done
for f in "$OUT"/logs/*.log; do echo "== $f"; tail -n 4 "$f"; done
# every run folder under RUN_ROOT (the unpacked ones too), then those of the jobs' own run roots, tagged
# With at most 7 run folders each pack also brings the run's other checkpoints as policies (~1.6 MB each,
# up to 15 MB a pack: pack_runs.py --policies); with more, packs are bundled three to a tar and must stay small.
nruns=$(find "$RUN_ROOT" "${roots[@]}" -path '*/stage*/*/manifest.json' 2>/dev/null | sort -u | wc -l)
policies=(); [ "$nruns" -le 7 ] && policies=(--policies)
# $OUT brings back 64 MiB together: the policies fill each pack up to an equal share of 60 MB, at most 15
# (session 19: six packs of ~13 MB were 76 MB, and one was left behind)
export MAX_MB=${MAX_MB:-$(python -c "import sys; print(round(min(15.0, 60.0 / max(1, int(sys.argv[1]))), 1))" "$nruns")}
echo "[round] packing $nruns run folders, each pack up to $MAX_MB MB"
python scripts/gpu/pack_runs.py "$RUN_ROOT" "$OUT" "${policies[@]}"
for root in "${roots[@]}"; do
  [ "$root" = "$RUN_ROOT" ] || python scripts/gpu/pack_runs.py "$root" "$OUT" --tag "$(basename "$root")" "${policies[@]}"
done
tar czf "$OUT/logs.tgz" -C "$OUT" logs && rm -rf "$OUT/logs"
# $OUT brings back at most 8 files of 16 MiB each (a pack is ~5 MB): with more than 7 packs, bundle them
# three to a tar, packs_<k>.tar (session 13's first round of eight runs lost one pack to the count)
packs=()
for f in "$OUT"/run-*.tgz; do [ -e "$f" ] && packs+=("$(basename "$f")"); done
if [ "${#packs[@]}" -gt 7 ]; then
  for ((k = 0; k * 3 < ${#packs[@]}; k++)); do
    group=("${packs[@]:k*3:3}")
    tar cf "$OUT/packs_$k.tar" -C "$OUT" "${group[@]}" && (cd "$OUT" && rm "${group[@]}")
    echo "[round] bundled ${group[*]} into packs_$k.tar"
  done
fi
