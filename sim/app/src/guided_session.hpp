// The guided YuMi session that the demo, fig5, fig6, wall and soak scenarios share (internal
// to sim/app): the operator's hand guides the simulated arm in a host mode while the run
// collects what the user feels (force, hand-to-grasp distance, onset) and the estimate's quality
// per joint; and the config variants the scenarios compare against.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "ltp/coordinator/coordinator.hpp"
#include "ltp/sim/app/scenarios.hpp"
#include "ltp/sim/app/sim_config.hpp"
#include "ltp/sim/loop/simulation.hpp"
#include "scenario_output.hpp"

namespace ltp::sim::app {

// The host's model without its armature (the rotor inertias its config names), the plant
// unchanged: the coordinator and the boards' observers as they were before the host modelled
// the rotors.
SimConfig without_host_armature(SimConfig c);

// No rotors at all: neither the plant's motors nor the host's model have them (the boards' PD,
// sized from the plant's inertia, follows the lighter joints).
SimConfig without_rotors(SimConfig c);

// Motor encoders `factor` times finer (the plant's, which the simulated boards read, and the
// robot config's): 8 turns the YuMi's 14-bit motor encoders into 17-bit ones. While a joint
// sticks, the boards' presliding friction moves in steps of sigma0 x one count (1e4 Nm/rad x
// 3.8e-6 rad = 0.038 Nm at 14 bits), the size of a wrist's whole operator torque.
SimConfig with_finer_encoders(SimConfig c, int64_t factor);

std::string joint_col(const char* prefix, int j);

// Where the operator holds the arm (the hand's grasp point), in the base frame.
Eigen::Vector3d grasp_position(const Simulation& sim);

// ---- a guided YuMi session (demo, fig5, fig6, wall, soak)
// ----------------------------------------
struct GuidedRun {
  std::vector<double> force_n;                               // |F_hand| per host cycle
  std::vector<double> follow_error_m;                        // |hand - grasp|
  std::vector<double> tau_error_moving_nm;                   // estimate - truth on moving joints
  std::vector<std::vector<double>> tau_true_nm, tau_hat_nm;  // per joint, per host cycle
  double onset_s = kNaN;  // first time the grasp point is 5 mm from where it started
  double peak_force_n = 0.0;
  // The admittance's grip damping factor on Dtilde (host/grip_damping.hpp), per host cycle.
  std::vector<double> grip_factor;
  double peak_wall_force_n = 0.0;
  double duration_s = 0.0;
  double bus_load = 0.0;
  uint32_t decode_errors = 0;
  bool safe_stop = false;
  double safe_stop_s = kNaN;
  std::string safe_stop_reason;
  uint64_t wire_clipped = 0;  // host reference values beyond their CAN signal's range
  std::string first_clipped;
  std::vector<double> wall_force_n;
  std::vector<double> pd_rms_nm, feedforward_rms_nm, operator_rms_nm;  // per joint (fig5)
  int64_t recorded = 0;
};

struct GuidedOptions {
  coordinator::HostMode mode = coordinator::HostMode::active;
  double duration_s = 9.0;
  const char* name = "";
  std::optional<std::filesystem::path> record_to;
  Csv* csv = nullptr;
  int detail_joint = -1;  // fig5: log this joint's torque terms
};

GuidedRun guided(const SimConfig& config, const RunOptions& o, const GuidedOptions& g);

std::vector<std::string> guided_columns(int n, bool detail);

// The estimate's quality per joint where the operator loads it (estimate_quality.hpp), as
// metrics "<prefix>joint k (name) estimate error / true RMS", "... correlation", "... slope",
// "... true torque RMS", and the worst of each over the joints the hand loads by more than
// kLoadedJointRmsNm (a joint the hand barely turns says little about the estimate).
inline constexpr double kLoadedJointRmsNm = 0.02;

// Only the worst-joint figures of the per-joint figures (for variant runs).
void add_estimate_summary(ScenarioResult& r, const GuidedRun& run, const std::string& prefix);

void add_estimate_metrics(ScenarioResult& r, const GuidedRun& run, const host::Model& model,
                          const std::string& prefix);

bool has_presliding(const host::Model& model);

std::string hand_summary(const SimConfig& config);
// The admittance's grip damping as configured ("off", or Dtilde and the largest factor).
std::string grip_damping_summary(const SimConfig& config);

}  // namespace ltp::sim::app
