# Sourced by scripts/eval_zoo.sh and scripts/judge_balance_round.sh.
# run_jobs TAG LOGS JOBS CMD...: run each command (a string, with `bash -c`), JOBS at a time; each one's output
# goes to LOGS/<the command's out= path, / as _>.log. Returns 1 if any command failed, after all have ended.
run_jobs() {
  local tag=$1 logs=$2 jobs=$3
  shift 3
  mkdir -p "$logs"
  local status=0 running=0 cmd out log
  for cmd in "$@"; do
    out=${cmd##*out=}
    log="$logs/$(echo "$out" | tr '/' '_').log"
    echo "[$tag] $out"
    bash -c "$cmd" > "$log" 2>&1 &
    running=$((running + 1))
    if [ "$running" -ge "$jobs" ]; then
      wait -n || { status=1; echo "[$tag] a job failed; see $logs"; }
      running=$((running - 1))
    fi
  done
  while [ "$running" -gt 0 ]; do
    wait -n || { status=1; echo "[$tag] a job failed; see $logs"; }
    running=$((running - 1))
  done
  return "$status"
}
