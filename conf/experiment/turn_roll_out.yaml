# @package _global_
# experiment=turn_arm_free plus a constraint term on the trunk's roll toward the outside of the turn, in the
# turn section (ours, session 18; not in the paper): f = max(0, outward roll)² (rad²; rewards.roll_outward_sq),
# inside r_neg of eq. 1: r = r_pos · exp(0.02 · (… − 500·f)). A lean into the turn costs nothing.
#   python -m tailwarp experiment=turn_roll_out robot=widowx init_from=runs/zoo/turn-widowx init_curriculum=checkpoint
# Why: over 15 turn checkpoints at 4.5 m/s the trunk's peak outward roll ranks the push-out (Spearman +0.74
# over checkpoints, +0.67 over 473 turns, +0.54–0.71 within each robot), and the best turns lean in
# (scripts/diagnose_turn_grip.py, docs/results/turn-grip-session18/). Table II drops the orientation term
# in the turn section. The paper credits the arm with letting the robot withstand the centrifugal force: a
# tail can only do that by taking up the roll. Rescoring the shipped three's 96 turns: 0.5 m less push-out
# is worth 0.97 / 1.69 / 2.48 % of a rollout's reward at k = −100 / −500 / −1000, against 0.77 % as trained;
# Table II's own tilt term kept in the turn section (k_ori −100, roll and pitch either way) lowers it to 0.32 %.
# CPU pilots (session 18; 256 worlds, 65–78 iterations from the shipped policies): the outward roll went
# (+1.4° WidowX, +0.1° bare at 4.5 m/s), the push-out at 4.5 m/s did not (WidowX 1.93 / 1.77 m over two
# seeds, bare 1.67 m; controls 1.91 / 1.63); at 3.0 m/s one WidowX seed gained 0.32 m, the other 0.06.
# k is the knob: task.rewards.constraint.roll_out.k.turn.
defaults:
  - turn_arm_free
  - _self_

task:
  rewards:
    constraint:
      roll_out: {fn: roll_outward_sq, k: {run: 0.0, turn: -500.0}}   # ours: outward roll², turn section only
