# @package _global_
# The paper's setting: Rapid turning, stage 1 (turn on the spot + velocity command rising with the iteration; 2000 iterations).
#   python -m tailwarp experiment=paper_turn_stage1 robot=widowx        one robot
#   python -m tailwarp -m experiment=paper_turn_stage1                  all three robots (the sweep below), one run folder each
# Iterations, rewards and curriculum come from conf/task/turn.yaml and conf/curriculum/ (the paper's values).
defaults:
  - override /task: turn
  - override /stage: "1"
device: auto
num_envs: 4096
hydra:
  sweeper:
    params:
      robot: none,widowx,viperx
