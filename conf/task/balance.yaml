# Balancing (paper: Method / Balancing): walk at 0.5–3 m/s and survive 50–100 N·s impulses at random
# times in random directions. Rewards: the running section of the turning task (paper).
defaults:
  - general_constraints@rewards.general: paper
  - _self_

name: balance
max_iterations: {"1": 3000}   # PPO iterations per stage when the top-level max_iterations is null; not in the paper; our budget
episode_length_s: 10.0
action: {scale: 0.3, clip: 10.0}
observations:
  groups:
    policy: [joint_pos, joint_vel, base_ang_vel, base_lin_vel, base_orientation, joint_pos_history, velocity_heading_command]
    critic: [joint_pos, joint_vel, base_ang_vel, base_lin_vel, base_orientation, joint_pos_history, velocity_heading_command]
  noise: null
commands:
  kind: velocity                # V_x sampled, heading held at the start yaw (same command layout as turn)
  vx_mps: [0.5, 3.0]
  vy_mps: [0.0, 0.0]
start: {kind: stand, clearance_m: 0.0, yaw_deg: [-180.0, 180.0], joint_noise_rad: 0.05}
sections: {kind: fixed, name: run}
events:
  impulse:
    magnitude_Ns: [50.0, 100.0] # paper
    directions: sphere          # uniform over all directions, in the heading frame
    duration_s: 0.1             # pulse length (not in the paper): force = impulse / 0.1 s = 500–1000 N
    interval_s: [2.0, 4.0]      # time to the first pulse and between pulses (not in the paper)
rewards:
  reward_factor: 0.02
  combine: multiplicative
  objective:                    # running section of Table II
    lin_vel: {fn: lin_vel_tracking, k: 2.0, params: {scale: 1.0}}
    heading: {fn: heading_tracking, k: 4.5, params: {scale: 2.5}}
    air_time: {fn: foot_air_time, k: 0.5, params: {max_phase_s: 0.25, floor_s: 0.2}}
  constraint:
    foot_clearance: {fn: foot_clearance, k: -50.0, params: {height_m: 0.06, swing_only: true}}
    base_stability: {fn: base_vertical_vel_sq, k: -10.0}
    orientation: {fn: tilt_sq, k: -100.0}
    arm_position: {fn: arm_pos_deviation, k: -15.0}
terminations:
  time_out: {fn: episode_time_out, time_out: true}
  # the paper gives no fall rule for balance; ours is the turn task's: anything but a foot on the floor (trunk,
  # thighs, shanks, arm). fn=trunk_ground_contact counts only the trunk box (docs/tasks.md, "Balance fall")
  body_contact: {fn: nonfoot_ground_contact}
  tilt: {fn: tilt_beyond, params: {max_deg: 75.0}}
stages:
  "1": {}   # no stages in the paper: one
