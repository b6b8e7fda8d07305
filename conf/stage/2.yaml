# Training stage 2 of the task (the turn task has two; aerial and balance only stage 1).
# index: read by tailwarp.env to pick the task's per-stage settings (task.stages.<index>)
index: 2
# Start from the newest *finished* stage-1 run of the same task and robot
# (<run_root>/<task>/<robot>/stage1/*, manifest "finished": true, the checkpoint it names). Actor and critic
# are loaded with their observation normalizers; the optimizer and the iteration counter start fresh.
# The observation/action layouts must match the checkpoint's. The top-level init_from=PATH picks another start.
init_from: previous_stage
