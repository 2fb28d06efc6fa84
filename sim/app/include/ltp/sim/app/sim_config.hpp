// The ltp-sim config file: which robot and plant, the initial posture, rates, board tuning and
// the bus. Paths are relative to the config file. Unknown keys, wrong types and bad values are
// errors "<file>:<line>:<column>: <key>: <reason>"; nothing is half-loaded.
//
//   robot: ../../models/yumi_arm/yumi_arm.yaml     # host robot config (URDF + actuators)
//   plant: yumi_arm_plant.yaml                      # sim/plant config: friction, sensors, hand
//   initial_position_rad: [0, -0.6, 0, 0.5, 0, 0.6, 0]
//   host_cycle_s: 0.001
//   board: {tick_rate_hz: 4000, pd_bandwidth_rad_s: 30, pd_damping_ratio: 1.0,
//           dither_fraction: 0.2, friction_feedforward_fraction: 0.8}
//          (or explicit gains for every joint: kp_nm_rad and kd_nms_rad, both or neither)
//   bus: {profile: fd, nominal_bit_s: 1000000, data_bit_s: 5000000, rx_latency_ns: 0, ideal: false}
//   admittance: {inertia_scale: 1.0, damping_nms_per_rad: 2.0}
//   fixed_base_robot: ../../models/air_floating_planar/air_floating_planar_fixed_base.yaml
//                  # optional, floating-base robots only: the same arm with its base treated as
//                  # fixed, the host's model for fig8's fixed-base comparison
#pragma once

#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>

#include <Eigen/Core>

#include "ltp/host/grip_damping.hpp"
#include "ltp/host/model_loader.hpp"
#include "ltp/sim/loop/simulation.hpp"
#include "ltp/sim/plant/plant.hpp"

namespace ltp::sim::app {

class SimConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct SimConfig {
  std::filesystem::path source;
  host::LoadedRobot robot;
  PlantParameters plant;
  Eigen::VectorXd initial_position;
  SimulationSettings settings;
  std::optional<host::LoadedRobot> fixed_base_robot;
  double admittance_inertia_scale = 1.0;
  double admittance_damping_nms_per_rad = 2.0;
  // Admittance grip damping (host/grip_damping.hpp): the most Dtilde is raised by; 1: off.
  double grip_damping_max_factor = host::kDefaultGripDampingMaxFactor;
};

SimConfig load_sim_config(const std::filesystem::path& path);

}  // namespace ltp::sim::app
