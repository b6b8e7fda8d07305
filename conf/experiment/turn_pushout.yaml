# @package _global_
# experiment=turn_arm_free plus a constraint term on the push-out itself (ours, session 16; not in the paper):
# f = the base's distance (m) from the ideal path after the turn command, the half-line from where the
# turn was issued along the commanded heading (rewards.pushout_distance; the per-step form of the
# evaluation's push-out), in both sections, inside r_neg of eq. 1: r = r_pos · exp(0.02 · (… − 20·f)).
#   python -m tailwarp experiment=turn_pushout robot=widowx init_from=runs/zoo/turn-widowx init_curriculum=checkpoint
# Why: every turn policy turns by braking, and no term of Table II pays for braking sooner or harder:
# 0.5 m less push-out at 4.5 m/s is worth 0.77 % of a rollout's reward to the shipped policies, and
# neither the clipped yaw-rate form nor a wider lin_vel kernel raises that much
# (docs/results/turn-fall-penalty-cpu-pilot-session16/). Rescoring the same 96 turns with this term:
# k = −5: 2.1 %, k = −20: 4.7 % (the window's reward 14 % / 44 % lower). It keeps charging while the
# base runs offset from the ideal line after the turn, so it also pays for rejoining the line, which
# the evaluation's push-out (a maximum) does not score. k is the knob: task.rewards.constraint.pushout.k.
# CPU pilot (session 17; 256 worlds, 66 / 82 iterations from the shipped policies): push-out at 4.5 m/s
# WidowX 2.06 m, bare 1.97 m, against the control's 1.91 / 1.63: worse; both yawed slower
# (docs/results/turn-path-heading-session17/).
defaults:
  - turn_arm_free
  - _self_

task:
  rewards:
    constraint:
      pushout: {fn: pushout_distance, k: -20.0}   # ours: the push-out, per step (m)
