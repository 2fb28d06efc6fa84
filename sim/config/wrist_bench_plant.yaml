# Plant of the wrist bench: the YuMi wrist joint of yumi_arm_plant.yaml (Fc 0.2 Nm, Fs 0.28 Nm,
# vs 0.015 rad/s), pushed by a scripted force at 0.1 m from the axis (the scenario sets the
# force profile; this one is a placeholder that the scenarios replace).
step_s: 1.0e-4
seed: 1
joint_defaults:
  friction:
    bristle_stiffness_nm_rad: 1.0e4
    bristle_damping_nms_rad: 20.0
    viscous_nms_rad: 0.08
    coulomb_nm: 0.2
    stiction_nm: 0.28
    stribeck_velocity_rad_s: 0.015
  motor:
    torque_constant_nm_a: 0.04
    gear_ratio: 100.0
    current_limit_a: 1.0
    current_loop_time_constant_s: 1.0e-4
    rotor_inertia_kgm2: 2.0e-7
  current_sensor:
    lsb_a: 1.953125e-3
    noise_stddev_a: 0.003
    full_scale_counts: 2047
  encoder:
    counts_per_turn: 1638400
joints:
  - name: wrist
hand:
  link: 0
  point_in_link_m: [0.1, 0.0, 0.0]
  mode: force_profile
  waypoints:
    - {time_s: 0.0, force_n: [0.0, 0.0, 0.0]}
