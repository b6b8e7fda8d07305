# Physics options, applied by tailwarp.robots.build_robot to the assembled MjModel (C MuJoCo and
# mujoco_warp read the same model). Facts: ../shared/robot-facts.md §D, ../shared/notes/stack-facts.md §2.
# timestep: the largest stable one with a 2x margin, for all three robots (docs/robots.md "Timestep").
# Measured with policy-noise, aggressive-target and 1.5 m tumbling-drop runs: C MuJoCo (test_timestep_stability_sweep)
# is clean at 0.002-0.01; mujoco_warp float32 on an H200 (4096 worlds) is clean at 0.005 and 0.01 but at 0.02
# 30/4096 Mini Cheetah worlds go non-finite and buffers overflow. 0.01 has no margin, so 0.005 (2x below 0.01).
# Standing heights at 0.005 equal those at 0.002 within 0.1 mm.
timestep: 0.005      # s, physics step
control_dt: 0.02     # s, policy period (50 Hz; the paper does not say, §D: legged RL uses 50 Hz). Must be an integer multiple of timestep.
integrator: implicitfast  # joint damping and the position actuators' kv (= Kd) are integrated implicitly; mujoco_warp supports it
solver: newton       # newton | cg (mujoco_warp has no PGS)
iterations: 20       # max Newton iterations; both engines exit early on convergence (mean 2-3 per step standing). 10 capped the ViperX landing (12 needed) and mujoco_warp then left C MuJoCo by 2e-4
ls_iterations: 50    # max line-search iterations per Newton iteration (MuJoCo's default); 20 cut elliptic cones with impratio 10 short in mujoco_warp float32 and its qpos left C MuJoCo's by 1e-1 within 200 steps
cone: elliptic       # friction cone; §D recommends elliptic (Menagerie Trossen arms and Go1)
impratio: 10         # frictional-to-normal impedance ratio, §D (Menagerie Trossen arms); >1 reduces foot slip, elliptic cone only
floor_friction: 0.8  # sliding friction of the floor, §D; the floor has priority 1, so this is the friction of every floor contact
floor_solref: [0.02, 1.0]  # floor contact [time constant s, damping ratio], MuJoCo's default. Soft: a foot sinks 2-3.6 mm standing and a
                     # 1.5 m landing penetrates up to ~6 cm for a few steps. Stiffer needs a smaller time constant, and MuJoCo requires >= 2 x timestep
nconmax: 32          # contacts per world for mujoco_warp (pooled: nconmax x nworld shared); standing uses 4, the worst drop seen 15 (C)
njmax: 128           # constraint rows per world for mujoco_warp (hard limit per world); 18 frictionloss rows + 3 per elliptic contact; most seen 84 at dt 0.005 (GPU sweep)
# Health checks of the batched simulation (tailwarp/sim): a world whose state is non-finite, whose
# |qvel| exceeds max_abs_qvel, or that overflowed its contact/constraint buffers is reset and counted
# (log Sim/bad_worlds); more than max_bad_fraction of all worlds in one step stops with SimulationError.
max_bad_fraction: 0.05
max_abs_qvel: 1000.0 # rad/s or m/s
