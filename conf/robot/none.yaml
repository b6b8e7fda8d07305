# robot=none: the bare MIT Mini Cheetah. Numbers: ../shared/robot-facts.md (cited by §).
# The MJCF holds geometry, inertia and joint ranges; the nominal pose, PD gains, torque limits and
# joint dynamics below are applied by tailwarp.robots.assembly. The legs block is identical in
# none.yaml, widowx.yaml and viperx.yaml (a test checks it).
name: none                                # robot id; RobotModel.name
arm_locked: false   # true: the arm is held at its nominal pose by its PD (same mass, no actions): "is it the arm's motion or just its mass?" (read by tailwarp.env)
mjcf: robots/minicheetah/minicheetah.xml  # base MJCF, relative to the repo root (resolved from the package, not the cwd)
legs:                                     # per joint type, applied to FR, FL, HR, HL; a number = same for all three
  nominal: {hip_abad: 0.0, hip: -0.8, knee: 1.6}          # rad, MIT stand pose (§A7, S6)
  kp: 17.0                                                # N m/rad, the paper's PD (§A4)
  kd: 0.4                                                 # N m s/rad, the paper's PD (§A4)
  torque_limit: {hip_abad: 17.0, hip: 17.0, knee: 26.0}   # N m, hardware clamp (§A4, S4)
  armature: {hip_abad: 0.002268, hip: 0.002268, knee: 0.005484}  # kg m^2, reflected rotor inertia 63e-6 N^2 (§A4, §A9)
  damping: 0.01                                           # N m s/rad, MIT _jointDamping (§A4, §A9)
  frictionloss: 0.2                                       # N m, MIT _jointDryFriction (§A4, §A9)
  # m below the knee where each shank's collision capsule (radius 0.011) ends; the MJCF's 0.155 stops 9 mm
  # from the foot sphere's surface (centre 0.175, radius 0.02). Ours (session 5): on MuJoCo's soft floor a foot
  # sinks up to 3.6 cm at a 1.5 m touch-down, so with 0.155 the shank met the floor at every hard landing and the
  # paper's body-contact rule ended it (an open-loop search: best 0.06 s on the feet alone; with 0.115: 0.64 s,
  # docs/robots.md). null: the MJCF's capsule. Policies trained before session 5 record none: they keep 0.155.
  shank_collision_end_m: 0.115
arm: null                                 # no arm
