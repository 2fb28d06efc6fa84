# The simulated arm of the daemon's VM test (tests/vm/daemon_vcan.sh): the simulator's YuMi
# plant (sim/config/yumi_arm_plant.yaml: friction, motors, sensors matched to
# models/yumi_arm) with
#   - a 1 kHz plant step (the boards' tick) instead of 10 kHz: the VM emulates the processor in
#     software and the arm has to keep up with the wall clock there (the 7-joint arm measured
#     natively on the loaded 2-core build machine: 31x real time at 1 kHz, 6.7x at 5 kHz, 2.3x
#     at 10 kHz; ltp-joint-sim --bench);
#   - an operator hand that pushes the flange for about a second and lets go (force profile), so
#     that nothing holds the arm during the replay.
# The hand's times are from the start of ltp-joint-sim, shifted by its --hand-delay.
step_s: 1.0e-3          # 1 kHz (the board tick)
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

hand:                   # pushes the flange sideways for about 1 s, then lets go
  link: 6
  point_in_link_m: [0.0, 0.0, 0.05]
  mode: force_profile
  waypoints:
    - {time_s: 0.0, force_n: [0.0, 0.0, 0.0]}
    - {time_s: 0.2, force_n: [0.0, 6.0, 0.0]}
    - {time_s: 1.0, force_n: [0.0, 6.0, 0.0]}
    - {time_s: 1.2, force_n: [0.0, 0.0, 0.0]}
