# ltp project config of the wrist bench (wrist_bench.urdf): the YuMi wrist joint's identified
# models (models/yumi_arm/yumi_arm.yaml, yumi_joint_6) with seed 000's static friction model
# (no presliding block: fig3 and fig4 reproduce the paper's method; fig3 adds a presliding run).
urdf: wrist_bench.urdf
base: fixed
gravity_m_s2: [0.0, 0.0, -9.81]
board_tick_s: 0.00025
host_cycle_s: 0.001
joints:
  wrist:
    can_node_id: 1
    torque_constant_nm_per_a: 0.04
    gear_ratio: 100
    rotor_inertia_kgm2: 2.0e-7   # reflects 100^2 x 2e-7 = 0.002 kg m^2
    friction: {model: two_sigmoid, coulomb_min_nm: -0.2, coulomb_max_nm: 0.2, sigmoid_slope_s_rad: 60.0, sigmoid_offset_rad_s: 0.01, viscous_nm_s_rad: 0.08}
    observer: {kind: kalman, process_noise_still: 4.0e-3, process_noise_moving: 1.4e-3, torque_noise: 6.25, measurement_noise: 1.0e-6, moving_threshold_rad_s: 0.02}
