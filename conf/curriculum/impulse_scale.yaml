# Survival-driven push strength (ours: the paper gives the balancing task no curriculum).
# Why: trained straight at the paper's 50–100 N·s (a Δv of 4.4–5.6 m/s for the WidowX robot with our
# 0.1 s pulse), no episode of session 2's 345 iterations lasted to its time-out (survival 0, mean
# length 2.8 s: every world fell at its first push), so PPO never saw a recovery to learn from.
# The sampled magnitudes are multiplied by `scale` (logged as Curriculum/impulse_scale). After each PPO
# iteration whose survival (`signal`, below) is >= promote_at the scale grows by `step`; below
# demote_below it shrinks by `step`; it stays in [start, max]. The evaluation pushes with the unscaled
# grid, so the paper's comparison is unchanged.
name: impulse_scale
start: 0.1            # 5–10 N·s at first
max: 1.0              # the paper's 50–100 N·s
step: 0.02
# push_survival: 1 − falls / pushes started in the iteration (Episode/push_survival). episode_survival:
# the fraction of ended episodes that timed out (Episode/episode_survival); session 3 trained with it
# and it swung 0 ↔ 0.9 from one iteration to the next, because the worlds' 10 s episodes run in step
# after a (re)start and stay bunched: while only falls end episodes the scale sinks, when a wave of
# time-outs ends them it rises. It oscillated 0.1–0.5 with a period of ~50 iterations over 250–300
# iterations (docs/figures/training-balance.png). Falls per push has no such phase.
signal: push_survival
promote_at: 0.8       # push_survival; for episode_survival session 3 used 0.5 (2–4 pushes per episode)
demote_below: 0.5     # push_survival; episode_survival: 0.25. null: never shrink
# Iterations at the start of every run and resume whose survival is not acted on (ours, session 13).
# push_survival counts an iteration's falls against its pushes, and a fall comes up to a few seconds
# after its push: after a (re)start the first ~5 iterations with pushes read 1.0 and the next ~5
# 0.7-0.9, so the scale was promoted ~0.16 at every resume and demoted over the next ~100 iterations
# (docs/figures/training-session13-balance-aerial.png; spreading the episode clocks does not remove
# it, a CPU pilot showed). 20 (session 14; 12 in session 13): on the GPU with 8192 worlds the transient
# lasts 13–14 iterations: after the resumes at 81 and 181 the locked-arm run read 1.0 for 5 iterations,
# then 0.85 / 0.84 / 0.79 / 0.77 and 0.84 / 0.80 / 0.75 / 0.71 at the 12th–13th, and with 12 it was promoted
# 0.90 -> 0.94 and 0.94 -> 0.96 on them. 20 leaves a margin of ~6 iterations.
# 0: act on every iteration, as before session 13 (runs recorded without the key resume so).
settle_iterations: 20
# gate (ours, session 21; null = as before): promote only if the iteration's mean k·f per world-step of one
# reward term is at least min_step_mean, e.g. {term: lin_vel, min_step_mean: 0.8} (k_v = 2: exp(-(ΔV)^2) >= 0.4,
# ΔV <= 0.96 m/s; standing still against the 0.5-3 m/s commands earns ~0.34). Demotions are not gated.
# Why: the shipped balance policies learned to stand still under the growing pushes (walked 0.00 m/s at 1 m/s
# commanded, session 20): with the gate the pushes grow only while the robot walks at its command.
gate: null
