# conf/agent/ppo.yaml (rsl_rl 5.5's PPO, key for key) with the three changes that take every host read out of
# rsl_rl's rollout and update, so the CPU queues GPU work ahead instead of waiting (docs/results/ppo-graphed-session32/).
# The same arithmetic: tests/test_ppo.py on the CPU, scripts/gpu/check_graphed_ppo.py on a GPU (parameters within
# float rounding of rsl_rl's PPO, the same as SyncFreePPO's fused Adam). Use: `agent=ppo_fast`.
# Measured on an NVIDIA H200 (session 32, WidowX balance, mode=bench, tailwarp's logger, one machine):
# 55 k -> 79 k training steps/s at 1024 worlds, 178 k -> 263 k at 4096, 345 k -> 393 k at 16384.
defaults:
  - ppo
  - _self_
algorithm:
  class_name: tailwarp.ppo_graphed:GraphedPPO  # SyncFreePPO's update (no host reads) captured once as a CUDA graph, replayed each iteration (eager off CUDA)
actor:
  distribution_cfg:
    class_name: tailwarp.distributions:SyncFreeGaussian  # rsl_rl's Gaussian; samples without torch.normal's host check of std >= 0 (one read per env step)
check_for_nan: false         # rsl_rl's check reads the device 4 times per env step; the env checks its observations itself once per iteration (SimulationError)
