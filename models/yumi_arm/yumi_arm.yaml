# ltp project config for one ABB YuMi IRB 14000 arm (seed 000's robot). Format: docs/host.md.
# Sources: ABB publishes no motor or friction data. Plausible values:
#   friction: seed 000's two-sigmoid model, eqs. (6)-(7), Coulomb levels about 1 Nm on the
#             shoulder, a few tenths on the wrist (harmonic drives stick: KUKA LWR joint 1 has
#             11.6 Nm Coulomb, the Panda's sensor-side friction is under 1.3 Nm; a small arm sits
#             in between), sigmoid slope A = 60 s/rad, half width B = 0.01 rad/s;
#   motors:   gear 100 (harmonic drive), torque constants scaled to the torque limits, rotors of
#             2e-7 kg m^2 (small servo motor class; the simulated plant's motors have the same);
#             current limits 3 A (shoulder, elbow), 2 A and 1 A (wrist) and a 14-bit encoder on
#             each motor (16384 x 100 counts per joint turn), the simulated plant's drives;
#   presliding: the bristle the boards' observers model while a joint sticks (docs/firmware.md):
#             stiffness 1e4 Nm/rad (the Coulomb level within about 1e-4 rad), breakaway 1.4 x
#             Coulomb within 0.015 rad/s (facts.md's ranges for harmonic drives). These equal the
#             simulated plant's LuGre values (sim/config/yumi_arm_plant.yaml): an identification
#             as good as can be; docs/results.md measures the estimate with them off by 2x;
#   observer: seed 000's Kalman filter, two friction-uncertainty levels (still / moving), the
#             moving threshold at 0.02 rad/s. Only the ratios of the intensities set the
#             stationary gains: natural frequency (Q_tau / R)^(1/4) = 70.7 rad/s (docs/host.md,
#             "Observer design"); the host designs it at most a fifth of the boards' velocity
#             estimate, so boards at this config's 1 kHz tick (250 rad/s) run 50 rad/s, the
#             demo's 4 kHz boards 70.7 (docs/results.md, issue 12); the absolute values are
#             not measured noise intensities
#   CAN node ids 1..7 in chain order (ABB joints 1, 2, 7, 3, 4, 5, 6).
urdf: yumi_arm.urdf
base: fixed
gravity_m_s2: [0.0, 0.0, -9.81]
board_tick_s: 0.001
host_cycle_s: 0.004   # YuMi's external research interface (seed 000) runs at 250 Hz
# The boards' tuning (docs/host.md): the PD gains ltpd downloads are sized at the demo's working
# posture (kp = M_ii w^2 with the links' M_ii there and the rotor's N^2 J_rotor).
board: {sizing_posture_rad: [0.0, -0.6, 0.0, 0.5, 0.0, 0.6, 0.0]}
joints:
  yumi_joint_1:
    can_node_id: 1
    torque_constant_nm_per_a: 0.12
    gear_ratio: 100
    rotor_inertia_kgm2: 2.0e-7   # reflects 100^2 x 2e-7 = 0.002 kg m^2
    current_limit_a: 3
    encoder_counts_per_rev: 1638400   # 14-bit motor encoder x 100
    friction: {model: two_sigmoid, coulomb_min_nm: -1.2, coulomb_max_nm: 1.2, sigmoid_slope_s_rad: 60.0, sigmoid_offset_rad_s: 0.01, viscous_nm_s_rad: 0.8, presliding: {stiffness_nm_rad: 1.0e4, breakaway_nm: 1.68, stribeck_velocity_rad_s: 0.015}}
    observer: {kind: kalman, process_noise_still: 4.0e-3, process_noise_moving: 1.4e-3, torque_noise: 25.0, measurement_noise: 1.0e-6, moving_threshold_rad_s: 0.02}
  yumi_joint_2:
    can_node_id: 2
    torque_constant_nm_per_a: 0.12
    gear_ratio: 100
    rotor_inertia_kgm2: 2.0e-7   # reflects 100^2 x 2e-7 = 0.002 kg m^2
    current_limit_a: 3
    encoder_counts_per_rev: 1638400   # 14-bit motor encoder x 100
    friction: {model: two_sigmoid, coulomb_min_nm: -1.2, coulomb_max_nm: 1.2, sigmoid_slope_s_rad: 60.0, sigmoid_offset_rad_s: 0.01, viscous_nm_s_rad: 0.8, presliding: {stiffness_nm_rad: 1.0e4, breakaway_nm: 1.68, stribeck_velocity_rad_s: 0.015}}
    observer: {kind: kalman, process_noise_still: 4.0e-3, process_noise_moving: 1.4e-3, torque_noise: 25.0, measurement_noise: 1.0e-6, moving_threshold_rad_s: 0.02}
  yumi_joint_7:
    can_node_id: 3
    torque_constant_nm_per_a: 0.08
    gear_ratio: 100
    rotor_inertia_kgm2: 2.0e-7   # reflects 100^2 x 2e-7 = 0.002 kg m^2
    current_limit_a: 3
    encoder_counts_per_rev: 1638400   # 14-bit motor encoder x 100
    friction: {model: two_sigmoid, coulomb_min_nm: -0.8, coulomb_max_nm: 0.8, sigmoid_slope_s_rad: 60.0, sigmoid_offset_rad_s: 0.01, viscous_nm_s_rad: 0.5, presliding: {stiffness_nm_rad: 1.0e4, breakaway_nm: 1.12, stribeck_velocity_rad_s: 0.015}}
    observer: {kind: kalman, process_noise_still: 4.0e-3, process_noise_moving: 1.4e-3, torque_noise: 25.0, measurement_noise: 1.0e-6, moving_threshold_rad_s: 0.02}
  yumi_joint_3:
    can_node_id: 4
    torque_constant_nm_per_a: 0.08
    gear_ratio: 100
    rotor_inertia_kgm2: 2.0e-7   # reflects 100^2 x 2e-7 = 0.002 kg m^2
    current_limit_a: 3
    encoder_counts_per_rev: 1638400   # 14-bit motor encoder x 100
    friction: {model: two_sigmoid, coulomb_min_nm: -0.8, coulomb_max_nm: 0.8, sigmoid_slope_s_rad: 60.0, sigmoid_offset_rad_s: 0.01, viscous_nm_s_rad: 0.5, presliding: {stiffness_nm_rad: 1.0e4, breakaway_nm: 1.12, stribeck_velocity_rad_s: 0.015}}
    observer: {kind: kalman, process_noise_still: 4.0e-3, process_noise_moving: 1.4e-3, torque_noise: 25.0, measurement_noise: 1.0e-6, moving_threshold_rad_s: 0.02}
  yumi_joint_4:
    can_node_id: 5
    torque_constant_nm_per_a: 0.04
    gear_ratio: 100
    rotor_inertia_kgm2: 2.0e-7   # reflects 100^2 x 2e-7 = 0.002 kg m^2
    current_limit_a: 2
    encoder_counts_per_rev: 1638400   # 14-bit motor encoder x 100
    friction: {model: two_sigmoid, coulomb_min_nm: -0.35, coulomb_max_nm: 0.35, sigmoid_slope_s_rad: 60.0, sigmoid_offset_rad_s: 0.01, viscous_nm_s_rad: 0.15, presliding: {stiffness_nm_rad: 1.0e4, breakaway_nm: 0.49, stribeck_velocity_rad_s: 0.015}}
    observer: {kind: kalman, process_noise_still: 4.0e-3, process_noise_moving: 1.4e-3, torque_noise: 25.0, measurement_noise: 1.0e-6, moving_threshold_rad_s: 0.02}
  yumi_joint_5:
    can_node_id: 6
    torque_constant_nm_per_a: 0.04
    gear_ratio: 100
    rotor_inertia_kgm2: 2.0e-7   # reflects 100^2 x 2e-7 = 0.002 kg m^2
    current_limit_a: 2
    encoder_counts_per_rev: 1638400   # 14-bit motor encoder x 100
    friction: {model: two_sigmoid, coulomb_min_nm: -0.35, coulomb_max_nm: 0.35, sigmoid_slope_s_rad: 60.0, sigmoid_offset_rad_s: 0.01, viscous_nm_s_rad: 0.15, presliding: {stiffness_nm_rad: 1.0e4, breakaway_nm: 0.49, stribeck_velocity_rad_s: 0.015}}
    observer: {kind: kalman, process_noise_still: 4.0e-3, process_noise_moving: 1.4e-3, torque_noise: 25.0, measurement_noise: 1.0e-6, moving_threshold_rad_s: 0.02}
  yumi_joint_6:
    can_node_id: 7
    torque_constant_nm_per_a: 0.04
    gear_ratio: 100
    rotor_inertia_kgm2: 2.0e-7   # reflects 100^2 x 2e-7 = 0.002 kg m^2
    current_limit_a: 1
    encoder_counts_per_rev: 1638400   # 14-bit motor encoder x 100
    friction: {model: two_sigmoid, coulomb_min_nm: -0.2, coulomb_max_nm: 0.2, sigmoid_slope_s_rad: 60.0, sigmoid_offset_rad_s: 0.01, viscous_nm_s_rad: 0.08, presliding: {stiffness_nm_rad: 1.0e4, breakaway_nm: 0.28, stribeck_velocity_rad_s: 0.015}}
    observer: {kind: kalman, process_noise_still: 4.0e-3, process_noise_moving: 1.4e-3, torque_noise: 25.0, measurement_noise: 1.0e-6, moving_threshold_rad_s: 0.02}
