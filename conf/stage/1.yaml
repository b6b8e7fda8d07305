# Training stage 1 of the task (the turn task has two; aerial and balance only stage 1).
# id: read by tailwarp.env to pick the task's per-stage settings (task.stages.<id>). Keep this key.
id: 1
