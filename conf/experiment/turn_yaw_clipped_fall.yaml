# @package _global_
# experiment=turn_yaw_clipped plus a penalty on a fall (ours, session 16; the paper gives the turn task no
# termination penalty). Why: a CPU pilot of turn_yaw_clipped (session 15, 145 iterations from the shipped
# WidowX policy) turned faster, 3.4 rad/s, but fell in 29 of 32 evaluation turns at 4.5 m/s; the control
# with the saturating form fell in none. The clipped form pays for a fast yaw, and a fall costs only the
# reward it ends: with gamma 0.99 and ~3.6 reward a step (a 135° turn scored with `clipped`,
# docs/results/turn-reward-session15/), that is a discounted ~360. The penalty, added on the step a rule
# fires, raises it by ~28 % (−100 ≈ 28 steps of reward). Override to tune, e.g.
#   task.terminations.body_contact.penalty=-200 task.terminations.tilt.penalty=-200
defaults:
  - turn_yaw_clipped
  - _self_

task:
  terminations:
    body_contact: {penalty: -100.0}   # anything but a foot on the ground
    tilt: {penalty: -100.0}           # tilted beyond 75°
