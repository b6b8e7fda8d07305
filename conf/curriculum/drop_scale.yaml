# Landing-driven drop difficulty for the aerial task (ours: the paper trains aerial without a curriculum).
#   python -m tailwarp experiment=paper_aerial robot=viperx curriculum=drop_scale
# Why (session 8): no aerial policy trained on the paper's drops lands, and none survives even an upright
# drop from 0.45 m (scripts/diagnose_landing.py --heights 0.45,0.6,0.9 --angles 0,20: a thigh or a shank
# touches 0.0–0.14 s after the feet, for the bare robot and the ViperX alike). Every training drop ends at
# its first non-foot contact, within ~0.05 s of touch-down, so PPO never sees a landing to learn from
# (Episode_Termination/time_out stayed 0 in sessions 4–7). As impulse_scale does for balance, this starts
# easy and grows with success:
#   training drop angle  = s · U(task.start.angle_deg)
#   training drop height = easy_height_m + s · (U(task.start.height_m) − easy_height_m)
# so s = 1 is the paper's 1.5–2.25 m × 90–120°. The evaluation's drops are fixed and never scaled.
# Logged as Curriculum/drop_scale.
name: drop_scale
start: 0.05           # ~5° from ~0.5 m at first
max: 1.0              # the paper's drops
step: 0.02
easy_height_m: 0.45   # trunk height at s -> 0: the feet ~0.15 m above the floor, upright
# episode_survival: the fraction of the iteration's ended episodes that ended by time-out, i.e. drops
# that stayed on the feet (with the trunk above the floor) for the whole 3 s episode.
signal: episode_survival
promote_at: 0.5
demote_below: 0.25    # null: never shrink
# null: every training drop at scale s (sessions 8-9). A value m in (0, 1]: each drop draws its own scale
# from U(min(m, s), s), so easier drops stay in training once s is high. Why: the session-9 ViperX
# policy, trained at s = 1 for ~140 iterations, lands all 12 of the paper's drops but only 7 of 12
# eased ones (1.0-1.5 m x 45-90 deg; 10 of 12 in session 8 at s 0.73): it over-rotates drops it no
# longer sees. A CPU trial (m = 0.3, 150 iterations x 256 worlds from that policy) landed 11 of 12
# eased drops but only 9 of the paper's 12 (docs/training.md, Session 9).
per_drop_min: null
# Iterations at the start of every run and resume whose survival is not acted on (ours, session 13;
# see impulse_scale.yaml). After a resume the episodes that end first are not a fair sample: in session
# 13's aerial none run episode survival read 0.20 / 0.21 / 0.27 in the first iterations after one resume
# (0.52 / 0.45 / 0.40 after the other) against ~0.35 a few iterations later, and the scale was demoted
# 0.85 -> 0.81 at the first. 0: act on every iteration, as before.
settle_iterations: 8
