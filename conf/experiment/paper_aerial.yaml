# @package _global_
# The paper's setting: Aerial reorientation and safe landing (constraints as terminations; one stage).
#   python -m tailwarp experiment=paper_aerial robot=widowx        one robot
#   python -m tailwarp -m experiment=paper_aerial                  all three robots (the sweep below), one run folder each
# Iterations, rewards and curriculum come from conf/task/aerial.yaml and conf/curriculum/ (the paper's values).
defaults:
  - override /task: aerial
  - override /stage: "1"
device: auto
num_envs: 4096
agent:
  actor:
    distribution_cfg:
      init_std: 0.5   # with 1.0, half of all first-iteration steps ended on the smoothness termination (session 1)
hydra:
  sweeper:
    params:
      robot: none,widowx,viperx
