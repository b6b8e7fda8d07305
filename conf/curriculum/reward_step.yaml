# Reward-driven curriculum (paper eqs. 3–4, stage 2 of the turn task). After every PPO iteration whose
# mean per-step total reward (all worlds, all steps of the rollout) exceeds `threshold`, reward_step += 1.
name: reward_step
threshold: 4.75
vx: {base: 1.77, amplitude: 2.73, rate: 0.01, midpoint: 100.0}   # V_x = 1.77 + 2.73/(1 + exp(−0.01 (reward_step − 100)))
# "Command range" = 1 + min(300, reward_step). Our reading: the window, in control steps, in which the
# turn command is issued once the run-up (task.commands.run_s) is over: first always at the same step,
# then anywhere in a window up to 301 steps (6 s at 50 Hz) wide.
command_range: {base: 1, cap: 300}
