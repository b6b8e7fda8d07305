# The paper's curriculum for aerial stage 1 (chosen by conf/config.yaml as ${task}_stage${stage}).
defaults:
  - none
  - _self_
