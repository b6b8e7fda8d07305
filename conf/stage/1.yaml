# Training stage 1 of the task (the turn task has two; aerial and balance only stage 1).
# index: read by tailwarp.env to pick the task's per-stage settings (task.stages.<index>)
index: 1
# A fresh policy, unless the top-level init_from names a run folder or checkpoint.
init_from: null
