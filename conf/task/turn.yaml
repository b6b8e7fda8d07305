# Rapid turning (paper: Method / Rapid Turning, Table II). Stage 1: yaw adjustment from standstill;
# stage 2: rapid turning while running. Per-stage settings in `stages` are merged over the rest.
defaults:
  - general_constraints@rewards.general: paper
  - _self_

name: turn
max_iterations: {"1": 2000, "2": 3000}   # PPO iterations per stage when the top-level max_iterations is null; stage 1: paper (until iteration 2000); stage 2: not in the paper, our budget
episode_length_s: 10.0          # stage 2: 1.5 s run-up + up to 6 s turn window + >= 2.5 s after the turn
action:
  scale: 0.3                    # σ_a: q_des = q_nominal + 0.3·a (paper Method/Action)
  clip: 10.0                    # |a| clipped before scaling (±3 rad around nominal)
observations:
  groups:                       # term names from tailwarp/terms/observations.py, concatenated in order
    policy: [joint_pos, joint_vel, base_ang_vel, base_lin_vel, base_orientation, joint_pos_history, velocity_heading_command]
    critic: [joint_pos, joint_vel, base_ang_vel, base_lin_vel, base_orientation, joint_pos_history, velocity_heading_command]
  noise: null                   # term → half-width of uniform noise on the policy group, e.g. {joint_vel: 0.5}
commands:
  kind: heading_turn
  vx_mps: [1.0, 4.5]            # used only when the curriculum sets no V_x (curriculum=none)
  # fixed: every world runs the curriculum's V_x (our reading of the paper); up_to (ours): each world draws
  # U[vx_mps[0], V_x]. With fixed, session 4's policies ran their training speed whatever was commanded.
  curriculum_vx: fixed
  vy_mps: [0.0, 0.0]            # V_y command: 0, the paper runs straight
  turn_angle_deg: [0.0, 135.0]  # magnitude of the heading jump, either direction (paper: 0°–135°)
  run_s: 1.5                    # run-up before the turn window opens (our choice: time to reach speed)
  turn_window_steps: 1          # set by the reward-step curriculum: "command range" in control steps
start: {kind: stand, clearance_m: 0.0, yaw_deg: [-180.0, 180.0], joint_noise_rad: 0.05}
# run / turn sections (Table II columns). turn_ends_deg (ours; the paper does not say when its turning
# section ends): the turn section ends once the heading is within this many degrees of the command
# (latched). null: it lasts to the episode's end (sessions 1-5), where r_w paid for yaw wobble.
sections: {kind: turn_command, turn_ends_deg: 10.0}
rewards:
  reward_factor: 0.02           # r = r_pos · exp(0.02 · r_neg) (paper eq. 1)
  combine: multiplicative       # or additive (r_pos + 0.02·r_neg), for comparison only
  objective:                    # r_pos = r_v + r_φ + r_w + r_air
    lin_vel: {fn: lin_vel_tracking, k: {run: 2.0, turn: 2.0}, params: {scale: 1.0}}   # k_v
    heading: {fn: heading_tracking, k: {run: 4.5, turn: 4.5}, params: {scale: 2.5}}   # k_φ
    # k_w. The paper's 3 − 12·exp(−0.5 w_z) is −9 at rest: negative inside the product it cannot
    # work as written; `saturating` = 3·(1 − exp(−0.5 w)) keeps its ceiling and rate (see rewards.py).
    # But paid every step of the turn section, `saturating` pays a 135° turn no more for yawing faster
    # than ~3 rad/s (the policies' rate); `clipped` = max(0, paper form) pays more up to ~6 rad/s
    # (session 15: scripts/diagnose_turn_reward.py --landscape, docs/results/turn-reward-session15/).
    yaw_rate: {fn: yaw_rate, k: {run: 0.0, turn: 3.0}, params: {form: saturating}}
    air_time: {fn: foot_air_time, k: {run: 0.5, turn: 0.5}, params: {max_phase_s: 0.25, floor_s: 0.2}}  # k_air
  constraint:                   # r_neg_task = r_cl + r_base + r_ori + r_arm
    foot_clearance: {fn: foot_clearance, k: {run: -50.0, turn: -50.0}, params: {height_m: 0.06, swing_only: true}}  # k_cl; threshold: our choice
    base_stability: {fn: base_vertical_vel_sq, k: -10.0}                               # k_base
    orientation: {fn: tilt_sq, k: {run: -100.0, turn: 0.0}}                             # k_ori
    arm_position: {fn: arm_pos_deviation, k: {run: -15.0, turn: 0.0}}                   # k_arm
terminations:
  time_out: {fn: episode_time_out, time_out: true}
  body_contact: {fn: nonfoot_ground_contact}               # anything but a foot on the ground
  tilt: {fn: tilt_beyond, params: {max_deg: 75.0}}         # our choice: a fall, not a lean into the turn
stages:
  "1":                          # yaw adjustment in standstill: the heading command is given at t = 0
    episode_length_s: 6.0
    sections: {kind: turn_command, force: run}   # stage 1 uses only the running-section coefficients
    commands: {run_s: 0.0, turn_window_steps: 1}
  "2":                          # run, then turn while running (reward-step curriculum)
    sections: {kind: turn_command, force: null}
