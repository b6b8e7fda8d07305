# The paper's curriculum for turn stage 2 (chosen by conf/config.yaml as ${task}_stage${stage}).
defaults:
  - reward_step
  - _self_
# gate (ours; null = the paper): promote only if the iteration's mean k·f per world-step of one reward term
# is at least min_step_mean, e.g. {term: lin_vel, min_step_mean: 0.8} (k_v = 2: exp(-(ΔV)^2) >= 0.4, ΔV <= 0.96 m/s).
# Why: in session 4 the bare robot's reward stayed above the threshold on the turn rewards (yaw_rate, heading)
# while its lin_vel reward fell from ~1.1 to ~0.07 per step; the curriculum raised V_x 3.36 -> 4.04 m/s and
# the policy stopped running at the command (docs/training.md, docs/figures/training-turn-stage2.png).
gate: null
