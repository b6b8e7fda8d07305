# @package _global_
# experiment=paper_balance with a sharper linear-velocity kernel (ours, session 26; not the paper's):
# r_v = k_v·exp(−4·((V_x^cmd − V_x)² + (V_y^cmd − V_y)²)) instead of Table II's exp(−(…)²).
#   python -m tailwarp experiment=balance_sharp_walk robot=widowx init_from=runs/zoo/balance-widowx init_curriculum=checkpoint
# Why: with the paper's kernel a robot that stands earns exp(−V_cmd²) of the term's maximum: 0.78 at
# 0.5 m/s, 0.37 at 1 m/s. Trained on, the walking balance policies gave up the walk for survival from the
# slow commands up (docs/results/balance-gated-gpu-session26/: 0.4–0.9 m/s under the command at 1–3 m/s,
# standing at 0.5 m/s; scripts/balance_walk_profile.py). With scale 4 standing earns 0.37 at 0.5 m/s and
# 0.02 at 1 m/s: the paper's price of standing at 1 m/s moves down to 0.5 m/s. The knob:
# task.rewards.objective.lin_vel.params.scale (1.0 is the paper's).
defaults:
  - paper_balance
  - _self_

task:
  rewards:
    objective:
      lin_vel: {params: {scale: 4.0}}   # ours; the paper's Table II: 1.0
