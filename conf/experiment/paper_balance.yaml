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
hydra:
  sweeper:
    params:
      robot: none,widowx,viperx
