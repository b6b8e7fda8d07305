# @package _global_
# experiment=paper_aerial plus one term that is NOT in the paper (ours, session 7): an air-section penalty on
# the arm reaching toward the floor (rewards.arm_floor_clearance), in the air and on the ground.
#   python -m tailwarp experiment=aerial_arm_clearance robot=viperx
# Why: in sessions 5-6 the ViperX policy touched down feet first, nearly upright, in all 12 evaluation
# drops, but it turns its body by swinging the arm down and back, so the gripper reaches the floor
# 0.02-0.04 s after the feet and the paper's rule "collision with ground except for feet" ends the drop
# (scripts/diagnose_landing.py). No training drop reached the time-out in 794 iterations, so no drop ever
# earned the ground section's rewards. Table III has no arm term in the air (k_arm air = 0); this one is
# zero while every arm geom's lowest point stays above height_m, so it only acts near the floor.
defaults:
  - paper_aerial
  - _self_

task:
  rewards:
    constraint:
      # f = Σ_arm geoms max(0, height_m − z_lowest)² in m²; with r = r_pos·exp(0.02·r_neg), k = −1000 scales
      # the reward by exp(−20·f): ×0.64 for one link 0.15 m under height_m, ×0.09 for three links 0.2 m under.
      # (The session-6 ViperX policy's lowest arm point is 0.04–0.19 m above the floor when its feet touch,
      # scripts/diagnose_landing.py; a 3-iteration CPU trial with k = −200 summed only −9 per episode.)
      # height_m 0.25: the term binds only when the arm reaches toward the floor; standing at the nominal pose
      # the arm's lowest point is above it, so it is 0 there. Both sections: the air section ends at p_z = 0.4 m,
      # before the feet touch (they are ~0.1 m above the floor then), so in the air only it hardly acts: a
      # 90-iteration CPU trial (512 worlds) summed -0.01 per episode while the arm was 0.03-0.18 m above the floor
      # at touch-down. On the ground the arm must stay clear too (the body-contact rule); k_arm (Table III) as is.
      arm_clearance: {fn: arm_floor_clearance, k: {air: -1000.0, ground: -1000.0}, params: {height_m: 0.25}}
