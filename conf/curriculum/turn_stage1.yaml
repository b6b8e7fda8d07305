# The paper's curriculum for turn stage 1 (chosen by conf/config.yaml as ${task}_stage${stage}).
defaults:
  - iteration_sigmoid
  - _self_
