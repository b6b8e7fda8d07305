# The paper's curriculum for turn stage 2 (chosen by conf/config.yaml as ${task}_stage${stage}).
defaults:
  - reward_step
  - _self_
