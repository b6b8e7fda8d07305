mode: train
device: cuda
num_envs: 4096
max_iterations: 3000
time_budget_s: 370.0
time_deadline_unix: 1797408575.0
env_compile: true
arm_std_max: null
spread_episode_starts: true
seed: 0
run_root: /work/main/runs_balsharp
init_from: null
init_curriculum: checkpoint
resume: true
checkpoint: null
out: null
eval: {}
bench:
  steps: 200
  train_iterations: 5
  train_logger: none
  profile_iterations: 0
robot:
  name: widowx
  arm_locked: false
  mjcf: robots/minicheetah/minicheetah.xml
  legs:
    nominal:
      hip_abad: 0.0
      hip: -0.8
      knee: 1.6
    kp: 17.0
    kd: 0.4
    torque_limit:
      hip_abad: 17.0
      hip: 17.0
      knee: 26.0
    armature:
      hip_abad: 0.002268
      hip: 0.002268
      knee: 0.005484
    damping: 0.01
    frictionloss: 0.2
    shank_collision_end_m: 0.115
  arm:
    mjcf: robots/widowx250s/widowx250s.xml
    total_mass_kg: 2.35
    mount:
      pos:
      - 0.062
      - 0.0
      - 0.049
      euler:
      - 0.0
      - 0.0
      - 0.0
    nominal:
      waist: 0.0
      shoulder: -1.55
      elbow: 1.3
      forearm_roll: 0.0
      wrist_angle: 1.0
      wrist_rotate: 0.0
    kp: 17.0
    kd: 0.4
    torque_limit:
      waist: 4.1
      shoulder: 8.2
      elbow: 8.2
      forearm_roll: 4.1
      wrist_angle: 4.1
      wrist_rotate: 1.5
    dynamics: ideal
    dynamics_sets:
      ideal:
        armature: 0.01
        damping: 0.1
      servo:
        armature:
          waist: 0.045
          shoulder: 0.09
          elbow: 0.09
          forearm_roll: 0.045
          wrist_angle: 0.045
          wrist_rotate: 0.02
        damping:
          waist: 0.85
          shoulder: 1.7
          elbow: 1.7
          forearm_roll: 0.85
          wrist_angle: 0.85
          wrist_rotate: 0.23
    frictionloss: 0.1
task:
  rewards:
    general:
      joint_position:
        fn: joint_pos_deviation
        k: -4.0
        params:
          joints: legs
      joint_velocity:
        fn: joint_vel_sq
        k: -0.005
      torque:
        fn: torque_sq
        k: -0.002
      smoothness:
        fn: action_smoothness
        k: -4.0
    reward_factor: 0.02
    combine: multiplicative
    objective:
      lin_vel:
        fn: lin_vel_tracking
        k: 2.0
        params:
          scale: 4.0
      heading:
        fn: heading_tracking
        k: 4.5
        params:
          scale: 2.5
      air_time:
        fn: foot_air_time
        k: 0.5
        params:
          max_phase_s: 0.25
          floor_s: 0.2
    constraint:
      foot_clearance:
        fn: foot_clearance
        k: -50.0
        params:
          height_m: 0.06
          swing_only: true
      base_stability:
        fn: base_vertical_vel_sq
        k: -10.0
      orientation:
        fn: tilt_sq
        k: -100.0
      arm_position:
        fn: arm_pos_deviation
        k: -15.0
  name: balance
  max_iterations:
    '1': 3000
  episode_length_s: 10.0
  action:
    scale: 0.3
    clip: 10.0
  observations:
    groups:
      policy:
      - joint_pos
      - joint_vel
      - base_ang_vel
      - base_lin_vel
      - base_orientation
      - joint_pos_history
      - velocity_heading_command
      critic:
      - joint_pos
      - joint_vel
      - base_ang_vel
      - base_lin_vel
      - base_orientation
      - joint_pos_history
      - velocity_heading_command
    noise: null
  commands:
    kind: velocity
    vx_mps:
    - 0.5
    - 3.0
    vy_mps:
    - 0.0
    - 0.0
  start:
    kind: stand
    clearance_m: 0.0
    yaw_deg:
    - -180.0
    - 180.0
    joint_noise_rad: 0.05
  sections:
    kind: fixed
    name: run
  events:
    impulse:
      magnitude_Ns:
      - 50.0
      - 100.0
      directions: sphere
      duration_s: 0.1
      interval_s:
      - 2.0
      - 4.0
  terminations:
    time_out:
      fn: episode_time_out
      time_out: true
    body_contact:
      fn: nonfoot_ground_contact
    tilt:
      fn: tilt_beyond
      params:
        max_deg: 75.0
  stages:
    '1': {}
stage:
  index: 1
  init_from: null
curriculum:
  name: impulse_scale
  start: 0.1
  max: 1.0
  step: 0.02
  signal: push_survival
  promote_at: 0.8
  demote_below: 0.5
  settle_iterations: 20
  gate: null
agent:
  num_steps_per_env: 24
  save_interval: 25
  obs_groups:
    actor:
    - policy
    critic:
    - critic
  algorithm:
    class_name: tailwarp.ppo_graphed:GraphedPPO
    num_learning_epochs: 5
    num_mini_batches: 4
    clip_param: 0.2
    gamma: 0.99
    lam: 0.95
    value_loss_coef: 1.0
    entropy_coef: 0.01
    learning_rate: 0.001
    max_grad_norm: 1.0
    optimizer: adam
    use_clipped_value_loss: true
    schedule: adaptive
    desired_kl: 0.01
    normalize_advantage_per_mini_batch: false
    use_mixed_precision: false
    rnd_cfg: null
    symmetry_cfg: null
    grad_reduce_bucket_mb: 25.0
    share_cnn_encoders: false
  actor:
    class_name: MLPModel
    hidden_dims:
    - 512
    - 256
    - 128
    activation: elu
    obs_normalization: true
    distribution_cfg:
      class_name: tailwarp.distributions:SyncFreeGaussian
      init_std: 1.0
      std_range:
      - 1.0e-06
      - 0.5
      std_type: scalar
      learn_std: true
  critic:
    class_name: MLPModel
    hidden_dims:
    - 512
    - 256
    - 128
    activation: elu
    obs_normalization: true
    distribution_cfg: null
  logger: tensorboard
  run_name: null
  check_for_nan: false
  torch_compile_mode: null
sim:
  timestep: 0.005
  control_dt: 0.02
  integrator: implicitfast
  solver: newton
  iterations: 20
  ls_iterations: 50
  cone: elliptic
  impratio: 10
  floor_friction: 0.8
  floor_solref:
  - 0.02
  - 1.0
  nconmax: 32
  njmax: 128
  max_bad_fraction: 0.05
  max_abs_qvel: 1000.0
