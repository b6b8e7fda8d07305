# @package _global_
# experiment=turn_arm_free with the velocity-tracking term's kernel widened in the turn section only
# (ours, session 16; not in the paper): exp(−0.1·‖v_cmd − v‖²) there instead of exp(−‖v_cmd − v‖²).
#   python -m tailwarp experiment=turn_lin_vel_wide robot=widowx init_from=runs/zoo/turn-widowx init_curriculum=checkpoint
# Why: every policy turns by braking almost to a stop (from ~4.2 m/s to 0.6–2.1 m/s by the time its
# heading reaches the command), so the push-out is set by how hard and how early it brakes, and a faster
# body yaw does not turn the path (docs/results/turn-fall-penalty-cpu-pilot-session16/). But lin_vel,
# in the commanded-heading frame, is ~0 from the command until the base runs the new way near the
# commanded speed: at the command ‖v_cmd − v‖² ≈ 65 (m/s)² at 4.5 m/s, exp(−65) ≈ 0, and at rest
# exp(−20) ≈ 0, so braking earns nothing. With 0.1 it pays 0.0015 at the command, 0.13 at rest and 0.54
# running 2 m/s the new way: a slope all through the turn. k_v stays the paper's 2 in both sections; the
# run section's kernel is the paper's. scale is the knob: task.rewards.objective.lin_vel_turn.params.scale.
defaults:
  - turn_arm_free
  - _self_

task:
  rewards:
    objective:
      lin_vel: {fn: lin_vel_tracking, k: {run: 2.0, turn: 0.0}, params: {scale: 1.0}}        # k_v, run section: the paper's
      lin_vel_turn: {fn: lin_vel_tracking, k: {run: 0.0, turn: 2.0}, params: {scale: 0.1}}   # k_v, turn section: wide kernel
