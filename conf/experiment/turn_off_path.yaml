# @package _global_
# experiment=turn_arm_free plus a constraint term on the speed at which the base leaves the ideal path after
# the turn command (ours, session 18; not in the paper): f = |v_xy − max(v·u, 0)·u| (m/s), u the commanded
# heading (rewards.off_path_speed), inside r_neg of eq. 1: r = r_pos · exp(0.02 · (… − 5·f)).
#   python -m tailwarp experiment=turn_off_path robot=widowx init_from=runs/zoo/turn-widowx init_curriculum=checkpoint
# Why: over 20 turn checkpoints the share of the feet's friction that pushes against this velocity ranks
# the push-out best of everything measured (Spearman −0.75; scripts/diagnose_turn_grip.py,
# docs/results/turn-grip-session18/). Summed over a turn f is the path run off the ideal line, so the term
# charges the push-out while it grows and stops once the base runs along the new heading (session 16's
# pushout_distance kept charging the offset afterwards). Rescoring the shipped three's 96 turns at 4.5 m/s:
# 0.5 m less push-out is worth 1.13 / 1.60 % of a rollout's reward at k = −2 / −5, against 0.77 % as
# trained (the window's reward 4 / 9 % lower). CPU pilot (256 worlds, 72 / 87 iterations from the shipped
# policies): push-out at 4.5 m/s WidowX 1.98 m, bare 1.78 m, against the control's 1.91 / 1.63: no gain
# (docs/results/turn-grip-session18/). k is the knob: task.rewards.constraint.off_path.k.
defaults:
  - turn_arm_free
  - _self_

task:
  rewards:
    constraint:
      off_path: {fn: off_path_speed, k: -5.0}   # ours: speed off the ideal path after the command (m/s)
