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
      # Cap the exploration std (not a reward change). The entropy bonus grew session 2's std from 0.5 to
      # 0.56-0.67 in 230 iterations, and noise alone then trips the smoothness rule ||dq_des||^2 > 2:
      # with 18 joints and std 0.66 on 11 % of steps (97 % of drops end within 30 steps), with std 0.5
      # on 0.05 % (scripts/diagnose_smoothness.py, docs/training.md). 15 CPU iterations from the shipped
      # ViperX policy: smoothness ends 51-62 % -> 47-53 % of episodes; a long run with it is still to do.
      std_range: [1.0e-6, 0.5]
hydra:
  sweeper:
    params:
      robot: none,widowx,viperx
