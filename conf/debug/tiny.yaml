# @package _global_
# The smallest run that exercises everything (tests, a first look): python -m tailwarp debug=tiny
# 8 worlds on the CPU, 2 PPO iterations of 8 steps each.
device: cpu
num_envs: 8
max_iterations: 2
agent:
  num_steps_per_env: 8
  algorithm:
    num_mini_batches: 2      # 8 envs x 8 steps = 64 samples, two mini-batches of 32
