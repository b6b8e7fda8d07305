#!/usr/bin/env bash
# Judge a walking-balance round's candidates as sessions 30-31 judged theirs (docs/training.md, Plan), on the CPU.
#   bash scripts/judge_balance_round.sh runs/candidates/NAME [OUT]      (OUT default: runs/.judge/NAME, git-ignored)
# NAME's balance-* folders are scripts/keep_round.py's (e.g. balance-widowx-locked-seed1). For each:
#   1. `mode=eval task=balance` (the 337-push grid at 1 m/s) under each seed of SEEDS (default "0 1 2": three draws
#      of start-state noise; session 29: one draw moved a policy's survival by up to 3.3 points): OUT/seed<S>/<candidate>;
#   2. scripts/balance_walk_profile.py, the walk at 0.5-3 m/s without a push: OUT/walk_profile.{json,png};
#   3. scripts/compare_balance_grids.py, push by push and pooled over the seeds: each candidate against the shipped
#      policy of its robot (ZOO's make zoo-eval outputs: compare/balance_walking{,_seed1,_seed2}/<robot>; the round's
#      start), and between robots of one training seed (widowx against none, widowx-locked against widowx and none):
#      OUT/compare.txt.
# Logs: OUT/logs/. JOBS (default 2) evaluations side by side: ~25 min a seed for six candidates on 2 cores.
# DRY_RUN=1 prints the commands only. ZOO (default runs/zoo), PY (default .venv/bin/python).
# FALL_RULE=trunk: judge under the trunk rule instead (session 38: only the trunk on the floor ends a push;
# task.terminations.body_contact.fn=trunk_ground_contact), against make zoo-eval's balance_walking_trunk_fall* folders;
# OUT defaults to runs/.judge/NAME-trunk_fall. Default FALL_RULE=task, the task's own rule.
# WALK_PROFILE=0 skips step 2 (the walk has no pushes, so it does not depend on the fall rule: judging a round under both
# rules, run it once).
set -u
dir=${1:?usage: bash scripts/judge_balance_round.sh runs/candidates/NAME [OUT]}
dir=${dir%/}
case ${FALL_RULE:-task} in
  task) rule_args=""; walking=balance_walking; tag="" ;;
  trunk) rule_args=" task.terminations.body_contact.fn=trunk_ground_contact"; walking=balance_walking_trunk_fall; tag=-trunk_fall ;;
  *) echo "[judge] error: FALL_RULE=${FALL_RULE} is not one of task, trunk" >&2; exit 2 ;;
esac
out=${2:-runs/.judge/$(basename "$dir")$tag}
PY=${PY:-.venv/bin/python}
JOBS=${JOBS:-2}
SEEDS=${SEEDS:-0 1 2}
Z=${ZOO:-runs/zoo}
cands=()
for c in "$dir"/balance-*/; do
  [ -f "$c/policy.pt" ] && cands+=("${c%/}")
done
[ "${#cands[@]}" -gt 0 ] || { echo "[judge] error: no balance-*/policy.pt in $dir (make them with scripts/keep_round.py)" >&2; exit 2; }
shipped() {  # the shipped evaluation of a robot under seed $2: make zoo-eval's folder
  local d=$Z/compare/$walking
  [ "$2" = 0 ] || d=${d}_seed$2
  echo "$d/$1"
}
robot_of() {  # balance-widowx-locked-seed1 -> widowx-locked
  local n=${1#balance-}
  echo "${n%-seed*}"
}
for c in "${cands[@]}"; do
  for s in $SEEDS; do
    [ -f "$(shipped "$(robot_of "$(basename "$c")")" "$s")/metrics.json" ] || {
      echo "[judge] error: no shipped evaluation $(shipped "$(robot_of "$(basename "$c")")" "$s")/metrics.json to compare $c with (run make zoo-eval, or set ZOO=)" >&2; exit 2; }
  done
done

evals=()
for s in $SEEDS; do
  for c in "${cands[@]}"; do
    evals+=("$PY -m tailwarp mode=eval device=cpu task=balance checkpoint=$c seed=$s$rule_args out=$out/seed$s/$(basename "$c")")
  done
done
labels=()
for c in "${cands[@]}"; do labels+=("$(basename "$c")"); done
profile="$PY scripts/balance_walk_profile.py ${cands[*]} --labels ${labels[*]} --speeds 0.5 1 1.5 2 2.5 3 --out $out/walk_profile.json --plot $out/walk_profile.png"

. "$(dirname "${BASH_SOURCE[0]}")/lib/pooled_compare.sh"
pair() { pooled_compare "$SEEDS" "$1" "$2"; }  # pair A B: over every seed ("@" the seed, "%" the zoo-eval suffix)
compares=()
for c in "${cands[@]}"; do
  n=$(basename "$c")
  r=$(robot_of "$n")
  compares+=("$n against the shipped $r|$(pair "$out/seed@/$n" "$Z/compare/$walking%/$r")")
done
for c in "${cands[@]}"; do
  n=$(basename "$c")
  k=${n##*-seed}
  for pr in "widowx none" "widowx-locked widowx" "widowx-locked none"; do
    set -- $pr
    [ "$(robot_of "$n")" = "$1" ] && [ -f "$dir/balance-$2-seed$k/policy.pt" ] &&
      compares+=("$n against balance-$2-seed$k|$(pair "$out/seed@/$n" "$out/seed@/balance-$2-seed$k")")
  done
done
[ "${WALK_PROFILE:-1}" = 0 ] && profile=""
if [ -n "${DRY_RUN:-}" ]; then
  printf '%s\n' "${evals[@]}" ${profile:+"$profile"}
  for x in "${compares[@]}"; do echo "${x#*|}"; done
  exit 0
fi
. "$(dirname "${BASH_SOURCE[0]}")/lib/run_jobs.sh"
mkdir -p "$out"
status=0
run_jobs judge "$out/logs" "$JOBS" "${evals[@]}" || status=1
if [ -n "$profile" ]; then
  echo "[judge] the walk profile"
  bash -c "$profile" > "$out/logs/walk_profile.log" 2>&1 || { status=1; echo "[judge] the walk profile failed; see $out/logs/walk_profile.log"; }
fi
if [ "$status" -eq 0 ]; then
  : > "$out/compare.txt"
  for x in "${compares[@]}"; do
    { echo "== ${x%%|*}"; bash -c "${x#*|}"; echo; } >> "$out/compare.txt" 2>&1 || status=1
  done
  [ -z "$profile" ] || tail -n 4 "$out/logs/walk_profile.log"
  echo "[judge] done: $out/compare.txt${profile:+, $out/walk_profile.png}, $out/seed*/"
fi
exit "$status"
