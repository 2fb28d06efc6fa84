# ltp-sim config of seed 001's Figure 8 experiment: the air-floating robot holding the seed's
# desired joint angles [45 -90 45] deg (also the initial angles) with the seed's PD, pushed on
# its end point. Coordinates: base x [m], y [m], yaw [rad], then joints 1-3 [rad].
robot: ../../models/air_floating_planar/air_floating_planar.yaml
plant: air_floating_planar_plant.yaml
initial_position_rad: [0.0, 0.0, 0.0, 0.7853981633974483, -1.5707963267948966, 0.7853981633974483]
host_cycle_s: 0.001
# The seed samples at 1 ms. Its PD (eq. 13) is on the motor current, Kp = 1000, Kd = 100 with
# no units given; read as mA per degree and mA per deg/s they are, with Kn = 0.213 Nm/A at the
# joint, 12.20 Nm/rad and 1.220 Nm s/rad (read as mA per rad they would be 0.213 Nm/rad and
# 0.0213 Nm s/rad: joint 1 would swing with damping ratio 0.07 and a 2 N push would move it by
# radians, unlike the seed's Fig. 7). No friction feedforward and no dither: eq. (13) is the
# whole control input.
board: {tick_rate_hz: 1000, kp_nm_rad: 12.20, kd_nms_rad: 1.220, dither_fraction: 0.0, friction_feedforward_fraction: 0.0}
bus: {profile: fd, nominal_bit_s: 1000000, data_bit_s: 5000000, rx_latency_ns: 0, ideal: false}
fixed_base_robot: ../../models/air_floating_planar/air_floating_planar_fixed_base.yaml
