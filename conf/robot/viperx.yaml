# robot=viperx: Mini Cheetah + Trossen ViperX 300 6DOF (vx300s) on its back.
# Numbers: ../shared/robot-facts.md (cited by §). The MJCF files hold geometry, inertia and joint
# ranges; everything below (arm mass, mount, nominal pose, PD gains, torque limits, joint dynamics)
# is applied by tailwarp.robots.assembly. The legs block is identical in none/widowx/viperx.yaml
# (a test checks it).
name: viperx                              # robot id; RobotModel.name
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
arm:
  mjcf: robots/viperx300s/viperx300s.xml  # attached with MjSpec.attach at the trunk site arm_mount, names prefixed arm_
  # Arm mass: the paper's 3.6 kg, not the maker's CAD 3.738939 kg (URDF link sum less dummy frames, §B1/§B4).
  # The paper's claims rest on its arm mass and inertia, so the arm is reproduced at the paper's
  # total: every arm link's mass and inertia is scaled by 3.6/3.738939 (-3.7 %), which keeps the CAD
  # COMs and radii of gyration. null keeps the CAD masses. Tested within +-5 %.
  total_mass_kg: 3.6
  mount:                                  # pose of the arm's base frame in the trunk frame (x fwd, y left, z up)
    # on the centre line, base bottom on the trunk box's top face (z 0.049, §A9), and x such that the
    # folded arm's COM is over the trunk's origin ("positioned centrally"; measured |x|, |y| < 1 mm)
    pos: [0.077, 0.0, 0.049]              # m
    euler: [0.0, 0.0, 0.0]                # rad, MuJoCo xyz Euler angles: the arm's x axis points forward
  # Nominal arm pose (rad), folded and central over the trunk (the paper: "positioned centrally"):
  # the upper arm leans back (shoulder), the forearm folds forward over it (elbow), the gripper
  # points forward and down (wrist_angle). Chosen from a grid over (shoulder, elbow, wrist_angle)
  # so that, holding it with Kp 17 on flat ground for 2 s (tests/test_robots.py):
  #  - no arm geom comes within 3 cm of the trunk or a leg (measured >= 7.2 cm, so it never touches);
  #  - the gravity sag (shoulder -0.07/-0.13 rad, elbow +0.09/+0.16 rad for WX/VX) leaves every arm
  #    joint >= 0.1 rad from its §B5 limit (the Interbotix sleep pose -1.80/1.55 sits on the limits
  #    once it sags);
  #  - the arm's COM stays low (0.16 m / 0.18 m above the trunk origin for WX / VX).
  # The same angles serve both arms (their kinematics differ by scale, §B3).
  nominal: {waist: 0.0, shoulder: -1.55, elbow: 1.3, forearm_roll: 0.0, wrist_angle: 1.0, wrist_rotate: 0.0}
  kp: 17.0                                # N m/rad, the paper applies one PD to all actuated joints (§A4)
  kd: 0.4                                 # N m s/rad, idem
  torque_limit: {waist: 10.6, shoulder: 21.2, elbow: 21.2, forearm_roll: 10.6, wrist_angle: 10.6, wrist_rotate: 4.1}  # N m, stall torque at 12 V x servos per joint (§B2, §B7): XM540-W270 10.6 (x2 on shoulder, elbow), XM430-W350 4.1 on wrist_rotate
  # Joint dynamics beyond the PD and the torque clamp: one named set, `dynamics` picks it.
  #  - ideal (default): a small rotor inertia and the URDF's joint damping, as we read the paper's
  #    RaiSim joints (PD + torque clamp, no servo model). It is the only reading that reproduces the paper's aerial numbers: an open-loop
  #    search (scripts/reorientation_capacity.py --axis y, drop of 105 deg, 0.5 s) turns the body by
  #    53 deg (WX) / 56 deg (VX) with ideal joints, the paper 50 / 65; with the servo set 31 / 25.
  #  - servo: the Dynamixel servos as identified (robot-facts §B6/§B7): back-EMF damping
  #    stall torque / no-load speed and the reflected rotor inertia. Closer to the hardware,
  #    slower: `robot.arm.dynamics=servo`.
  dynamics: ideal
  dynamics_sets:
    ideal: {armature: 0.01, damping: 0.1}     # every arm joint: kg m^2 (small, keeps the float32 warp step within 1e-5 of C MuJoCo; 0.01 / 0.01 drifted 7e-3 on a VX wrist limit), N m s/rad (the URDF damping, §B6)
    servo:
      armature: {waist: 0.15, shoulder: 0.3, elbow: 0.3, forearm_roll: 0.15, wrist_angle: 0.15, wrist_rotate: 0.045}  # kg m^2, ~0.15 per XM540 (assumption scaled from ALOHA, §B7), doubled on dual-servo joints; XM430 0.045
      damping: {waist: 3.4, shoulder: 6.7, elbow: 6.7, forearm_roll: 3.4, wrist_angle: 3.4, wrist_rotate: 0.85}  # N m s/rad, servo back-EMF stall/no-load-speed: 3.4 per XM540, 0.85 XM430 (§B6/§B7)
  frictionloss: 0.1                       # N m, URDF/Menagerie baseline (§B6/§B7); ALOHA identified 1-2 on shoulder/elbow, so randomise 0-2
