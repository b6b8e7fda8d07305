# rsl_rl 5.5 `train_cfg` for OnPolicyRunner (PPO), key for key; typed by tailwarp/config.py (AgentConfig) and
# checked against rsl_rl's constructors before training. The runner passes a deep copy (rsl_rl mutates it).
num_steps_per_env: 24        # env steps per env per PPO iteration (rollout length); the env advances its curriculum once per this many steps
save_interval: 50            # a checkpoint model_<k>.pt every this many iterations (plus model_0 and the last)
obs_groups:                  # which env observation groups each network sees (concatenated in list order)
  actor: [policy]            # the policy sees the noisy proprioception + command
  critic: [critic]           # the critic sees its own group (noise-free)
algorithm:
  class_name: PPO            # rsl_rl.algorithms.PPO; tailwarp.ppo.SyncFreePPO: the same update without its 80 host reads (same numbers; no faster on an H200, session 31)
  num_learning_epochs: 5     # passes over each rollout
  num_mini_batches: 4        # mini-batches per pass (batch = num_envs * num_steps_per_env / 4)
  clip_param: 0.2            # PPO ratio clip epsilon
  gamma: 0.99                # discount
  lam: 0.95                  # GAE lambda
  value_loss_coef: 1.0       # weight of the value loss
  entropy_coef: 0.01         # entropy bonus weight
  learning_rate: 1.0e-3      # initial Adam learning rate (adapted by `schedule`)
  max_grad_norm: 1.0         # gradient clipping (global norm)
  optimizer: adam            # adam | adamw | sgd | rmsprop
  use_clipped_value_loss: true  # clip the value update like the policy ratio
  schedule: adaptive         # adaptive: scale the learning rate to keep the KL near desired_kl; fixed: constant
  desired_kl: 0.01           # KL target of the adaptive schedule
  normalize_advantage_per_mini_batch: false  # false: normalize advantages over the whole rollout
  use_mixed_precision: false # bf16 autocast for the update
  rnd_cfg: null              # random network distillation (curiosity): off
  symmetry_cfg: null         # symmetry augmentation / mirror loss: off
  grad_reduce_bucket_mb: 25  # torchrun: gradient all-reduce bucket size
  share_cnn_encoders: false  # only for CNN models
actor:
  class_name: MLPModel       # rsl_rl.models.MLPModel
  hidden_dims: [512, 256, 128]  # the paper's actor (section Method)
  activation: elu
  obs_normalization: true    # running mean/std of the inputs, saved inside actor_state_dict
  distribution_cfg:
    class_name: GaussianDistribution  # diagonal Gaussian over the actions
    init_std: 1.0            # initial action std
    std_range: [1.0e-6, 1.0e+6]  # clamp of the std
    std_type: scalar         # the std is a learned parameter per action (not log-parametrised)
    learn_std: true
critic:
  class_name: MLPModel
  hidden_dims: [512, 256, 128]  # the paper's critic (section Method)
  activation: elu
  obs_normalization: true    # running mean/std, saved inside critic_state_dict
  distribution_cfg: null     # the critic outputs a value, no distribution
logger: tensorboard          # TensorBoard event files in the run folder; or {class_name: WandbLogWriter, project_name: ...}
run_name: null               # free-form label recorded by the logger
check_for_nan: true          # rsl_rl raises if the env returns NaN (4 host reads per env step); the env also checks its observations itself once per iteration
torch_compile_mode: null     # null (eager) | default | max-autotune-no-cudagraphs
