# @package _global_
# The paper's setting: Rapid turning, stage 2 (run, then turn while running; reward-driven curriculum), started from the newest finished stage-1 run of the same robot.
#   python -m tailwarp experiment=paper_turn_stage2 robot=widowx        one robot
#   python -m tailwarp -m experiment=paper_turn_stage2                  all three robots (the sweep below), one run folder each
# Iterations, rewards and curriculum come from conf/task/turn.yaml and conf/curriculum/ (the paper's values).
defaults:
  - override /task: turn
  - override /stage: "2"
device: auto
num_envs: 4096
hydra:
  sweeper:
    params:
      robot: none,widowx,viperx
