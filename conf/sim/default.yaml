# Physics options, applied by tailwarp.robots.build_robot to the assembled MjModel (C MuJoCo and
# mujoco_warp read the same model). Facts: ../shared/robot-facts.md §D, ../shared/notes/stack-facts.md §2.
timestep: 0.005      # s, physics step. TBD by the stability sweep (tests/test_robots.py).
control_dt: 0.02     # s, policy period (50 Hz; the paper does not say, §D: legged RL uses 50 Hz). Must be an integer multiple of timestep.
integrator: implicitfast  # joint damping and the position actuators' kv (= Kd) are integrated implicitly; mujoco_warp supports it
solver: newton       # newton | cg (mujoco_warp has no PGS)
iterations: 10       # max constraint-solver iterations; mujoco_warp exits early on convergence (graph_conditional on CUDA)
ls_iterations: 20    # max line-search iterations per solver iteration
cone: elliptic       # friction cone; §D recommends elliptic (Menagerie Trossen arms and Go1)
impratio: 10         # frictional-to-normal impedance ratio, §D (Menagerie Trossen arms); >1 reduces foot slip, elliptic cone only
floor_friction: 0.8  # sliding friction of the floor, §D; the floor has priority 1, so this is the friction of every floor contact
nconmax: 32          # contacts per world for mujoco_warp (pooled: nconmax x nworld shared); TBD by the drop test
njmax: 128           # constraint rows per world for mujoco_warp (hard per-world limit); TBD by the drop test
# Health checks of the batched simulation (tailwarp/sim): a world whose state is non-finite, whose
# |qvel| exceeds max_abs_qvel, or that overflowed its contact/constraint buffers is reset and counted
# (log Sim/bad_worlds); more than max_bad_fraction of all worlds in one step stops with SimulationError.
max_bad_fraction: 0.05
max_abs_qvel: 1000.0 # rad/s or m/s
