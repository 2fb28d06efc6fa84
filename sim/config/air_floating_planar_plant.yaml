# Plant of seed 001's air-floating robot (models/air_floating_planar): a base floating on air
# bearings in the x-y plane (3 free coordinates x, y, yaw: no friction, no motor) carrying the
# planar 3-joint arm. Gravity is normal to the plane (the bearings carry the weight).
#
# Joint friction (LuGre with Stribeck): the seed's identified Coulomb 0.02 Nm and viscous
# 2.62e-5 Nm/(deg/s) = 1.50e-3 Nm s/rad as the sliding friction, breakaway Fs = 1.25 Fc and
# vs = 0.02 rad/s (plausible for a small geared motor; the seed identified no stiction); bristle
# stiffness 200 Nm/rad (presliding about 1.2e-4 rad before breakaway), damping 0.3 Nm s/rad.
# The boards' model is the seed's Coulomb-viscous one with its linear zone below 1 deg/s.
# Motors: Maxon EC-max22 behind 19:1, kt 0.01121 Nm/A at the motor (the seed's Kn = 0.213 Nm/A
# at the joint), current limit 4 A (0.85 Nm at the joint, below the URDF's 1.0 Nm effort),
# current loop 0.1 ms. Rotor inertia 4e-7 kg m^2 (1.44e-4 kg m^2 at the joint; plausible for a
# 22 mm motor, not in the host's model: an unmodelled term, like the seed's cable forces).
# Current sensor: 12-bit over +-8 A, 5 mA noise. Encoder: 4096-line quadrature on the motor
# (16384 counts) behind the 19:1 gear.
step_s: 1.0e-4          # 10 kHz
seed: 1
free_coordinates: 3

joint_defaults:
  friction:
    bristle_stiffness_nm_rad: 200.0
    bristle_damping_nms_rad: 0.3
    viscous_nms_rad: 1.5e-3
    coulomb_nm: 0.02
    stiction_nm: 0.025
    stribeck_velocity_rad_s: 0.02
  motor:
    torque_constant_nm_a: 0.01121
    gear_ratio: 19.0
    current_limit_a: 4.0
    current_loop_time_constant_s: 1.0e-4
    rotor_inertia_kgm2: 4.0e-7
  current_sensor:
    lsb_a: 3.90625e-3
    noise_stddev_a: 0.005
    full_scale_counts: 2047
  encoder:
    counts_per_turn: 311296

joints:
  - name: joint1
  - name: joint2
  - name: joint3

# The contact on the end point (link 3's tip, 0.1 m along it): a scripted force, the ground
# truth of the force estimate (the seed's tip force sensor). The fig8 scenario sets the pulse;
# this placeholder applies none.
hand:
  link: 5
  point_in_link_m: [0.1, 0.0, 0.0]
  mode: force_profile
  waypoints:
    - {time_s: 0.0, force_n: [0.0, 0.0, 0.0]}
