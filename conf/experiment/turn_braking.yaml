# @package _global_
# experiment=turn_arm_free plus an objective term on how hard the robot's centre of mass brakes its velocity
# off the ideal path in the first 0.4 s after the turn command (ours, session 19; not in the paper):
# f = clip(a_brake / (μg), 0, 1)², a_brake the centre of mass's deceleration against its velocity off the
# commanded heading (rewards.off_path_braking), inside r_pos of eq. 1: r = (… + 15·f) · exp(0.02 · r_neg).
#   python -m tailwarp experiment=turn_braking robot=widowx init_from=runs/zoo/turn-widowx init_curriculum=checkpoint
# Why: over 22 turn checkpoints the share of the feet's friction that pushes against this velocity ranks the
# push-out best (Spearman −0.76; docs/results/turn-grip-session18/): the robots brake the wrong way at about
# half of what the floor allows. Only the floor pushes the robot sideways, so the centre of mass's
# deceleration is that friction over the mass, and the arm's swing cannot pay it (tailwarp/tasks/com_motion.py).
# Rescoring the shipped three's 96 turns at 4.5 m/s (docs/results/turn-braking-session19/): paid to the
# episode's end, the term pays a longer braking more (0.5 m less push-out worth 0.61 / 0.25 % of a rollout
# at k = 3 / 10, against 0.77 % as trained); paid for 0.4 s, 3.14 % at k = 15 (0.6 s, k = 10: 2.43 %).
# k and the window are the knobs: task.rewards.objective.braking.k, ….braking.params.window_s.
defaults:
  - turn_arm_free
  - _self_

task:
  rewards:
    objective:
      braking: {fn: off_path_braking, k: 15.0, params: {window_s: 0.4, power: 2.0}}   # ours: off-path braking / μg, squared, 0.4 s
