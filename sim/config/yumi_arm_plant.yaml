# Plant of one ABB YuMi arm (models/yumi_arm), the "true" arm the simulated boards drive.
# Every value is in the unit its key ends with; the format is in docs/simulation.md.
#
# Friction (LuGre with Stribeck): sliding friction Fc equal to the robot config's identified
# two-sigmoid Coulomb level (the host's model is a good identification), breakaway Fs = 1.4 Fc
# and vs = 0.015 rad/s (facts.md: 1.3..1.5 and 0.01..0.02 rad/s for harmonic drives), viscous
# as identified. So the boards' feedforward (80 % of the model) leaves the stiction the model
# does not have and 20 % of the sliding friction to the operator, as on the paper's robot.
# Motors: the robot config's torque constants, gear 100, current limits from the URDF efforts
# (36, 36, 24, 24, 8, 8, 4 Nm). Rotor inertia 2e-7 kg m^2 (0.002 kg m^2 at the joint): not in
# the host's model, an unmodelled term of the observers like on a robot.
step_s: 1.0e-4          # 10 kHz
seed: 1

joint_defaults:
  friction:
    bristle_stiffness_nm_rad: 1.0e4
    bristle_damping_nms_rad: 20.0
    viscous_nms_rad: 0.5
    coulomb_nm: 1.0
    stiction_nm: 1.4
    stribeck_velocity_rad_s: 0.015
  motor:
    torque_constant_nm_a: 0.12
    gear_ratio: 100.0
    current_limit_a: 3.0
    current_loop_time_constant_s: 1.0e-4
    rotor_inertia_kgm2: 2.0e-7
  current_sensor:       # 12-bit ADC over +-4 A
    lsb_a: 1.953125e-3
    noise_stddev_a: 0.003
    full_scale_counts: 2047
  encoder:              # 14-bit motor encoder behind the 100:1 gear
    counts_per_turn: 1638400

joints:
  - name: yumi_joint_1
    friction: {coulomb_nm: 1.2, stiction_nm: 1.68, viscous_nms_rad: 0.8}
  - name: yumi_joint_2
    friction: {coulomb_nm: 1.2, stiction_nm: 1.68, viscous_nms_rad: 0.8}
  - name: yumi_joint_7
    friction: {coulomb_nm: 0.8, stiction_nm: 1.12, viscous_nms_rad: 0.5}
    motor: {torque_constant_nm_a: 0.08}
  - name: yumi_joint_3
    friction: {coulomb_nm: 0.8, stiction_nm: 1.12, viscous_nms_rad: 0.5}
    motor: {torque_constant_nm_a: 0.08}
  - name: yumi_joint_4
    friction: {coulomb_nm: 0.35, stiction_nm: 0.49, viscous_nms_rad: 0.15}
    motor: {torque_constant_nm_a: 0.04, current_limit_a: 2.0}
  - name: yumi_joint_5
    friction: {coulomb_nm: 0.35, stiction_nm: 0.49, viscous_nms_rad: 0.15}
    motor: {torque_constant_nm_a: 0.04, current_limit_a: 2.0}
  - name: yumi_joint_6
    friction: {coulomb_nm: 0.2, stiction_nm: 0.28, viscous_nms_rad: 0.08}
    motor: {torque_constant_nm_a: 0.04, current_limit_a: 1.0}

hand:                   # the operator grasps the flange and draws a square in 8 s
  link: 6
  point_in_link_m: [0.0, 0.0, 0.007]
  mode: path
  stiffness_n_m: 300.0
  damping_ns_m: 10.0
  relative_to_start: true
  waypoints:
    - {time_s: 0.0, position_m: [0.0, 0.0, 0.0]}
    - {time_s: 0.5, position_m: [0.0, 0.0, 0.0]}
    - {time_s: 2.5, position_m: [0.08, 0.0, 0.0]}
    - {time_s: 4.5, position_m: [0.08, 0.08, 0.0]}
    - {time_s: 6.5, position_m: [0.0, 0.08, 0.0]}
    - {time_s: 8.5, position_m: [0.0, 0.0, 0.0]}
