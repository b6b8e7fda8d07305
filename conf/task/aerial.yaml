# Aerial reorientation and safe landing (paper: Method / Aerial Reorientation, Table III):
# dropped at rest from 1.5–2.25 m rotated 90–120°, reorient in the air, land on the feet.
# Constraints are terminations with a negative reward. No curriculum, no stages (paper).
defaults:
  - general_constraints@rewards.general: paper
  - _self_

name: aerial
max_iterations: {"1": 1500}   # PPO iterations per stage when the top-level max_iterations is null; not in the paper; our budget
episode_length_s: 3.0           # a 2.25 m drop lasts ~0.7 s; then >= 2 s to land and right itself
action: {scale: 0.3, clip: 10.0}
observations:
  groups:                       # no command (paper)
    policy: [joint_pos, joint_vel, base_ang_vel, base_lin_vel, base_orientation, joint_pos_history]
    critic: [joint_pos, joint_vel, base_ang_vel, base_lin_vel, base_orientation, joint_pos_history]
  noise: null
commands: {kind: none}          # zero speed command for the ground section's r_v
start:
  kind: drop
  height_m: [1.5, 2.25]         # trunk height at release (paper)
  angle_deg: [90.0, 120.0]      # rotation at release (paper); random sign
  # The paper does not say about which axis. `y` (a pitch, the sagittal plane the arm swings in) fits
  # its numbers: an open-loop search (scripts/reorientation_capacity.py, 300 plans, 105° drop) turns
  # the bare robot 21° toward upright in 0.5 s by pitch (paper: 15°) but 51° by roll, where the abad
  # joints swing the legs about the trunk's long axis (trunk Ixx only 0.012 kg m²). Session 1 trained
  # with `x`; the shipped aerial policies record it in their config.yaml and are evaluated with it.
  axis: y
  yaw_deg: [-180.0, 180.0]
  joint_noise_rad: 0.05
sections: {kind: base_height, threshold_m: 0.4}   # air: p_z > 0.4 m, ground: below (paper)
rewards:
  reward_factor: 0.02
  combine: multiplicative
  objective:                    # Table III. The text adds r_w to r_pos but the table gives no r_w: omitted.
    # k_ori. The paper: exp(-2.5 angle^2), worth 0.002-0.00002 at the 90-120 deg drops, so session 1's
    # 425 iterations learned no reorientation. We train with power 1, exp(-2.5 angle) (0.02-0.005 there,
    # 3-70x the gradient), same k and scale; power: 2.0 is the paper's literal form (rewards.upright).
    orientation: {fn: upright, k: {air: 5.0, ground: 5.0}, params: {scale: 2.5, power: 1.0}}
    lin_vel: {fn: lin_vel_tracking, k: {air: 0.0, ground: 2.5}, params: {scale: 5.0}}  # k_v, zero command
    base_height: {fn: base_height, k: {air: 0.0, ground: 5.0}, params: {scale: 10.0}}  # k_h
  constraint:
    foot_clearance: {fn: foot_clearance, k: {air: 0.0, ground: -100.0}, params: {height_m: 0.0, swing_only: false}}  # k_cl: keep the feet down
    arm_position: {fn: arm_pos_deviation, k: {air: 0.0, ground: -150.0}}               # k_arm
terminations:                   # penalty: the paper's "high negative reward" has no value; ours is −20
  time_out: {fn: episode_time_out, time_out: true}
  body_contact: {fn: nonfoot_ground_contact, penalty: -20.0}
  # r_s > −2·k_s etc. cannot hold as written (r ≤ 0); read as ‖·‖² > c (see terminations.constraint_exceeds)
  # sections: [air] (our reading, session 4): the three constraint rules apply in the air section only
  # (p_z > 0.4 m). Applied on the ground too (sections: null, the literal list), no landing can survive:
  # dropped upright with the legs at their nominal targets, the legs' ‖τ‖² at touch-down reaches 239 / 370
  # (none / ViperX) from 0.35 m and 2274 / 2659 from 1.5 m, against the limit 180 (docs/tasks.md).
  # The paper's reason for them is the air phase ("forfeit the reward in the air").
  smoothness: {fn: constraint_exceeds, penalty: -20.0, sections: [air], params: {term: action_smoothness, limit: 2.0}}
  # torque: legs only (our choice): ‖τ‖² > 180 over all joints would forbid the ViperX arm more than
  # ~9.5 N·m per joint and with it the reorientation the paper reports; params.joints: all is the literal reading
  torque: {fn: constraint_exceeds, penalty: -20.0, sections: [air], params: {term: torque_sq, limit: 180.0, params: {joints: legs}}}
  joint_position: {fn: constraint_exceeds, penalty: -20.0, sections: [air], params: {term: joint_pos_deviation, limit: 5.0, params: {joints: legs}}}
stages:
  "1": {}
