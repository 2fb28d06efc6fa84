<?xml version="1.0"?>
<!-- One wrist joint on a bench (seed 000's figures 3 and 4 are single-joint experiments): a
     vertical axis, so gravity makes no torque, and a 0.5 kg arm; the operator pushes at 0.1 m. -->
<robot name="wrist_bench">
  <link name="bench"/>
  <link name="wrist_link">
    <inertial>
      <origin xyz="0.05 0.0 0.0" rpy="0 0 0"/>
      <mass value="0.5"/>
      <inertia ixx="0.0002" ixy="0.0" ixz="0.0" iyy="0.0006" iyz="0.0" izz="0.0006"/>
    </inertial>
  </link>
  <joint name="wrist" type="revolute">
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <parent link="bench"/>
    <child link="wrist_link"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.0" upper="3.0" velocity="6.98" effort="4.0"/>
  </joint>
</robot>
