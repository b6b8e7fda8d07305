# General constraint reward r_neg_gen = r_p + r_ṗ + r_τ + r_s (paper Table I), the same for every task.
# Each entry: fn = registered reward term (tailwarp/terms/rewards.py), k = coefficient, params = term arguments.
joint_position: {fn: joint_pos_deviation, k: -4.0, params: {joints: legs}}  # k_p; legs only: the arm has its own term r_arm (Table II), which the turn section switches off
joint_velocity: {fn: joint_vel_sq, k: -0.005}   # k_ṗ, all actuated joints
torque: {fn: torque_sq, k: -0.002}               # k_τ, applied (clipped) PD torques of all actuated joints
smoothness: {fn: action_smoothness, k: -4.0}     # k_s, ‖q_des_t − q_des_{t−1}‖²
