# ltp project config for the 6-joint UR5e-class arm (models/cobot6/cobot6.urdf). Format: docs/host.md.
# The project's heavy-arm case: 150 Nm shoulder and elbow, 28 Nm wrists, so that every wire
# value is sized per joint (docs/protocol.md, "Wire scales"). Plausible values, no vendor data:
#   motors:   101:1 harmonic drives (UR's gear class); torque constants and current limits so
#             that Kt x 101 x I_max is the URDF's effort: 0.1238 Nm/A x 12 A (150.0 Nm) on the
#             shoulder and elbow, 0.0924 Nm/A x 3 A (28.0 Nm) on the wrists; rotors of 1e-5 and
#             2e-6 kg m^2 (reflected 0.102 and 0.020 kg m^2); a 14-bit motor encoder
#             (16384 x 101 counts per joint turn);
#   friction: seed 000's two-sigmoid model; Coulomb 6 Nm on the 150 Nm joints and 1.5 Nm on the
#             wrists (4-5 % of the rated torque, the harmonic-drive range the YuMi config also
#             uses), viscous 3 and 0.8 Nm s/rad; presliding and breakaway 1.4 x Coulomb as in
#             facts.md; equal to the simulated plant's (sim/config/cobot6_plant.yaml);
#   observer: seed 000's Kalman filter with the YuMi config's intensity ratios (natural
#             frequency 50 rad/s, damping 0.95 still, 0.80 moving).
urdf: cobot6.urdf
base: fixed
gravity_m_s2: [0.0, 0.0, -9.81]
board_tick_s: 0.001
host_cycle_s: 0.004
# Sized at the demo's working posture (elbow up, wrist down).
board: {sizing_posture_rad: [0.0, -1.2, 1.6, -1.97, -1.5708, 0.0]}
joints:
  shoulder_pan_joint:
    can_node_id: 1
    torque_constant_nm_per_a: 0.1238
    gear_ratio: 101
    rotor_inertia_kgm2: 1.0e-5
    current_limit_a: 12
    encoder_counts_per_rev: 1654784   # 14-bit motor encoder x 101
    friction: {model: two_sigmoid, coulomb_min_nm: -6.0, coulomb_max_nm: 6.0, sigmoid_slope_s_rad: 60.0, sigmoid_offset_rad_s: 0.01, viscous_nm_s_rad: 3.0, presliding: {stiffness_nm_rad: 5.0e4, breakaway_nm: 8.4, stribeck_velocity_rad_s: 0.015}}
    observer: {kind: kalman, process_noise_still: 4.0e-3, process_noise_moving: 1.4e-3, torque_noise: 6.25, measurement_noise: 1.0e-6, moving_threshold_rad_s: 0.02}
  shoulder_lift_joint:
    can_node_id: 2
    torque_constant_nm_per_a: 0.1238
    gear_ratio: 101
    rotor_inertia_kgm2: 1.0e-5
    current_limit_a: 12
    encoder_counts_per_rev: 1654784   # 14-bit motor encoder x 101
    friction: {model: two_sigmoid, coulomb_min_nm: -6.0, coulomb_max_nm: 6.0, sigmoid_slope_s_rad: 60.0, sigmoid_offset_rad_s: 0.01, viscous_nm_s_rad: 3.0, presliding: {stiffness_nm_rad: 5.0e4, breakaway_nm: 8.4, stribeck_velocity_rad_s: 0.015}}
    observer: {kind: kalman, process_noise_still: 4.0e-3, process_noise_moving: 1.4e-3, torque_noise: 6.25, measurement_noise: 1.0e-6, moving_threshold_rad_s: 0.02}
  elbow_joint:
    can_node_id: 3
    torque_constant_nm_per_a: 0.1238
    gear_ratio: 101
    rotor_inertia_kgm2: 1.0e-5
    current_limit_a: 12
    encoder_counts_per_rev: 1654784   # 14-bit motor encoder x 101
    friction: {model: two_sigmoid, coulomb_min_nm: -6.0, coulomb_max_nm: 6.0, sigmoid_slope_s_rad: 60.0, sigmoid_offset_rad_s: 0.01, viscous_nm_s_rad: 3.0, presliding: {stiffness_nm_rad: 5.0e4, breakaway_nm: 8.4, stribeck_velocity_rad_s: 0.015}}
    observer: {kind: kalman, process_noise_still: 4.0e-3, process_noise_moving: 1.4e-3, torque_noise: 6.25, measurement_noise: 1.0e-6, moving_threshold_rad_s: 0.02}
  wrist_1_joint:
    can_node_id: 4
    torque_constant_nm_per_a: 0.0924
    gear_ratio: 101
    rotor_inertia_kgm2: 2.0e-6
    current_limit_a: 3
    encoder_counts_per_rev: 1654784   # 14-bit motor encoder x 101
    friction: {model: two_sigmoid, coulomb_min_nm: -1.5, coulomb_max_nm: 1.5, sigmoid_slope_s_rad: 60.0, sigmoid_offset_rad_s: 0.01, viscous_nm_s_rad: 0.8, presliding: {stiffness_nm_rad: 5.0e4, breakaway_nm: 2.1, stribeck_velocity_rad_s: 0.015}}
    observer: {kind: kalman, process_noise_still: 4.0e-3, process_noise_moving: 1.4e-3, torque_noise: 6.25, measurement_noise: 1.0e-6, moving_threshold_rad_s: 0.02}
  wrist_2_joint:
    can_node_id: 5
    torque_constant_nm_per_a: 0.0924
    gear_ratio: 101
    rotor_inertia_kgm2: 2.0e-6
    current_limit_a: 3
    encoder_counts_per_rev: 1654784   # 14-bit motor encoder x 101
    friction: {model: two_sigmoid, coulomb_min_nm: -1.5, coulomb_max_nm: 1.5, sigmoid_slope_s_rad: 60.0, sigmoid_offset_rad_s: 0.01, viscous_nm_s_rad: 0.8, presliding: {stiffness_nm_rad: 5.0e4, breakaway_nm: 2.1, stribeck_velocity_rad_s: 0.015}}
    observer: {kind: kalman, process_noise_still: 4.0e-3, process_noise_moving: 1.4e-3, torque_noise: 6.25, measurement_noise: 1.0e-6, moving_threshold_rad_s: 0.02}
  wrist_3_joint:
    can_node_id: 6
    torque_constant_nm_per_a: 0.0924
    gear_ratio: 101
    rotor_inertia_kgm2: 2.0e-6
    current_limit_a: 3
    encoder_counts_per_rev: 1654784   # 14-bit motor encoder x 101
    friction: {model: two_sigmoid, coulomb_min_nm: -1.5, coulomb_max_nm: 1.5, sigmoid_slope_s_rad: 60.0, sigmoid_offset_rad_s: 0.01, viscous_nm_s_rad: 0.8, presliding: {stiffness_nm_rad: 5.0e4, breakaway_nm: 2.1, stribeck_velocity_rad_s: 0.015}}
    observer: {kind: kalman, process_noise_still: 4.0e-3, process_noise_moving: 1.4e-3, torque_noise: 6.25, measurement_noise: 1.0e-6, moving_threshold_rad_s: 0.02}
