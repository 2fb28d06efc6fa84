# ltp project config for the Franka Emika Panda (what panda.urdf does not hold).
# Format: docs/host.md. Sources:
#   friction: Gaz et al., RA-L 4(4) 2019, Table (phi1, phi2, phi3) per joint, identified through
#             the link-side torque sensors (small, little stiction);
#   motors:   not published by Franka; plausible harmonic-drive values (gear 100 on joints 1-4,
#             the wrist's smaller motors also 100), torque constants at the motor side; no rotor
#             inertia (rotor_inertia_kgm2 left at 0: not published, and a guess would bias M);
#   observer: seed 000's Kalman filter; noise intensities chosen for an estimator bandwidth of
#             about 18 rad/s (see docs/host.md, "Observer gain design"), ten times more friction
#             uncertainty when the joint is still than when it moves;
#   CAN node ids: 1..7 in chain order.
urdf: panda.urdf
base: fixed
gravity_m_s2: [0.0, 0.0, -9.81]
board_tick_s: 0.001     # the joint boards' control and observer tick (1 kHz)
host_cycle_s: 0.001     # the host's admittance cycle (libfranka runs at 1 kHz too)
joints:
  panda_joint1:
    can_node_id: 1
    torque_constant_nm_per_a: 0.22
    gear_ratio: 100
    friction: {model: gaz_sigmoid, phi1_nm: 0.54615, phi2_s_rad: 5.1181, phi3_rad_s: 0.039533}
    observer: {kind: kalman, process_noise_still: 1.0, process_noise_moving: 0.1, torque_noise: 10.0, measurement_noise: 1.0e-4, moving_threshold_rad_s: 0.02}
  panda_joint2:
    can_node_id: 2
    torque_constant_nm_per_a: 0.22
    gear_ratio: 100
    friction: {model: gaz_sigmoid, phi1_nm: 0.87224, phi2_s_rad: 9.0657, phi3_rad_s: 0.025882}
    observer: {kind: kalman, process_noise_still: 1.0, process_noise_moving: 0.1, torque_noise: 10.0, measurement_noise: 1.0e-4, moving_threshold_rad_s: 0.02}
  panda_joint3:
    can_node_id: 3
    torque_constant_nm_per_a: 0.22
    gear_ratio: 100
    friction: {model: gaz_sigmoid, phi1_nm: 0.64068, phi2_s_rad: 10.136, phi3_rad_s: -0.04607}
    observer: {kind: kalman, process_noise_still: 1.0, process_noise_moving: 0.1, torque_noise: 10.0, measurement_noise: 1.0e-4, moving_threshold_rad_s: 0.02}
  panda_joint4:
    can_node_id: 4
    torque_constant_nm_per_a: 0.22
    gear_ratio: 100
    friction: {model: gaz_sigmoid, phi1_nm: 1.2794, phi2_s_rad: 5.5903, phi3_rad_s: 0.036194}
    observer: {kind: kalman, process_noise_still: 1.0, process_noise_moving: 0.1, torque_noise: 10.0, measurement_noise: 1.0e-4, moving_threshold_rad_s: 0.02}
  panda_joint5:
    can_node_id: 5
    torque_constant_nm_per_a: 0.07
    gear_ratio: 100
    friction: {model: gaz_sigmoid, phi1_nm: 0.83904, phi2_s_rad: 8.3469, phi3_rad_s: 0.026226}
    observer: {kind: kalman, process_noise_still: 0.1, process_noise_moving: 0.01, torque_noise: 1.0, measurement_noise: 1.0e-5, moving_threshold_rad_s: 0.02}
  panda_joint6:
    can_node_id: 6
    torque_constant_nm_per_a: 0.07
    gear_ratio: 100
    friction: {model: gaz_sigmoid, phi1_nm: 0.30301, phi2_s_rad: 17.133, phi3_rad_s: -0.021047}
    observer: {kind: kalman, process_noise_still: 0.1, process_noise_moving: 0.01, torque_noise: 1.0, measurement_noise: 1.0e-5, moving_threshold_rad_s: 0.02}
  panda_joint7:
    can_node_id: 7
    torque_constant_nm_per_a: 0.07
    gear_ratio: 100
    friction: {model: gaz_sigmoid, phi1_nm: 0.56489, phi2_s_rad: 10.336, phi3_rad_s: 0.0035526}
    observer: {kind: kalman, process_noise_still: 0.1, process_noise_moving: 0.01, torque_noise: 1.0, measurement_noise: 1.0e-5, moving_threshold_rad_s: 0.02}
