# @package _global_
# experiment=turn_arm_free plus an objective term on the direction the base moves (ours, session 17; not in
# the paper): f = exp(−2.5·angle(commanded heading, horizontal velocity)) · min(1, speed / 1 m/s)
# (rewards.velocity_heading_tracking), in both sections, added to r_pos beside Table II's heading term
# (which scores the body's x axis and stays as it is).
#   python -m tailwarp experiment=turn_path_heading robot=widowx init_from=runs/zoo/turn-widowx init_curriculum=checkpoint
# Why: every turn policy turns its body before its path (docs/results/turn-fall-penalty-cpu-pilot-session16/),
# and nothing in Table II pays for turning the path. Rescoring the shipped three's 96 turns at 4.5 m/s
# (docs/results/turn-path-heading-session17/): 0.5 m less push-out is worth 1.65 % of a rollout's reward
# with this term, against 0.77 % as trained. Paid in the turn section only (the body term's k there set
# to 0) it is worth 0.60 %: the section ends on the body's heading, before the path has turned, so it
# hardly pays there. The speed ramp keeps a robot that brakes to a stop from collecting it.
# CPU pilot (256 worlds, 65 / 82 iterations from the shipped policies): push-out at 4.5 m/s WidowX 2.29 m
# (4 falls of 32), bare 1.62 m, against the control's 1.91 / 1.63: no gain (docs/results/turn-path-heading-session17/).
defaults:
  - turn_arm_free
  - _self_

task:
  rewards:
    objective:
      path_heading: {fn: velocity_heading_tracking, k: {run: 4.5, turn: 4.5}, params: {scale: 2.5, full_speed_mps: 1.0}}  # ours; k as k_φ
