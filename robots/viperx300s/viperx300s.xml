<!--
  Trossen ViperX 300 6DOF (vx300s), hand-written from ../shared/robot-facts.md (recommended set §B7).
  Primitive geoms only. Units SI, angles in radians. Loads on its own as a fixed-base arm;
  tailwarp.robots.assembly attaches it (MjSpec attach, prefix "arm_") to the Mini Cheetah's
  arm_mount site, scales its masses to the configured total, and applies joint armature, damping,
  frictionloss and the actuators from conf/robot/viperx.yaml.

  Kinematics: joint origins and axes §B3 (URDF S20 = Menagerie S23 = drawings S22).
  Inertials: §B4, URDF values re-expressed in the link frame about the COM
             (fullinertia order Ixx Iyy Izz Ixy Ixz Iyz, kg m^2). The URDF dummy frames
             (1 g and 1e-4 kg m^2 each) are dropped (§B7).
  gripper_link is the fused gripper: gripper_link 0.097666 kg + gripper_prop 0.008009 kg at
             x 0.0485 + gripper_bar 0.150986 kg at x 0.042825 + 2 fingers 0.034796 kg at
             (0.0687, +-0.021, 0) (closed, the lower slide limit), offsets from the URDF fixed
             joints (ee_arm 0.042825, gripper 0.005675, ee_bar 0.025875). Parallel-axis sum in
             docs/robots.md, recomputed in tests/test_robots.py. No finger or gripper joints.
  Joint ranges: firmware/URDF §B5 (shoulder -1.85005/1.25664, wrist_angle up to 2.23402; the
             docs table disagrees, the firmware is what the servos enforce).
  Collision shapes: assumption (no source gives shell dimensions); capsules and boxes that
             enclose the joint-to-joint segments. Collision bits: 8 = arm (see assembly.py).
  Sum of link masses here: 3.738939 kg (URDF sum 3.742 kg less the 3 g of dummy frames).
-->
<mujoco model="viperx300s">
  <compiler angle="radian" autolimits="true"/>

  <default>
    <default class="vx">
      <joint type="hinge" limited="true"/>
      <geom contype="8" conaffinity="7" group="0" rgba="0.12 0.12 0.12 1"/>
      <site group="3" size="0.008"/>
    </default>
  </default>

  <worldbody>
    <body name="base_link" childclass="vx">
      <inertial pos="-0.0534774 -0.000563 0.0205961" mass="0.969034"
                fullinertia="1.700e-3 6.024e-3 7.162e-3 -4.71e-5 8.42e-5 3.9e-6"/>
      <geom name="base" type="box" pos="-0.04 0 0.035" size="0.07 0.05 0.035"/>
      <body name="shoulder_link" pos="0 0 0.079">
        <joint name="waist" axis="0 0 1" range="-3.14158 3.14158"/>
        <inertial pos="0.000259 -3.4e-6 0.0116129" mass="0.798614"
                  fullinertia="1.138e-3 9.388e-4 1.201e-3 0 -5.96e-6 0"/>
        <geom name="shoulder" type="cylinder" pos="0 0 0.022" size="0.04 0.022"/>
        <body name="upper_arm_link" pos="0 0 0.04805">
          <joint name="shoulder" axis="0 1 0" range="-1.85005 1.25664"/>
          <inertial pos="0.0206949 0 0.226459" mass="0.792592"
                    fullinertia="8.937e-3 8.925e-3 9.357e-4 0 -1.201e-3 0"/>
          <geom name="upper_arm" type="capsule" size="0.027" fromto="0 0 0 0.05955 0 0.30"/>
          <body name="upper_forearm_link" pos="0.05955 0 0.30">
            <joint name="elbow" axis="0 1 0" range="-1.76278 1.60570"/>
            <inertial pos="0.105723 0 0" mass="0.322228"
                      fullinertia="1.524e-4 1.342e-3 1.441e-3 -1.88e-5 -8.4e-6 1.3e-6"/>
            <geom name="upper_forearm" type="capsule" size="0.024" fromto="0 0 0 0.20 0 0"/>
            <body name="lower_forearm_link" pos="0.20 0 0">
              <joint name="forearm_roll" axis="1 0 0" range="-3.14158 3.14158"/>
              <inertial pos="0.0513477 0.0068046 0" mass="0.414823"
                        fullinertia="1.753e-4 5.269e-4 5.911e-4 8.53e-5 0 0"/>
              <geom name="lower_forearm" type="capsule" size="0.024" fromto="0 0 0 0.10 0 0"/>
              <body name="wrist_link" pos="0.10 0 0">
                <joint name="wrist_angle" axis="0 1 0" range="-1.86750 2.23402"/>
                <inertial pos="0.046743 -7.7e-6 0.010565" mass="0.115395"
                          fullinertia="4.514e-5 4.631e-5 5.270e-5 0 -4.2e-6 0"/>
                <geom name="wrist" type="capsule" size="0.021" fromto="0 0 0 0.069744 0 0"/>
                <body name="gripper_link" pos="0.069744 0 0">
                  <joint name="wrist_rotate" axis="1 0 0" range="-3.14158 3.14158"/>
                  <inertial pos="0.0494513 -1.85e-7 0.00309036" mass="0.326253"
                            fullinertia="4.07517e-4 3.33858e-4 5.38459e-4 0 2.7757e-5 7.89766e-7"/>
                  <geom name="gripper" type="box" pos="0.058 0 0.004" size="0.052 0.036 0.028"/>
                  <!-- ee_gripper of the URDF: 0.042825 + 0.025875 + 0.0385 from gripper_link (§B3) -->
                  <site name="ee" pos="0.1072 0 0"/>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
</mujoco>
