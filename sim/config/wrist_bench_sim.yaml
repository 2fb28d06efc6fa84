# ltp-sim config of the wrist bench (figures 3 and 4): one YuMi wrist joint on a vertical axis.
robot: wrist_bench.yaml
plant: wrist_bench_plant.yaml
initial_position_rad: [0.0]
host_cycle_s: 0.001
board: {tick_rate_hz: 4000, pd_bandwidth_rad_s: 30.0, pd_damping_ratio: 1.0, dither_fraction: 0.2, friction_feedforward_fraction: 0.8}
bus: {profile: fd, nominal_bit_s: 1000000, data_bit_s: 5000000, rx_latency_ns: 0, ideal: false}
