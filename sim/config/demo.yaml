# ltp-sim config of the default demo: one YuMi arm (models/yumi_arm), its true plant
# (yumi_arm_plant.yaml, with the operator's hand drawing a square), boards at 4 kHz, host at
# 1 kHz, CAN FD at 1/5 Mbit/s. Format: docs/simulation.md.
robot: ../../models/yumi_arm/yumi_arm.yaml
plant: yumi_arm_plant.yaml
initial_position_rad: [0.0, -0.6, 0.0, 0.5, 0.0, 0.6, 0.0]
host_cycle_s: 0.001
board: {tick_rate_hz: 4000, pd_bandwidth_rad_s: 30.0, pd_damping_ratio: 1.0, dither_fraction: 0.2, friction_feedforward_fraction: 0.8}
bus: {profile: fd, nominal_bit_s: 1000000, data_bit_s: 5000000, rx_latency_ns: 0, ideal: false}
admittance: {inertia_scale: 1.0, damping_nms_per_rad: 1.0}
