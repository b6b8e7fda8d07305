#!/usr/bin/env bash
# The walking grid under the trunk fall rule against the task's own, push by push (session 38,
# docs/results/balance-fall-rule-session38/), on the CPU in seconds from make zoo-eval's outputs:
#   bash scripts/fall_rule_comparisons.sh [COMPARE] > comparisons.md      (COMPARE: default runs/zoo/compare)
# Reads COMPARE/balance_walking{,_seed1,_seed2}/<robot> (the task's rule: anything but a foot on the floor is a fall)
# and COMPARE/balance_walking_trunk_fall{,_seed1,_seed2}/<robot> (only the trunk box on the floor, or a tilt past
# 75 deg; scripts/eval_zoo.sh). Written, pooled over the three draws (1011 pushes a policy): each robot under the task's
# rule (A) against the trunk rule (B): the pushes lost only to a thigh, shank or arm on the floor; then the robots
# against each other under the trunk rule. scripts/compare_balance_grids.py does each test (McNemar exact p).
# DRY_RUN=1 prints the commands only. PY as elsewhere.
set -u
c=${1:-runs/zoo/compare}
c=${c%/}
PY=${PY:-.venv/bin/python}
label() { case $1 in none) echo bare ;; widowx) echo WidowX ;; widowx-locked) echo "locked arm" ;; esac; }
. "$(dirname "${BASH_SOURCE[0]}")/lib/pooled_compare.sh"
sections=()
for r in none widowx widowx-locked; do
  sections+=("$(label "$r"): the task's fall rule (A) against the trunk rule (B), three draws|$(pooled_compare "0 1 2" "$c/balance_walking%/$r" "$c/balance_walking_trunk_fall%/$r")")
done
for pr in "none widowx" "widowx widowx-locked" "none widowx-locked"; do
  set -- $pr
  sections+=("the trunk rule: $(label "$1") (A) against $(label "$2") (B), three draws|$(pooled_compare "0 1 2" "$c/balance_walking_trunk_fall%/$1" "$c/balance_walking_trunk_fall%/$2")")
done
run_sections "# The walking grid (1 m/s, 0.1 s pulses) under the task's fall rule and the trunk rule, push by push (McNemar exact p; pooled over draws 0-2)" "" \
  "A is the first named, B the second. Folders: \`$c\`. Written by \`bash scripts/fall_rule_comparisons.sh $c\`."
