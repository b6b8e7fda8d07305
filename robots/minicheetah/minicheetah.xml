<!--
  MIT Mini Cheetah, hand-written from ../shared/robot-facts.md (recommended set §A9).
  Primitive geoms only. Units SI, angles in radians.

  Frames (§A2): body x forward, y left, z up. Zero configuration = thigh and shank straight down.
  Hip and knee axes are (0, -1, 0) on every leg, so hip q > 0 swings the knee forward and
  knee q > 0 folds the shank (flexion); the stand is (abad, hip, knee) = (0, -0.8, 1.6) (§A7).
  Right legs (FR, HR) are the left legs mirrored in y: COM y, Ixy and Iyz negated (§A3, MIT
  flipAlongAxis(Y)). fullinertia order: Ixx Iyy Izz Ixy Ixz Iyz (kg m^2), about the COM, in the
  body-aligned link frame.

  Lumped inertials (MuJoCo has no rotor bodies; the rotors' reflected inertia is joint armature,
  applied from conf/robot/*.yaml by tailwarp.robots.assembly together with damping, frictionloss
  and the actuators):
    trunk  = body 3.3 kg + 4 abad rotors (0.055 kg at (+-0.125, +-0.049, 0), spin x)   -> 3.52 kg (§A3, §A9)
    abad   = abad link 0.54 kg + hip rotor (0.055 kg at (0, +-0.04, 0), spin y)        -> 0.595 kg
    thigh  = thigh 0.634 kg (MIT values rotated into the body-aligned frame, COM inboard)
             + knee rotor (0.055 kg at the hip joint, spin y)                          -> 0.689 kg
             Izz raised by 1e-4 so that A + B >= C holds (§A3 finding 1; MuJoCo rejects MIT's tensor)
    shank  = 0.064 kg, COM 0.061 below the knee (§A3)
  Parallel-axis sums computed from the §A3 table; docs/robots.md lists the arithmetic and
  tests/test_robots.py recomputes it.

  Collision bits (the one place they are explained is tailwarp/robots/assembly.py):
    1 floor, 2 trunk, 4 legs, 8 arm.  trunk and legs collide with floor and arm only.
-->
<mujoco model="minicheetah">
  <compiler angle="radian" autolimits="true"/>

  <default>
    <default class="mc">
      <joint type="hinge" limited="true"/>
      <geom contype="0" conaffinity="0" group="2" rgba="0.25 0.25 0.28 1"/>
      <default class="trunk_collision">
        <geom contype="2" conaffinity="9" group="0" rgba="0.75 0.1 0.1 1"/>
      </default>
      <default class="leg_collision">
        <geom contype="4" conaffinity="9" group="0" rgba="0.2 0.2 0.22 1"/>
        <default class="foot">
          <geom type="sphere" size="0.02" pos="0 0 -0.175" rgba="0.1 0.1 0.1 1"/>
        </default>
      </default>
      <default class="abad">
        <joint axis="1 0 0" range="-1.6 1.6"/>
      </default>
      <default class="hip">
        <joint axis="0 -1 0" range="-2.6 2.6"/>
      </default>
      <default class="knee">
        <joint axis="0 -1 0" range="-2.6 2.8"/>
      </default>
    </default>
  </default>

  <worldbody>
    <body name="trunk" pos="0 0 0.30" childclass="mc">
      <freejoint name="root"/>
      <!-- §A9: 3.52 kg, COM at the origin, diag(0.012033, 0.039772, 0.046771) -->
      <inertial pos="0 0 0" mass="3.52" diaginertia="0.0120332 0.0397725 0.0467707"/>
      <!-- §A9: collision box from the shell mesh bounding box 0.2755 x 0.197 x 0.0985 (§A1) -->
      <geom name="trunk" class="trunk_collision" type="box" size="0.138 0.099 0.049"/>
      <site name="imu" pos="0 0 0" size="0.01"/>
      <!-- default mount for the arm, centre of the top face; the robot config overrides pos/orientation -->
      <site name="arm_mount" pos="0 0 0.049" size="0.01"/>

      <!-- ===== FR (front right, side sign -1) ===== -->
      <body name="FR_abad" pos="0.19 -0.049 0">
        <joint name="FR_hip_abad" class="abad"/>
        <inertial pos="0 -0.0363698 0" mass="0.595"
                  fullinertia="4.14799e-4 6.23e-4 4.77799e-4 -5.8e-5 4.5e-7 -9.5e-7"/>
        <geom type="cylinder" size="0.042 0.032" quat="0.7071068 0 0.7071068 0"/>
        <body name="FR_thigh" pos="0 -0.062 0">
          <joint name="FR_hip" class="hip"/>
          <inertial pos="0 0.0147228 -0.0184035" mass="0.689"
                    fullinertia="2.0492e-3 2.18624e-3 5.53956e-4 -2.45e-4 -1.3e-5 1.76951e-5"/>
          <geom name="FR_thigh" class="leg_collision" type="capsule" size="0.018" fromto="0 0 0 0 0 -0.209"/>
          <body name="FR_shank" pos="0 0 -0.209">
            <joint name="FR_knee" class="knee"/>
            <inertial pos="0 0 -0.061" mass="0.064" diaginertia="2.45e-4 2.48e-4 6e-6"/>
            <geom name="FR_shank" class="leg_collision" type="capsule" size="0.011" fromto="0 0 0 0 0 -0.155"/>
            <geom name="FR_foot" class="foot"/>
          </body>
        </body>
      </body>

      <!-- ===== FL (front left, side sign +1) ===== -->
      <body name="FL_abad" pos="0.19 0.049 0">
        <joint name="FL_hip_abad" class="abad"/>
        <inertial pos="0 0.0363698 0" mass="0.595"
                  fullinertia="4.14799e-4 6.23e-4 4.77799e-4 5.8e-5 4.5e-7 9.5e-7"/>
        <geom type="cylinder" size="0.042 0.032" quat="0.7071068 0 0.7071068 0"/>
        <body name="FL_thigh" pos="0 0.062 0">
          <joint name="FL_hip" class="hip"/>
          <inertial pos="0 -0.0147228 -0.0184035" mass="0.689"
                    fullinertia="2.0492e-3 2.18624e-3 5.53956e-4 2.45e-4 -1.3e-5 -1.76951e-5"/>
          <geom name="FL_thigh" class="leg_collision" type="capsule" size="0.018" fromto="0 0 0 0 0 -0.209"/>
          <body name="FL_shank" pos="0 0 -0.209">
            <joint name="FL_knee" class="knee"/>
            <inertial pos="0 0 -0.061" mass="0.064" diaginertia="2.45e-4 2.48e-4 6e-6"/>
            <geom name="FL_shank" class="leg_collision" type="capsule" size="0.011" fromto="0 0 0 0 0 -0.155"/>
            <geom name="FL_foot" class="foot"/>
          </body>
        </body>
      </body>

      <!-- ===== HR (hind right, side sign -1) ===== -->
      <body name="HR_abad" pos="-0.19 -0.049 0">
        <joint name="HR_hip_abad" class="abad"/>
        <inertial pos="0 -0.0363698 0" mass="0.595"
                  fullinertia="4.14799e-4 6.23e-4 4.77799e-4 -5.8e-5 4.5e-7 -9.5e-7"/>
        <geom type="cylinder" size="0.042 0.032" quat="0.7071068 0 0.7071068 0"/>
        <body name="HR_thigh" pos="0 -0.062 0">
          <joint name="HR_hip" class="hip"/>
          <inertial pos="0 0.0147228 -0.0184035" mass="0.689"
                    fullinertia="2.0492e-3 2.18624e-3 5.53956e-4 -2.45e-4 -1.3e-5 1.76951e-5"/>
          <geom name="HR_thigh" class="leg_collision" type="capsule" size="0.018" fromto="0 0 0 0 0 -0.209"/>
          <body name="HR_shank" pos="0 0 -0.209">
            <joint name="HR_knee" class="knee"/>
            <inertial pos="0 0 -0.061" mass="0.064" diaginertia="2.45e-4 2.48e-4 6e-6"/>
            <geom name="HR_shank" class="leg_collision" type="capsule" size="0.011" fromto="0 0 0 0 0 -0.155"/>
            <geom name="HR_foot" class="foot"/>
          </body>
        </body>
      </body>

      <!-- ===== HL (hind left, side sign +1) ===== -->
      <body name="HL_abad" pos="-0.19 0.049 0">
        <joint name="HL_hip_abad" class="abad"/>
        <inertial pos="0 0.0363698 0" mass="0.595"
                  fullinertia="4.14799e-4 6.23e-4 4.77799e-4 5.8e-5 4.5e-7 9.5e-7"/>
        <geom type="cylinder" size="0.042 0.032" quat="0.7071068 0 0.7071068 0"/>
        <body name="HL_thigh" pos="0 0.062 0">
          <joint name="HL_hip" class="hip"/>
          <inertial pos="0 -0.0147228 -0.0184035" mass="0.689"
                    fullinertia="2.0492e-3 2.18624e-3 5.53956e-4 2.45e-4 -1.3e-5 -1.76951e-5"/>
          <geom name="HL_thigh" class="leg_collision" type="capsule" size="0.018" fromto="0 0 0 0 0 -0.209"/>
          <body name="HL_shank" pos="0 0 -0.209">
            <joint name="HL_knee" class="knee"/>
            <inertial pos="0 0 -0.061" mass="0.064" diaginertia="2.45e-4 2.48e-4 6e-6"/>
            <geom name="HL_shank" class="leg_collision" type="capsule" size="0.011" fromto="0 0 0 0 0 -0.155"/>
            <geom name="HL_foot" class="foot"/>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
</mujoco>
