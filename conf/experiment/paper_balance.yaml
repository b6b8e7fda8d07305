# @package _global_
# The paper's setting: Balancing under impulses while walking (one stage).
#   python -m tailwarp experiment=paper_balance robot=widowx        one robot
#   python -m tailwarp -m experiment=paper_balance                  all three robots (the sweep below), one run folder each
# Iterations and rewards come from conf/task/balance.yaml (the paper's values); the curriculum from
# conf/curriculum/balance_stage1.yaml: impulse_scale, ours (the paper has none: add curriculum=none).
defaults:
  - override /task: balance
  - override /stage: "1"
device: auto
num_envs: 4096
agent:
  actor:
    distribution_cfg:
      # Cap the exploration std (not a reward change; session 4). Session 3's policies grew their std to
      # 0.76 / 0.98 (entropy bonus 0.01) and learned to walk with that noise: with mean actions they fall
      # at 0.5-1 m/s without a push (8/8, 6-7/8 worlds), with sampled actions 0/8 (docs/training.md).
      # 0.5 as for the aerial task; rsl_rl clamps the std, so a resumed policy trains at 0.5 at once.
      std_range: [1.0e-6, 0.5]
hydra:
  sweeper:
    params:
      robot: none,widowx,viperx
