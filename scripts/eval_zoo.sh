#!/usr/bin/env bash
# Every evaluation behind README "Results", from the shipped policies in runs/zoo/, on the CPU:
# each policy's runs/zoo/<task>-<robot>/eval/, the comparisons in runs/zoo/compare/, and the summary
# figure docs/figures/results-vs-paper.png (scripts/plot_results.py).
#   bash scripts/eval_zoo.sh            (make zoo-eval; 34 minutes on 2 cores in session 22, two thirds of it
#                                       beside a CI run)
#   DRY_RUN=1 bash scripts/eval_zoo.sh  prints the commands only
#   ZOO=/tmp/zoo_new FIGURE=/tmp/zoo_new/results.png bash scripts/eval_zoo.sh  evaluates candidates
#   before they replace runs/zoo (FIGURE defaults to docs/figures/results-vs-paper.png)
# JOBS (default 2) evaluations run side by side; each writes its own folder. Logs: $LOGS (default
# runs/.eval-logs, ignored by git), one file per evaluation. PY: the python (default .venv/bin/python).
set -u
PY=${PY:-.venv/bin/python}
JOBS=${JOBS:-2}
LOGS=${LOGS:-runs/.eval-logs}
Z=${ZOO:-runs/zoo}
FIGURE=${FIGURE:-docs/figures/results-vs-paper.png}
C=$Z/compare
E="$PY -m tailwarp mode=eval device=cpu"
T2="[2.5,3.0]"
commands=(
  "$E task=aerial checkpoint=[$Z/aerial-none,$Z/aerial-widowx,$Z/aerial-viperx] out=$C/aerial"
  # the paper's 12 drops under two more draws of the start-state noise (seed 1, 2; session 29): is a landing a draw's luck?
  "$E task=aerial checkpoint=[$Z/aerial-none,$Z/aerial-widowx,$Z/aerial-viperx] seed=1 out=$C/aerial_seed1"
  "$E task=aerial checkpoint=[$Z/aerial-none,$Z/aerial-widowx,$Z/aerial-viperx] seed=2 out=$C/aerial_seed2"
  # eased drops (lower, less tilted: what the drop_scale curriculum trains up to), to see landings below the paper's grid
  "$E task=aerial checkpoint=[$Z/aerial-none,$Z/aerial-widowx,$Z/aerial-viperx] +eval.aerial.heights_m=[1.0,1.25,1.5] +eval.aerial.angles_deg=[45,60,75,90] out=$C/aerial_eased"
  # the paper's ranges on a finer grid (7 heights x 5 angles, 1.5-2.25 m x 90-120 deg): is a landing rate a grid's luck?
  "$E task=aerial checkpoint=[$Z/aerial-none,$Z/aerial-widowx,$Z/aerial-viperx] +eval.aerial.heights_m=[1.5,1.625,1.75,1.875,2.0,2.125,2.25] +eval.aerial.angles_deg=[90,97.5,105,112.5,120] out=$C/aerial_dense"
  "$E task=balance checkpoint=[$Z/balance-none-standing,$Z/balance-widowx-standing,$Z/balance-widowx-locked-standing] out=$C/balance"
  # the standing policies under two more draws of the start-state noise (seed 1, 2; session 29), pooled with
  # `scripts/compare_balance_grids.py ... --also`
  "$E task=balance checkpoint=[$Z/balance-none-standing,$Z/balance-widowx-standing,$Z/balance-widowx-locked-standing] seed=1 out=$C/balance_seed1"
  "$E task=balance checkpoint=[$Z/balance-none-standing,$Z/balance-widowx-standing,$Z/balance-widowx-locked-standing] seed=2 out=$C/balance_seed2"
  # walking at 2 m/s instead of 1: the locked-arm policy falls while walking at 1 m/s (9.2 % of the grid), at 0.5 / 2 / 3 m/s never
  "$E task=balance checkpoint=[$Z/balance-none-standing,$Z/balance-widowx-standing,$Z/balance-widowx-locked-standing] +eval.balance.speed_mps=2.0 out=$C/balance_2mps"
  "$E task=balance checkpoint=[$Z/balance-none-standing,$Z/balance-widowx-standing] +eval.actions=sample out=$C/balance_sample"
  # each push's time drawn over 0.4 s (the same draws for every policy): at a fixed time all pushes meet one gait phase
  "$E task=balance checkpoint=[$Z/balance-none-standing,$Z/balance-widowx-standing,$Z/balance-widowx-locked-standing] +eval.balance.impulse_spread_s=0.4 out=$C/balance_spread"
  # the default balance policies walk through the pushes (session 22: trained on the GPU from the walking turn policies);
  # the -standing ones above (sessions 10-14) stand still when commanded to walk, and survive more pushes
  "$E task=balance checkpoint=[$Z/balance-none,$Z/balance-widowx,$Z/balance-widowx-locked] out=$C/balance_walking"
  "$E task=balance checkpoint=[$Z/balance-none,$Z/balance-widowx,$Z/balance-widowx-locked] +eval.balance.impulse_spread_s=0.4 out=$C/balance_walking_spread"
  # the same grid under two more draws of the start-state noise (seed 1, 2): pooled with balance_walking by
  # `scripts/compare_balance_grids.py A B --also A1 B1 --also A2 B2`, 1011 pushes a policy (session 29)
  "$E task=balance checkpoint=[$Z/balance-none,$Z/balance-widowx,$Z/balance-widowx-locked] seed=1 out=$C/balance_walking_seed1"
  "$E task=balance checkpoint=[$Z/balance-none,$Z/balance-widowx,$Z/balance-widowx-locked] seed=2 out=$C/balance_walking_seed2"
  # longer, milder pushes (the paper gives no pulse length; ours is 0.1 s): the same impulses over 0.3 and 0.5 s
  "$E task=balance checkpoint=[$Z/balance-none,$Z/balance-widowx,$Z/balance-widowx-locked] task.events.impulse.duration_s=0.3 out=$C/balance_walking_pulse_0.3s"
  "$E task=balance checkpoint=[$Z/balance-none,$Z/balance-widowx,$Z/balance-widowx-locked] task.events.impulse.duration_s=0.5 out=$C/balance_walking_pulse_0.5s"
  # and both under two more draws of the start-state noise (session 31: over them the moving arm leads)
  "$E task=balance checkpoint=[$Z/balance-none,$Z/balance-widowx,$Z/balance-widowx-locked] task.events.impulse.duration_s=0.3 seed=1 out=$C/balance_walking_pulse_0.3s_seed1"
  "$E task=balance checkpoint=[$Z/balance-none,$Z/balance-widowx,$Z/balance-widowx-locked] task.events.impulse.duration_s=0.3 seed=2 out=$C/balance_walking_pulse_0.3s_seed2"
  "$E task=balance checkpoint=[$Z/balance-none,$Z/balance-widowx,$Z/balance-widowx-locked] task.events.impulse.duration_s=0.5 seed=1 out=$C/balance_walking_pulse_0.5s_seed1"
  "$E task=balance checkpoint=[$Z/balance-none,$Z/balance-widowx,$Z/balance-widowx-locked] task.events.impulse.duration_s=0.5 seed=2 out=$C/balance_walking_pulse_0.5s_seed2"
  # the fall rule (session 38): only the trunk on the floor or a tilt past 75 deg ends a push; a thigh, shank or
  # arm on the floor, which the task's rule (and training) counts as a fall, does not. The same three draws as above
  "$E task=balance checkpoint=[$Z/balance-none,$Z/balance-widowx,$Z/balance-widowx-locked] task.terminations.body_contact.fn=trunk_ground_contact out=$C/balance_walking_trunk_fall"
  "$E task=balance checkpoint=[$Z/balance-none,$Z/balance-widowx,$Z/balance-widowx-locked] task.terminations.body_contact.fn=trunk_ground_contact seed=1 out=$C/balance_walking_trunk_fall_seed1"
  "$E task=balance checkpoint=[$Z/balance-none,$Z/balance-widowx,$Z/balance-widowx-locked] task.terminations.body_contact.fn=trunk_ground_contact seed=2 out=$C/balance_walking_trunk_fall_seed2"
  "$E task=turn stage=2 checkpoint=[$Z/turn-none,$Z/turn-widowx] out=$C/turn"
  "$E task=turn stage=2 checkpoint=[$Z/turn-none,$Z/turn-widowx,$Z/turn-widowx-locked] +eval.turn.repeats=8 +eval.turn.speeds_mps=[2.5,3.0,3.5,4.5] out=$C/turn_repeats"
  "$E task=turn stage=2 checkpoint=[$Z/turn-none,$Z/turn-widowx] +eval.turn.repeats=8 +eval.turn.speeds_mps=$T2 +eval.turn.turn_angle_deg=45 out=$C/turn_45deg"
  "$E task=turn stage=2 checkpoint=[$Z/turn-none,$Z/turn-widowx] +eval.turn.repeats=8 +eval.turn.speeds_mps=$T2 +eval.turn.turn_angle_deg=90 out=$C/turn_90deg"
  "$E task=turn stage=2 checkpoint=[$Z/turn-none,$Z/turn-widowx,$Z/turn-widowx-locked] +eval.turn.repeats=32 +eval.turn.speeds_mps=[2.5,3.0,3.5,4.5] out=$C/turn_32"
  # the same with each world's command time spread over 0.4 s (64 turns over all gait phases; at a fixed time the 32 above are in phase)
  "$E task=turn stage=2 checkpoint=[$Z/turn-none,$Z/turn-widowx,$Z/turn-widowx-locked] +eval.turn.repeats=64 +eval.turn.speeds_mps=[3.0,4.5] +eval.turn.command_spread_s=0.4 out=$C/turn_64_spread"
  # the arm's motion or its mass? The arm held at its nominal pose, the legs the policy's (eval.hold_arm)
  "$E task=aerial checkpoint=[$Z/aerial-widowx,$Z/aerial-viperx] +eval.hold_arm=true out=$C/aerial_held_arm"
  "$E task=balance checkpoint=$Z/balance-widowx-standing +eval.hold_arm=true out=$C/balance_held_arm"
  "$E task=balance checkpoint=$Z/balance-widowx +eval.hold_arm=true out=$C/balance_walking_held_arm"
  "$E task=turn stage=2 checkpoint=$Z/turn-widowx +eval.turn.repeats=8 +eval.turn.speeds_mps=[2.5,3.0,3.5,4.5] +eval.hold_arm=true out=$C/turn_held_arm"
  # the arm frozen at the task's event instead (eval.freeze_arm: from the turn command, the push or the drop on, its
  # actions stay at those chosen just before it): its answer taken away, at a pose of the policy's own motion (session 24)
  "$E task=aerial checkpoint=[$Z/aerial-widowx,$Z/aerial-viperx] +eval.freeze_arm=true out=$C/aerial_frozen_arm"
  "$E task=balance checkpoint=$Z/balance-widowx-standing +eval.freeze_arm=true out=$C/balance_frozen_arm"
  "$E task=balance checkpoint=$Z/balance-widowx +eval.freeze_arm=true out=$C/balance_walking_frozen_arm"
  "$E task=turn stage=2 checkpoint=$Z/turn-widowx +eval.turn.repeats=64 +eval.turn.speeds_mps=[3.0,4.5] +eval.turn.command_spread_s=0.4 +eval.freeze_arm=true out=$C/turn_64_spread_frozen_arm"
)
for policy in "$Z"/*-*/; do
  name=$(basename "$policy")
  task=${name%%-*}
  stage=$("$PY" -c "import json, sys; print(json.load(open(sys.argv[1]))['stage'])" "$policy/manifest.json")
  commands+=("$E task=$task stage=$stage checkpoint=$Z/$name out=$Z/$name/eval")
done

if [ -n "${DRY_RUN:-}" ]; then
  printf '%s\n' "${commands[@]}"
  exit 0
fi
. "$(dirname "${BASH_SOURCE[0]}")/lib/run_jobs.sh"
status=0
run_jobs eval_zoo "$LOGS" "$JOBS" "${commands[@]}" || status=1
if [ "$status" -eq 0 ]; then
  "$PY" scripts/plot_results.py --compare "$C" --out "$FIGURE" || status=1  # docs/figures/results-vs-paper.png from the comparisons
  # the arm's push-out difference beyond episode noise (bootstrap interval), from the 32-episode turns
  for d in turn_32 turn_64_spread; do
    [ "$status" -eq 0 ] && { "$PY" scripts/compare_pushout.py "$C/$d" --out "$C/$d/pushout_stats.md" > /dev/null || status=1; }
    # the arm's motion against the same robot trained with its arm locked (robot.arm_locked=true)
    [ "$status" -eq 0 ] && { "$PY" scripts/compare_pushout.py "$C/$d" --a widowx-locked --b widowx --out "$C/$d/pushout_stats_locked.md" > /dev/null || status=1; }
  done
  [ "$status" -eq 0 ] && echo "[eval_zoo] done: $Z/*/eval, $C/*, $FIGURE"
fi
exit "$status"
