# No schedule: the task's own command ranges are sampled.
name: none
