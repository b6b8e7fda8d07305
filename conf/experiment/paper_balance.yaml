# @package _global_
# The paper's setting: Balancing under impulses while walking (one stage).
#   python -m tailwarp experiment=paper_balance robot=widowx        one robot
#   python -m tailwarp -m experiment=paper_balance                  all three robots (the sweep below), one run folder each
# Iterations, rewards and curriculum come from conf/task/balance.yaml and conf/curriculum/ (the paper's values).
defaults:
  - override /task: balance
  - override /stage: "1"
device: auto
num_envs: 4096
hydra:
  sweeper:
    params:
      robot: none,widowx,viperx
