# @package _global_
# experiment=paper_turn_stage2 with the arm's share of Table I's motion penalties off in the turn section
# (ours, session 10; not in the paper).
#   python -m tailwarp experiment=turn_arm_free robot=widowx
# Why: the WidowX turn policies barely move the arm while turning (1.5 cm toward the inside of the turn on
# average, scripts/diagnose_turn_arm.py), and with the arm held still they are pushed out as far, so the
# arm does not act as a tail. The paper omits r_arm (the arm-position term) in the turning section
# (Table II); its Table I terms (joint velocity, torque, smoothness) still cover the arm's joints there. At
# the arm's present motion they cost little (a factor 0.987 on the reward), but they grow with the square
# of the motion: a swing four times as large would cost ~16x as much (a factor ~0.81), which may be what
# keeps the policy from finding the swing. This preset splits each of the three terms into a legs part
# (unchanged, both sections) and an arm part that applies in the run section only, so in the run section
# the penalties are the paper's exactly and in the turn section only the legs pay. For the bare robot
# the arm parts are 0 and the preset equals paper_turn_stage2.
defaults:
  - paper_turn_stage2
  - _self_

task:
  rewards:
    general:
      joint_velocity: {fn: joint_vel_sq, k: -0.005, params: {joints: legs}}     # k_ṗ, legs
      torque: {fn: torque_sq, k: -0.002, params: {joints: legs}}                # k_τ, legs
      smoothness: {fn: action_smoothness, k: -4.0, params: {joints: legs}}      # k_s, legs
      arm_joint_velocity: {fn: joint_vel_sq, k: {run: -0.005, turn: 0.0}, params: {joints: arm}}   # k_ṗ, arm: run section only
      arm_torque: {fn: torque_sq, k: {run: -0.002, turn: 0.0}, params: {joints: arm}}             # k_τ, arm: run section only
      arm_smoothness: {fn: action_smoothness, k: {run: -4.0, turn: 0.0}, params: {joints: arm}}   # k_s, arm: run section only
