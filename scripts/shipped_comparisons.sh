#!/usr/bin/env bash
# A round's walkers against each other and against the shipped ones they would replace (or have replaced), push by
# push (what session 35 wrote as docs/results/balance-sharp-gpu-session34/shipped_comparisons.md, session 36 as
# docs/results/balance-sharp-gpu-session35/comparisons_seed0.md), on the CPU in seconds from make zoo-eval's outputs:
#   bash scripts/shipped_comparisons.sh NEW OLD "OLD_NAME" "NEW_NAME" > shipped_comparisons.md
# NEW: the compare folder of the walkers being shipped (e.g. a git worktree's runs/zoo/compare after its walking
#      evaluations; scripts/eval_zoo.sh's balance_walking* folders); OLD: the same folders of the walkers they replace
#      (the main checkout's runs/zoo/compare before copying back). OLD_NAME / NEW_NAME name them in the headings
#      (e.g. "session 34's" "session 35's").
# Written: for each pulse (0.1 s, the task's own; 0.3 s; 0.5 s), pooled over the three draws (seeds 0-2), the robots
# against each other within NEW (bare / WidowX, WidowX / locked arm, bare / locked arm) and each robot's NEW against its
# OLD; then NEW's spread push times (bare / WidowX, WidowX / locked; each robot against its OLD) and the WidowX
# against its arm held and frozen.
# scripts/compare_balance_grids.py does each test (McNemar exact p). DRY_RUN=1 prints the commands only. PY as elsewhere.
set -u
new=${1:?usage: bash scripts/shipped_comparisons.sh NEW_COMPARE OLD_COMPARE OLD_NAME NEW_NAME}
old=${2:?usage: bash scripts/shipped_comparisons.sh NEW_COMPARE OLD_COMPARE OLD_NAME NEW_NAME}
old_name=${3:-the old}
new_name=${4:-the new}
new=${new%/}
old=${old%/}
PY=${PY:-.venv/bin/python}
label() { case $1 in none) echo bare ;; widowx) echo WidowX ;; widowx-locked) echo "locked arm" ;; esac; }
. "$(dirname "${BASH_SOURCE[0]}")/lib/pooled_compare.sh"
three() {  # three ROOT_A BASE ROBOT_A ROOT_B ROBOT_B: A's and B's three draws (seeds 0-2), paired draw by draw
  pooled_compare "0 1 2" "$1/${2}%/$3" "$4/${2}%/$5"
}
sections=()
for pulse in 0.1 0.3 0.5; do
  if [ "$pulse" = 0.1 ]; then base=balance_walking; head="pulse 0.1s (the task's own)"; else base=balance_walking_pulse_${pulse}s; head="pulse ${pulse}s"; fi
  for pr in "none widowx" "widowx widowx-locked" "none widowx-locked"; do
    set -- $pr
    sections+=("$head: $(label "$1") (A) against $(label "$2") (B), three draws|$(three "$new" "$base" "$1" "$new" "$2")")
  done
  for r in none widowx widowx-locked; do
    sections+=("$head: $r, $old_name shipped (A) against $new_name (B), three draws|$(three "$old" "$base" "$r" "$new" "$r")")
  done
done
sp=$new/balance_walking_spread
sections+=("the 1 m/s grid, spread push times: bare (A) against WidowX (B)|$PY scripts/compare_balance_grids.py $sp/none $sp/widowx")
sections+=("the 1 m/s grid, spread push times: WidowX (A) against locked (B)|$PY scripts/compare_balance_grids.py $sp/widowx $sp/widowx-locked")
for r in none widowx widowx-locked; do
  sections+=("the 1 m/s grid, spread push times: $r, $old_name shipped (A) against $new_name (B), one draw|$PY scripts/compare_balance_grids.py $old/balance_walking_spread/$r $sp/$r")
done
sections+=("WidowX (A) against the same policy with its arm held at the nominal pose (B)|$PY scripts/compare_balance_grids.py $new/balance_walking/widowx $new/balance_walking_held_arm")
sections+=("WidowX (A) against the same policy with its arm frozen at the push (B)|$PY scripts/compare_balance_grids.py $new/balance_walking/widowx $new/balance_walking_frozen_arm")
run_sections "# $new_name walkers against each other and against $old_name, push by push (McNemar exact p; pooled over draws 0-2 where named)" "" \
  "A is the first policy named, B the second. NEW: \`$new\`; OLD ($old_name walkers): \`$old\`." \
  "Written by \`bash scripts/shipped_comparisons.sh $new $old \"$old_name\" \"$new_name\"\`."
