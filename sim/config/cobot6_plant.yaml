# Plant of the 6-joint UR5e-class arm (models/cobot6), the "true" arm the simulated boards
# drive. Format: docs/simulation.md. Friction: LuGre with Stribeck, sliding level equal to the
# robot config's Coulomb (6 Nm on the 150 Nm joints, 1.5 Nm on the wrists), breakaway 1.4 x;
# motors as in the config (101:1, 12 A / 3 A); current sensors a 12-bit ADC over +-16 A and
# +-4 A; 14-bit motor encoders.
step_s: 1.0e-4          # 10 kHz
seed: 1

joint_defaults:
  friction:
    bristle_stiffness_nm_rad: 5.0e4
    bristle_damping_nms_rad: 100.0
    viscous_nms_rad: 3.0
    coulomb_nm: 6.0
    stiction_nm: 8.4
    stribeck_velocity_rad_s: 0.015
  motor:
    torque_constant_nm_a: 0.1238
    gear_ratio: 101.0
    current_limit_a: 12.0
    current_loop_time_constant_s: 1.0e-4
    rotor_inertia_kgm2: 1.0e-5
  current_sensor:       # 12-bit ADC over +-16 A
    lsb_a: 7.8125e-3
    noise_stddev_a: 0.012
    full_scale_counts: 2047
  encoder:              # 14-bit motor encoder behind the 101:1 gear
    counts_per_turn: 1654784

joints:
  - name: shoulder_pan_joint
  - name: shoulder_lift_joint
  - name: elbow_joint
  - name: wrist_1_joint
    friction: {coulomb_nm: 1.5, stiction_nm: 2.1, viscous_nms_rad: 0.8, bristle_damping_nms_rad: 25.0}
    motor: {torque_constant_nm_a: 0.0924, current_limit_a: 3.0, rotor_inertia_kgm2: 2.0e-6}
    current_sensor: {lsb_a: 1.953125e-3, noise_stddev_a: 0.003}
  - name: wrist_2_joint
    friction: {coulomb_nm: 1.5, stiction_nm: 2.1, viscous_nms_rad: 0.8, bristle_damping_nms_rad: 25.0}
    motor: {torque_constant_nm_a: 0.0924, current_limit_a: 3.0, rotor_inertia_kgm2: 2.0e-6}
    current_sensor: {lsb_a: 1.953125e-3, noise_stddev_a: 0.003}
  - name: wrist_3_joint
    friction: {coulomb_nm: 1.5, stiction_nm: 2.1, viscous_nms_rad: 0.8, bristle_damping_nms_rad: 25.0}
    motor: {torque_constant_nm_a: 0.0924, current_limit_a: 3.0, rotor_inertia_kgm2: 2.0e-6}
    current_sensor: {lsb_a: 1.953125e-3, noise_stddev_a: 0.003}

hand:                   # the operator grasps a handle 4 cm off the flange's axis and draws a square in 8 s
  link: 5
  point_in_link_m: [0.0, 0.04, 0.03]   # off the axis, so that the last joint feels the hand too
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
