#!/usr/bin/env bash
# The next walking-balance round (docs/training.md, Plan): the shipped walking balance policies trained on
# with experiment=balance_sharp_walk (r_v's kernel exp(-4 (dV)^2), ours), curriculum carried over, no gate.
# Tracked, so that it survives a new checkout (sessions 26-27 kept their rounds in git-ignored .gpu_s*/
# folders, lost with the checkout): its starts are the shipped policies runs/zoo/balance-{none,widowx,widowx-locked}.
# Session 30 ran it once from session 22's walkers and shipped its seed-0 runs; run again, it trains on from those.
# runs/zoo and docs/ do not fit a command's 64 MiB beside .devkit/b, so copy the three starts to a git-ignored
# folder and move those two aside before the calls (docs/training.md, Plan):
#   rm -rf .gpu_starts && mkdir -p .gpu_starts && cp -r runs/zoo/balance-{none,widowx,widowx-locked} .gpu_starts/
# On the GPU machine, after `. .devkit/b/env.sh` (carry [".devkit/b", ".gpu_starts"]):
#   ZOO=.gpu_starts BUDGET=420 STARTUP=110 bash scripts/gpu/rounds/balance_sharp.sh   # first round, fresh machine
#   ZOO=.gpu_starts BUDGET=420 STARTUP=50 bash scripts/gpu/rounds/balance_sharp.sh    # later rounds resume the folders
# Seed 1 starts from seed 0's shipped policy (seed 1's were never shipped): a second draw of the training's
# noise from the same start. Since session 32 the locked arm has a seed-1 run too (six runs; issue 7 asks for more
# than one seed of the locked-arm controls). Run roots runs_balsharp (seed 0) and runs_balsharp_b (seed 1), git-ignored.
# ZOO: the folder of starts (default runs/zoo; any made by scripts/make_zoo.py --zoo DIR); NUM_ENVS as train_round.sh.
# CANDIDATES=runs/candidates/NAME instead: each seed trains on from its own run of an earlier round (scripts/keep_round.py's
# balance-<robot>-seed<k> folders), seed 1 from seed 1's. It travels with the working tree (~10 MB; no .gpu_starts needed).
# CANDIDATES_none / CANDIDATES_widowx / CANDIDATES_widowx_locked: that robot's round folder instead (e.g. session 36:
# the bare runs of session 35 stand still at 2.5-3 m/s, so the bare seeds may start from session 34's round while the arm
# runs go on from session 35's; `git checkout 5dcd224 -- runs/candidates/s34-balance` brings that folder back).
# SEEDS: the training seeds to run (default "0 1"); SEEDS=0 runs the three seed-0 jobs alone, each with twice the GPU share
# of a six-run round (for a short call; seed 0's runs are the ones shipped).
# EXTRA: more overrides for every job, comma-separated (e.g. EXTRA=agent=ppo_fast: rsl_rl's update as one CUDA
# graph and no host reads, the same numbers, 1.48x one run's training on an H200 in session 32).
# When the call returns, keep its policies in git before anything else (session 32 lost its six runs with the checkout):
#   python scripts/keep_round.py FILES_AT --round s<N>-balance --commit SHA --note "..." && git add runs/candidates/s<N>-balance
set -eu
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
Z=${ZOO:-runs/zoo}
B="experiment=balance_sharp_walk,spread_episode_starts=true,env_compile=true,init_curriculum=checkpoint${EXTRA:+,$EXTRA}"
cands_var() {  # cands_var ROBOT: the variable naming its round folder, CANDIDATES_<robot> if set, else CANDIDATES
  local v="CANDIDATES_${1//-/_}"
  if [ -n "${!v:-}" ]; then echo "$v"; else echo CANDIDATES; fi
}
start() {  # start ROBOT SEED: the policy a job trains on from
  local v c
  v=$(cands_var "$1")
  c=${!v:-}
  if [ -n "$c" ]; then echo "$c/balance-$1-seed$2"; else echo "$Z/balance-$1"; fi
}
SEEDS=${SEEDS:-0 1}  # the training seeds to run, each robot's: SEEDS=0 runs the three seed-0 jobs alone (twice each one's share of the GPU)
for k in $SEEDS; do
  case "$k" in 0|1) ;; *) echo "[balance_sharp] error: SEEDS takes 0 and/or 1 (seed 0 in runs_balsharp, seed 1 in runs_balsharp_b), got '$k'" >&2; exit 2;; esac
done
for r in none widowx widowx-locked; do
  v=$(cands_var "$r")
  if [ -n "${!v:-}" ]; then what="candidate ($v=${!v})"; else what="shipped policy (ZOO=$Z)"; fi
  for k in $SEEDS; do
    s=$(start "$r" "$k")
    [ -f "$s/manifest.json" ] || { echo "[balance_sharp] error: no start $s: its $what has no manifest.json; run from the project root or set ZOO= (or CANDIDATES=)" >&2; exit 2; }
  done
done
jobs=()
for k in $SEEDS; do
  root=runs_balsharp; [ "$k" = 1 ] && root=runs_balsharp_b
  jobs+=("balance:none:1:3000:$B,run_root=$root,seed=$k,init_from=$(start none "$k")"
         "balance:widowx:1:3000:$B,run_root=$root,seed=$k,init_from=$(start widowx "$k")"
         "balance:widowx:1:3000:$B,run_root=$root,seed=$k,robot.arm_locked=true,init_from=$(start widowx-locked "$k")")
done
NUM_ENVS=${NUM_ENVS:-4096} exec bash "$here/../train_round.sh" "${jobs[@]}"
