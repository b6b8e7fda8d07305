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
agent:
  actor:
    distribution_cfg:
      # Cap the exploration std (not a reward change; session 4). Session 3's WidowX stage-2 run grew its
      # std 0.89 -> 1.52 in 287 iterations (18 actions, entropy bonus 0.01) while its reward fell 4.2 -> 1.8
      # and its curriculum stalled; the bare robot's stayed at 0.78-0.90 and its curriculum moved on.
      # 0.8: just below both (docs/training.md).
      std_range: [1.0e-6, 0.8]
hydra:
  sweeper:
    params:
      robot: none,widowx,viperx
