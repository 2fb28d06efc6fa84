<?xml version="1.0"?>
<!-- A 6-joint collaborative arm of the UR5e class for ltp: the project's test of a heavy arm
     (150 Nm shoulder and elbow, 28 Nm wrists, 101:1 harmonic drives). Kinematics: Universal
     Robots' published UR5e DH parameters (d1 0.1625, a2 -0.425, a3 -0.3922, d4 0.1333,
     d5 0.0997, d6 0.0996 m), written in the z-axis-per-joint form of ROS's ur_description.
     Masses: UR's published UR5e link masses (3.761, 8.058, 2.846, 1.37, 1.3, 0.365 kg).
     Centres of mass and inertias are plausible, not published: the upper arm and forearm as
     uniform rods along their a-offsets (I = m L^2 / 12 across, a tenth of it along), the
     shoulder and wrist links as short cylinders. Limits: UR5e's +-2 pi on every joint
     (shoulder lift kept to -pi..0 here, the arm above its base), 180 deg/s, and its published
     torque limits 150 / 150 / 150 / 28 / 28 / 28 Nm. -->
<robot name="cobot6">
  <link name="base_link"/>
  <link name="shoulder_link">
    <inertial>
      <origin xyz="0.0 -0.02 0.0" rpy="0 0 0"/>
      <mass value="3.761"/>
      <inertia ixx="0.0103" ixy="0.0" ixz="0.0" iyy="0.0103" iyz="0.0" izz="0.0067"/>
    </inertial>
  </link>
  <joint name="shoulder_pan_joint" type="revolute">
    <origin xyz="0.0 0.0 0.1625" rpy="0 0 0"/>
    <parent link="base_link"/>
    <child link="shoulder_link"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307" upper="6.283185307" velocity="3.14159265359" effort="150.0"/>
  </joint>
  <link name="upper_arm_link">
    <inertial>
      <origin xyz="-0.2125 0.0 0.138" rpy="0 0 0"/>
      <mass value="8.058"/>
      <!-- a rod of 0.425 m along x: m L^2 / 12 = 0.1213 across, 0.0121 along -->
      <inertia ixx="0.0121" ixy="0.0" ixz="0.0" iyy="0.1213" iyz="0.0" izz="0.1213"/>
    </inertial>
  </link>
  <joint name="shoulder_lift_joint" type="revolute">
    <origin xyz="0.0 0.0 0.0" rpy="1.570796326795 0 0"/>
    <parent link="shoulder_link"/>
    <child link="upper_arm_link"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.14159265359" upper="0.0" velocity="3.14159265359" effort="150.0"/>
  </joint>
  <link name="forearm_link">
    <inertial>
      <origin xyz="-0.196 0.0 0.007" rpy="0 0 0"/>
      <mass value="2.846"/>
      <!-- a rod of 0.392 m along x: 0.0365 across, 0.0037 along -->
      <inertia ixx="0.0037" ixy="0.0" ixz="0.0" iyy="0.0365" iyz="0.0" izz="0.0365"/>
    </inertial>
  </link>
  <joint name="elbow_joint" type="revolute">
    <origin xyz="-0.425 0.0 0.0" rpy="0 0 0"/>
    <parent link="upper_arm_link"/>
    <child link="forearm_link"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.14159265359" upper="3.14159265359" velocity="3.14159265359" effort="150.0"/>
  </joint>
  <link name="wrist_1_link">
    <inertial>
      <origin xyz="0.0 -0.01 0.0" rpy="0 0 0"/>
      <mass value="1.37"/>
      <inertia ixx="0.0021" ixy="0.0" ixz="0.0" iyy="0.0021" iyz="0.0" izz="0.0016"/>
    </inertial>
  </link>
  <joint name="wrist_1_joint" type="revolute">
    <origin xyz="-0.3922 0.0 0.1333" rpy="0 0 0"/>
    <parent link="forearm_link"/>
    <child link="wrist_1_link"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307" upper="6.283185307" velocity="3.14159265359" effort="28.0"/>
  </joint>
  <link name="wrist_2_link">
    <inertial>
      <origin xyz="0.0 0.01 0.0" rpy="0 0 0"/>
      <mass value="1.3"/>
      <inertia ixx="0.0020" ixy="0.0" ixz="0.0" iyy="0.0020" iyz="0.0" izz="0.0015"/>
    </inertial>
  </link>
  <joint name="wrist_2_joint" type="revolute">
    <origin xyz="0.0 -0.0997 0.0" rpy="1.570796326795 0 0"/>
    <parent link="wrist_1_link"/>
    <child link="wrist_2_link"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307" upper="6.283185307" velocity="3.14159265359" effort="28.0"/>
  </joint>
  <link name="wrist_3_link">
    <inertial>
      <origin xyz="0.0 0.0 -0.02" rpy="0 0 0"/>
      <mass value="0.365"/>
      <inertia ixx="0.00026" ixy="0.0" ixz="0.0" iyy="0.00026" iyz="0.0" izz="0.00033"/>
    </inertial>
  </link>
  <joint name="wrist_3_joint" type="revolute">
    <origin xyz="0.0 0.0996 0.0" rpy="-1.570796326795 0 0"/>
    <parent link="wrist_2_link"/>
    <child link="wrist_3_link"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307" upper="6.283185307" velocity="3.14159265359" effort="28.0"/>
  </joint>
</robot>
