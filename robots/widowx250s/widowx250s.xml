<!--
  Trossen WidowX 250 6DOF (wx250s), hand-written from ../shared/robot-facts.md (recommended set §B7).
  Primitive geoms only. Units SI, angles in radians. Loads on its own as a fixed-base arm;
  tailwarp.robots.assembly attaches it (MjSpec attach, prefix "arm_") to the Mini Cheetah's
  arm_mount site, scales its masses to the configured total, and applies joint armature, damping,
  frictionloss and the actuators from conf/robot/widowx.yaml.

  Kinematics: joint origins and axes §B3 (URDF S20 = Menagerie S23 = drawings S22).
  Inertials: §B4, URDF values re-expressed in the link frame about the COM
             (fullinertia order Ixx Iyy Izz Ixy Ixz Iyz, kg m^2). The URDF dummy frames
             (ee_arm, fingers_link, ee_gripper, 1 g and 1e-3 kg m^2 each) are dropped (§B7).
  gripper_link is the fused gripper: gripper_link 0.072885 kg + gripper_prop 0.00434 kg at
             x 0.0485 + gripper_bar 0.034199 kg at x 0.043 + 2 fingers 0.016246 kg at
             (0.066, +-0.015, 0) (closed, the lower slide limit), offsets from the URDF fixed
             joints (ee_arm 0.043, gripper 0.0055, ee_bar 0.023). Parallel-axis sum in
             docs/robots.md, recomputed in tests/test_robots.py. No finger or gripper joints.
  Joint ranges: firmware/URDF §B5.
  Collision shapes: assumption (no source gives shell dimensions); capsules and boxes that
             enclose the joint-to-joint segments. Collision bits: 8 = arm; the arm collides
             with the floor (1), trunk (2) and legs (4), not with itself (see assembly.py).
  Sum of link masses here: 2.134879 kg (URDF sum 2.138 kg less the 3 g of dummy frames).
-->
<mujoco model="widowx250s">
  <compiler angle="radian" autolimits="true"/>

  <default>
    <default class="wx">
      <joint type="hinge" limited="true"/>
      <geom contype="8" conaffinity="7" group="0" rgba="0.12 0.12 0.12 1"/>
      <site group="3" size="0.008"/>
    </default>
  </default>

  <worldbody>
    <body name="base_link" childclass="wx">
      <inertial pos="-0.0380446 0.000614 0.0193354" mass="0.538736"
                fullinertia="6.921e-4 2.115e-3 2.524e-3 1.635e-5 -4.642e-5 7.0e-7"/>
      <geom name="base" type="box" pos="-0.03 0 0.032" size="0.06 0.045 0.032"/>
      <body name="shoulder_link" pos="0 0 0.072">
        <joint name="waist" axis="0 0 1" range="-3.14158 3.14158"/>
        <inertial pos="2.23e-5 4.15e-5 0.0066287" mass="0.480879"
                  fullinertia="5.557e-4 3.790e-4 5.889e-4 0 -1.22e-6 -3.6e-7"/>
        <geom name="shoulder" type="cylinder" pos="0 0 0.018" size="0.035 0.018"/>
        <body name="upper_arm_link" pos="0 0 0.03865">
          <joint name="shoulder" axis="0 1 0" range="-1.88496 1.98968"/>
          <inertial pos="0.0171605 2.7e-7 0.191323" mass="0.430811"
                    fullinertia="3.587e-3 3.463e-3 4.566e-4 0 -4.272e-4 0"/>
          <geom name="upper_arm" type="capsule" size="0.022" fromto="0 0 0 0.04975 0 0.25"/>
          <body name="upper_forearm_link" pos="0.04975 0 0.25">
            <joint name="elbow" axis="0 1 0" range="-2.14675 1.60570"/>
            <inertial pos="0.107963 0.000116 0" mass="0.234589"
                      fullinertia="3.971e-5 8.878e-4 8.880e-4 2.35e-6 0 0"/>
            <geom name="upper_forearm" type="capsule" size="0.02" fromto="0 0 0 0.175 0 0"/>
            <body name="lower_forearm_link" pos="0.175 0 0">
              <joint name="forearm_roll" axis="1 0 0" range="-3.14158 3.14158"/>
              <inertial pos="0.0374395 0.0052225 0" mass="0.220991"
                        fullinertia="6.369e-5 1.677e-4 1.834e-4 2.292e-5 0 0"/>
              <geom name="lower_forearm" type="capsule" size="0.02" fromto="0 0 0 0.075 0 0"/>
              <body name="wrist_link" pos="0.075 0 0">
                <joint name="wrist_angle" axis="0 1 0" range="-1.74533 2.14675"/>
                <inertial pos="0.04236 -1.07e-5 0.010577" mass="0.084957"
                          fullinertia="2.822e-5 3.082e-5 3.152e-5 0 -2.55e-6 0"/>
                <geom name="wrist" type="capsule" size="0.018" fromto="0 0 0 0.065 0 0"/>
                <body name="gripper_link" pos="0.065 0 0">
                  <joint name="wrist_rotate" axis="1 0 0" range="-3.14158 3.14158"/>
                  <inertial pos="0.0429831 2.65e-7 0.00695889" mass="0.143916"
                            fullinertia="6.16782e-5 1.26899e-4 1.41431e-4 0 1.7069e-5 3.19922e-7"/>
                  <geom name="gripper" type="box" pos="0.05 0 0.004" size="0.045 0.03 0.024"/>
                  <!-- ee_gripper of the URDF: 0.043 + 0.023 + 0.027575 from gripper_link (§B3) -->
                  <site name="ee" pos="0.093575 0 0"/>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
</mujoco>
