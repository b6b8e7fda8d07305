# Survival-driven push strength (ours: the paper gives the balancing task no curriculum).
# Why: trained straight at the paper's 50–100 N·s (a Δv of 4.4–5.6 m/s for the WidowX robot with our
# 0.1 s pulse), no episode of session 2's 345 iterations lasted to its time-out (Episode/survival 0,
# mean length 2.8 s: every world fell at its first push), so PPO never saw a recovery to learn from.
# The sampled magnitudes are multiplied by `scale` (logged as Curriculum/impulse_scale). After each PPO
# iteration with survival (ended episodes that timed out, Episode/survival) >= promote_at the scale
# grows by `step`; below demote_below it shrinks by `step`; it stays in [start, max]. The evaluation
# pushes with the unscaled grid, so the paper's comparison is unchanged.
name: impulse_scale
start: 0.1            # 5–10 N·s at first
max: 1.0              # the paper's 50–100 N·s
step: 0.02
promote_at: 0.5       # an episode holds 2–4 pushes (task.events.impulse.interval_s), so ~0.8 per push
demote_below: 0.25    # null: never shrink
