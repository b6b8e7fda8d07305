# Balance stage 1 (chosen by conf/config.yaml as ${task}_stage${stage}). The paper gives no curriculum
# (`curriculum=none` is its literal setting); we grow the pushes with survival: see impulse_scale.yaml.
defaults:
  - impulse_scale
  - _self_
