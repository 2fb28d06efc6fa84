<?xml version="1.0"?>
<!-- Seed 001's air-floating robot: a base floating on air bearings in the horizontal x-y plane
     (free in x, y and yaw; declared in air_floating_planar.yaml) carrying a planar 3-joint arm
     whose joints all turn about the vertical z axis.
     The paper's Table 1 is partly unreadable; the readable figures (0.100, 0.259, 0.416) do not
     say which row they belong to. Plausible values, chosen to be consistent with a table-top
     air-bearing robot of that kind:
       base: 12 kg, 0.5 m x 0.5 m square plate, yaw inertia m (a^2 + b^2) / 12 = 0.5 kg m^2,
             arm mounted at its front edge (0.25 m along x);
       links 1 and 2: 0.259 m long, 0.8 kg; link 3: 0.100 m, 0.4 kg; slender rods, centre of
             mass at mid-length, solid rods of 20 mm radius: m (3 r^2 + L^2) / 12 across,
             m r^2 / 2 along the rod.
     Limits: joint range +-150 deg, 2 rad/s (Maxon EC-max22 with 19:1 gear: about 4.5 rad/s at
     the output unloaded), torque 1.0 Nm. -->
<robot name="air_floating_planar">
  <link name="base">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="12.0"/>
      <inertia ixx="0.25" ixy="0" ixz="0" iyy="0.25" iyz="0" izz="0.5"/>
    </inertial>
  </link>
  <link name="link1">
    <inertial>
      <origin xyz="0.1295 0 0" rpy="0 0 0"/>
      <mass value="0.8"/>
      <inertia ixx="0.00016" ixy="0" ixz="0" iyy="0.004552" iyz="0" izz="0.004552"/>
    </inertial>
  </link>
  <joint name="joint1" type="revolute">
    <origin xyz="0.25 0 0" rpy="0 0 0"/>
    <parent link="base"/>
    <child link="link1"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.618" upper="2.618" velocity="2.0" effort="1.0"/>
  </joint>
  <link name="link2">
    <inertial>
      <origin xyz="0.1295 0 0" rpy="0 0 0"/>
      <mass value="0.8"/>
      <inertia ixx="0.00016" ixy="0" ixz="0" iyy="0.004552" iyz="0" izz="0.004552"/>
    </inertial>
  </link>
  <joint name="joint2" type="revolute">
    <origin xyz="0.259 0 0" rpy="0 0 0"/>
    <parent link="link1"/>
    <child link="link2"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.618" upper="2.618" velocity="2.0" effort="1.0"/>
  </joint>
  <link name="link3">
    <inertial>
      <origin xyz="0.05 0 0" rpy="0 0 0"/>
      <mass value="0.4"/>
      <inertia ixx="0.00008" ixy="0" ixz="0" iyy="0.000373" iyz="0" izz="0.000373"/>
    </inertial>
  </link>
  <joint name="joint3" type="revolute">
    <origin xyz="0.259 0 0" rpy="0 0 0"/>
    <parent link="link2"/>
    <child link="link3"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.618" upper="2.618" velocity="2.0" effort="1.0"/>
  </joint>
  <link name="end_point"/>
  <joint name="end_point_joint" type="fixed">
    <origin xyz="0.1 0 0" rpy="0 0 0"/>
    <parent link="link3"/>
    <child link="end_point"/>
  </joint>
</robot>
