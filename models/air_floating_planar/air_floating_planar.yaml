# ltp project config for seed 001's air-floating robot (planar free-floating base, 3-joint arm).
# Format: docs/host.md. Sources (seed 001, section 2.3 and 3.1):
#   motors: Maxon EC-max22 with a 19:1 gear; the identified torque coefficient at the joint,
#           Kn = 0.213 Nm/A, is 19 times the motor's: 0.01121 Nm/A at the motor side; rotor
#           inertia about 4e-7 kg m^2 (Maxon's catalogue for the EC-max 22; the seed gives none);
#   friction: Coulomb 0.02 Nm with a linear zone below 1 deg/s (0.017453 rad/s), viscous
#           D = 2.62e-5 Nm/(deg/s) = 1.501e-3 Nm s/rad;
#   observer: the reaction force observer with low-pass cut-off g; the paper gives no value,
#           50 rad/s is a plausible choice for 1 ms sampling;
#   sampling 1 ms; gravity is normal to the plane of motion (air bearings carry the weight).
urdf: air_floating_planar.urdf
base: planar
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
