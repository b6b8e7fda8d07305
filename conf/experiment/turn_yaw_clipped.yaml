# @package _global_
# experiment=turn_arm_free with the yaw-rate term in its `clipped` form, max(0, 3 − 12·exp(−0.5 w)): the
# paper's numbers floored at 0 (ours, session 15; the paper's own form cannot work inside eq. 1).
#   python -m tailwarp experiment=turn_yaw_clipped robot=widowx init_from=runs/zoo/turn-widowx init_curriculum=checkpoint
# Why: the default `saturating` form, paid every step of the turn section, pays a 135° turn no more for
# yawing faster than ~3 rad/s, the rate the trained policies turn at; so nothing rewards the faster yaw a
# tail could add. Scored on the same 599 evaluation turns, 0.5 m less push-out at 4.5 m/s is worth 1.1 % of
# a rollout's reward with `saturating`, 4.4 % with `clipped`; `clipped` pays more for every rate up to
# ~6 rad/s (scripts/diagnose_turn_reward.py, docs/results/turn-reward-session15/). Below ln(4)/0.5 ≈
# 2.8 rad/s it pays nothing (no gradient there): start it from a policy that already turns (stage 2).
defaults:
  - turn_arm_free
  - _self_

task:
  rewards:
    objective:
      yaw_rate: {params: {form: clipped}}
