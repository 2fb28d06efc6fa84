# The same robot with its base treated as fixed (the conventional, fixed-base model): seed 001's
# comparison model for Figure 8, used by ltp-sim's fig8 scenario as the host's model while the
# plant floats. Same URDF, same actuators; only `base` differs from air_floating_planar.yaml.
urdf: air_floating_planar.urdf
base: fixed
gravity_m_s2: [0.0, 0.0, -9.81]
board_tick_s: 0.001
host_cycle_s: 0.001
joints:
  joint1:
    can_node_id: 1
    torque_constant_nm_per_a: 0.01121
    gear_ratio: 19
    rotor_inertia_kgm2: 4.0e-7   # EC-max 22 rotor; reflects 19^2 x 4e-7 = 1.44e-4 kg m^2
    friction: {model: coulomb_viscous, coulomb_nm: 0.02, linear_zone_rad_s: 0.017453, viscous_nm_s_rad: 1.501e-3}
    observer: {kind: reaction_force, cutoff_rad_s: 50.0}
  joint2:
    can_node_id: 2
    torque_constant_nm_per_a: 0.01121
    gear_ratio: 19
    rotor_inertia_kgm2: 4.0e-7   # EC-max 22 rotor; reflects 19^2 x 4e-7 = 1.44e-4 kg m^2
    friction: {model: coulomb_viscous, coulomb_nm: 0.02, linear_zone_rad_s: 0.017453, viscous_nm_s_rad: 1.501e-3}
    observer: {kind: reaction_force, cutoff_rad_s: 50.0}
  joint3:
    can_node_id: 3
    torque_constant_nm_per_a: 0.01121
    gear_ratio: 19
    rotor_inertia_kgm2: 4.0e-7   # EC-max 22 rotor; reflects 19^2 x 4e-7 = 1.44e-4 kg m^2
    friction: {model: coulomb_viscous, coulomb_nm: 0.02, linear_zone_rad_s: 0.017453, viscous_nm_s_rad: 1.501e-3}
    observer: {kind: reaction_force, cutoff_rad_s: 50.0}
