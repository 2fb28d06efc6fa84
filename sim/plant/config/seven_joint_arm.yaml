# Plant of a 7-joint arm with harmonic drives (the YuMi-like default of the simulator).
# Every value is in the unit its key ends with. Sources and reasoning: docs/simulation.md.
step_s: 1.0e-4          # 10 kHz
seed: 1

joint_defaults:
  friction:             # LuGre; Fs/Fc = 1.4 and vs = 0.015 rad/s as facts.md suggests
    bristle_stiffness_nm_rad: 1.0e4   # presliding: Fs / sigma0 = 0.14 mrad
    bristle_damping_nms_rad: 40.0
    viscous_nms_rad: 0.5
    coulomb_nm: 1.0
    stiction_nm: 1.4
    stribeck_velocity_rad_s: 0.015
  motor:
    torque_constant_nm_a: 0.05
    gear_ratio: 100.0
    current_limit_a: 4.0
    current_loop_time_constant_s: 1.0e-4
    rotor_inertia_kgm2: 1.0e-6
  current_sensor:       # 12-bit ADC over +-8 A
    lsb_a: 3.90625e-3
    noise_stddev_a: 0.01
    full_scale_counts: 2047
  encoder:              # 14-bit motor encoder behind the 100:1 gear
    counts_per_turn: 1638400

joints:
  - name: shoulder_1
    friction: {coulomb_nm: 2.0, stiction_nm: 2.8, viscous_nms_rad: 1.0}
    motor: {current_limit_a: 8.0}
  - name: shoulder_2
    friction: {coulomb_nm: 2.0, stiction_nm: 2.8, viscous_nms_rad: 1.0}
    motor: {current_limit_a: 8.0}
  - name: upper_arm
    friction: {coulomb_nm: 1.5, stiction_nm: 2.1, viscous_nms_rad: 0.8}
  - name: elbow
    friction: {coulomb_nm: 1.5, stiction_nm: 2.1, viscous_nms_rad: 0.8}
  - name: forearm
  - name: wrist_1
    friction: {coulomb_nm: 0.5, stiction_nm: 0.7, viscous_nms_rad: 0.2}
  - name: wrist_2
    friction: {coulomb_nm: 0.5, stiction_nm: 0.7, viscous_nms_rad: 0.2}

hand:                   # the operator grasps the flange and draws a small square
  link: 6
  point_in_link_m: [0.0, 0.0, 0.05]
  mode: path
  stiffness_n_m: 400.0
  damping_ns_m: 20.0
  relative_to_start: true
  waypoints:
    - {time_s: 0.0, position_m: [0.0, 0.0, 0.0]}
    - {time_s: 2.0, position_m: [0.10, 0.0, 0.0]}
    - {time_s: 4.0, position_m: [0.10, 0.10, 0.0]}
    - {time_s: 6.0, position_m: [0.0, 0.10, 0.0]}
    - {time_s: 8.0, position_m: [0.0, 0.0, 0.0]}

walls:
  - link: 6
    point_in_link_m: [0.0, 0.0, 0.05]
    normal: [0.0, 0.0, 1.0]   # a table top at z = 0.05 m
    offset_m: 0.05
    stiffness_n_m: 1.0e5
    damping_ns_m: 200.0
