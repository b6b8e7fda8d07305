# @package _global_
# A short training run that finishes in a minute or two on a CPU-only machine (`make train` without a GPU):
# enough to see the reward move and to leave a complete run folder behind.
device: cpu
num_envs: 64
max_iterations: 10
agent:
  num_steps_per_env: 24
  save_interval: 5
