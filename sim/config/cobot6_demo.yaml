# ltp-sim config of the demo on the 6-joint UR5e-class arm (models/cobot6): its true plant
# (cobot6_plant.yaml, the operator's hand drawing the same square as the YuMi demo), boards at
# 4 kHz, host at 1 kHz, CAN FD at 1/5 Mbit/s. Format: docs/simulation.md.
robot: ../../models/cobot6/cobot6.yaml
plant: cobot6_plant.yaml
initial_position_rad: [0.0, -1.2, 1.6, -1.97, -1.5708, 0.0]
host_cycle_s: 0.001
board: {tick_rate_hz: 4000, pd_bandwidth_rad_s: 30.0, pd_damping_ratio: 1.0, dither_fraction: 0.2, friction_feedforward_fraction: 0.8}
bus: {profile: fd, nominal_bit_s: 1000000, data_bit_s: 5000000, rx_latency_ns: 0, ideal: false}
admittance: {inertia_scale: 1.0, damping_nms_per_rad: 2.0}
