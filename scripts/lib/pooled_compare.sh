# Sourced by scripts/judge_balance_round.sh, scripts/shipped_comparisons.sh and scripts/fall_rule_comparisons.sh.
# pooled_compare "SEEDS" A B: the compare_balance_grids.py command that pools A against B over every seed of SEEDS,
# one --also pair a seed. In A and B "@" stands for the seed and "%" for make zoo-eval's folder suffix of that seed
# ("" for seed 0, "_seed<k>" otherwise): runs/zoo/compare/balance_walking%/none -> balance_walking/none, balance_walking_seed1/none.
pooled_compare() {
  local seeds=$1 a=$2 b=$3 args="" s x y suffix
  for s in $seeds; do
    suffix=""; [ "$s" = 0 ] || suffix="_seed$s"
    x=${a//@/$s}; x=${x//"%"/$suffix}
    y=${b//@/$s}; y=${y//"%"/$suffix}
    if [ -z "$args" ]; then args="$x $y"; else args="$args --also $x $y"; fi
  done
  echo "${PY:-.venv/bin/python} scripts/compare_balance_grids.py $args"
}
# run_sections HEADER_LINE...: the caller's array `sections` of "TITLE|COMMAND". With DRY_RUN set, print each COMMAND
# only; else print the header lines, then each TITLE as a "###" heading followed by its COMMAND's output. Returns 1 if
# any COMMAND failed (every one still runs).
run_sections() {
  local x line status=0
  if [ -n "${DRY_RUN:-}" ]; then
    for x in "${sections[@]}"; do echo "${x#*|}"; done
    return 0
  fi
  for line in "$@"; do echo "$line"; done
  for x in "${sections[@]}"; do
    echo
    echo "### ${x%%|*}"
    echo
    bash -c "${x#*|}" || status=1
  done
  return "$status"
}
