#include "ltp/sim/app/scenarios.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <limits>
#include <memory>
#include <numbers>
#include <random>
#include <sstream>

#include <unistd.h>

#include "ltp/host/dynamics.hpp"
#include "ltp/host/wrench.hpp"
#include "ltp/sim/app/estimate_quality.hpp"
#include "scenario_list.hpp"
#include "scenario_output.hpp"
#include "ltp/sim/app/sim_config.hpp"
#include "ltp/sim/loop/host_rigid_body_model.hpp"
#include "ltp/teach/recording_file.hpp"

namespace ltp::sim::app {
namespace {

using coordinator::HostMode;

// The host's model without its armature (the rotor inertias its config names), the plant
// unchanged: the coordinator and the boards' observers as they were before the host modelled
// the rotors.
SimConfig without_host_armature(SimConfig c) {
  c.robot.model = host::without_rotor_inertia(std::move(c.robot.model));
  if (c.fixed_base_robot) c.fixed_base_robot->model = host::without_rotor_inertia(std::move(c.fixed_base_robot->model));
  return c;
}

// No rotors at all: neither the plant's motors nor the host's model have them (the boards' PD,
// sized from the plant's inertia, follows the lighter joints).
SimConfig without_rotors(SimConfig c) {
  for (JointParameters& j : c.plant.joints) j.motor.rotor_inertia_kgm2 = 0.0;
  return without_host_armature(std::move(c));
}

// Motor encoders `factor` times finer (the plant's, which the simulated boards read, and the
// robot config's): 8 turns the YuMi's 14-bit motor encoders into 17-bit ones. While a joint
// sticks, the boards' presliding friction moves in steps of sigma0 x one count (1e4 Nm/rad x
// 3.8e-6 rad = 0.038 Nm at 14 bits), the size of a wrist's whole operator torque.
SimConfig with_finer_encoders(SimConfig c, int64_t factor) {
  for (JointParameters& j : c.plant.joints) j.encoder.counts_per_turn *= factor;
  for (host::Joint& j : c.robot.model.joints) {
    if (j.actuator.encoder_counts_per_rev) *j.actuator.encoder_counts_per_rev *= factor;
  }
  return c;
}

std::string joint_col(const char* prefix, int j) { return std::string(prefix) + std::to_string(j + 1); }

Eigen::Vector3d grasp_position(const Simulation& sim) {
  const OperatorHandParameters& h = sim.arm().plant().hand()->parameters();
  return sim.arm().rigid_body_model().point_position_m(h.grasp.link, h.grasp.point_in_link_m, sim.arm().plant().position());
}

// ---- a guided YuMi session (demo, fig5, fig6, wall) ---------------------------------------------

struct GuidedRun {
  std::vector<double> force_n;        // |F_hand| per host cycle
  std::vector<double> follow_error_m; // |hand - grasp|
  std::vector<double> tau_error_moving_nm;  // estimate - truth on moving joints
  std::vector<std::vector<double>> tau_true_nm, tau_hat_nm;  // per joint, per host cycle
  double onset_s = kNaN;               // first time the grasp point is 5 mm from where it started
  double peak_force_n = 0.0;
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
  HostMode mode = HostMode::active;
  double duration_s = 9.0;
  const char* name = "";
  std::optional<std::filesystem::path> record_to;
  Csv* csv = nullptr;
  int detail_joint = -1;  // fig5: log this joint's torque terms
};

GuidedRun guided(const SimConfig& config, const RunOptions& o, const GuidedOptions& g) {
  Simulation sim(config.robot, config.plant, config.initial_position, config.settings);
  const int n = sim.coordinator().joint_count();
  if (!sim.coordinator().request_mode(g.mode)) throw ScenarioError("the coordinator refused mode " + std::string(to_string(g.mode)));
  std::unique_ptr<teach::RecordingWriter> writer;
  if (g.record_to) {
    teach::DemonstrationInfo info;
    info.joint_count = n;
    info.rate_hz = 1.0 / config.settings.host_cycle_s;
    info.start_unix_ns = 0;  // simulated time: deterministic files
    info.robot_name = config.robot.model.name.substr(0, 27);
    teach::RecordingOptions ro;
    ro.overwrite = true;
    writer = std::make_unique<teach::RecordingWriter>(*g.record_to, info, ro);
  }
  host::WrenchEstimator wrench(config.robot.model);
  Progress progress(g.name, g.duration_s, o.progress);
  GuidedRun r;
  const Eigen::Vector3d start = grasp_position(sim);
  std::vector<std::vector<double>> pd(static_cast<std::size_t>(n)), ff(static_cast<std::size_t>(n)), op(static_cast<std::size_t>(n));
  r.tau_true_nm.assign(static_cast<std::size_t>(n), {});
  r.tau_hat_nm.assign(static_cast<std::size_t>(n), {});
  while (sim.time_s() < g.duration_s) {
    sim.run_host_cycle();
    const double t = sim.time_s();
    const Plant& plant = sim.arm().plant();
    const Eigen::Vector3d hand = plant.hand()->hand_position_m(plant.time_s());
    const Eigen::Vector3d grasp = grasp_position(sim);
    const double f = plant.hand_force_n().norm();
    r.force_n.push_back(f);
    r.peak_force_n = std::max(r.peak_force_n, f);
    r.follow_error_m.push_back((hand - grasp).norm());
    if (std::isnan(r.onset_s) && (grasp - start).norm() > 0.005) r.onset_s = t;
    double wall_f = 0.0;
    for (std::size_t w = 0; w < plant.parameters().walls.size(); ++w) wall_f += plant.wall_force_n(w).norm();
    r.wall_force_n.push_back(wall_f);
    r.peak_wall_force_n = std::max(r.peak_wall_force_n, wall_f);
    const auto& tau_hat = sim.coordinator().estimated_external_torque_nm();
    const Eigen::VectorXd& tau_true = plant.hand_torque_nm();
    for (int j = 0; j < n; ++j) {
      if (std::abs(plant.velocity()[j]) > 0.05) r.tau_error_moving_nm.push_back(tau_hat[j] - tau_true[j]);
      r.tau_true_nm[static_cast<std::size_t>(j)].push_back(tau_true[j]);
      r.tau_hat_nm[static_cast<std::size_t>(j)].push_back(tau_hat[j]);
      const joint::TickTerms& terms = sim.arm().node(static_cast<std::size_t>(j)).module().terms();
      pd[static_cast<std::size_t>(j)].push_back(terms.pd_nm.to_double());
      ff[static_cast<std::size_t>(j)].push_back(terms.friction_feedforward_nm.to_double() + terms.dither_nm.to_double());
      op[static_cast<std::size_t>(j)].push_back(tau_true[j]);
    }
    if (writer && sim.coordinator().status().mode_confirmed) {
      teach::Sample s;
      s.time_s = t;
      for (int j = 0; j < n; ++j) {
        s.q_rad[static_cast<std::size_t>(j)] = sim.coordinator().measured_position_rad()[j];
        s.qd_rad_s[static_cast<std::size_t>(j)] = sim.coordinator().measured_velocity_rad_s()[j];
        s.tau_ext_nm[static_cast<std::size_t>(j)] = tau_hat[j];
      }
      const host::Vector6& w = wrench.estimate(sim.coordinator().data(), tau_hat);
      for (int k = 0; k < 6; ++k) s.wrench[static_cast<std::size_t>(k)] = w[k];
      writer->append(s);
    }
    if (g.csv) {
      std::vector<double> row = {t, f, grasp.x(), grasp.y(), grasp.z(), hand.x(), hand.y(), hand.z(), wall_f};
      for (int j = 0; j < n; ++j) row.push_back(tau_true[j]);
      for (int j = 0; j < n; ++j) row.push_back(tau_hat[j]);
      // Where the estimate's error comes from: the plant's true friction against the board's
      // model of it (the observer's error is, to first order, their difference, low-passed).
      for (int j = 0; j < n; ++j) row.push_back(plant.friction_torque_nm()[plant.joint_coordinate(static_cast<std::size_t>(j))]);
      for (int j = 0; j < n; ++j) {
        row.push_back(sim.arm().node(static_cast<std::size_t>(j)).module().terms().friction_mean_nm.to_double());
      }
      for (int j = 0; j < n; ++j) row.push_back(plant.velocity()[plant.joint_coordinate(static_cast<std::size_t>(j))]);
      if (g.detail_joint >= 0) {
        const std::size_t d = static_cast<std::size_t>(g.detail_joint);
        const joint::TickTerms& terms = sim.arm().node(d).module().terms();
        row.push_back(sim.coordinator().velocity_ref_rad_s()[g.detail_joint]);
        row.push_back(plant.velocity()[g.detail_joint]);
        row.push_back(terms.pd_nm.to_double());
        row.push_back(terms.friction_feedforward_nm.to_double() + terms.dither_nm.to_double());
        row.push_back(terms.gravity_nm.to_double());
      }
      g.csv->row(std::move(row));
    }
    const coordinator::CoordinatorStatus& st = sim.coordinator().status();
    if (st.safe_stop && !r.safe_stop) {
      r.safe_stop = true;
      r.safe_stop_s = t;
      const int j = st.first_missing_joint >= 0 ? st.first_missing_joint : st.first_stopped_joint;
      r.safe_stop_reason = std::string(st.first_missing_joint >= 0 ? "missing" : "stopped") + " joint " + std::to_string(j + 1);
      if (j >= 0) {
        r.safe_stop_reason += ", fault flags 0x" +
            [](unsigned v) { std::ostringstream h; h << std::hex << v; return h.str(); }(sim.arm().node(static_cast<std::size_t>(j)).module().state().fault_flags);
      }
    }
    r.wire_clipped = sim.coordinator().status().wire_clipped_total;
    if (r.first_clipped.empty() && st.first_clipped_joint >= 0) {
      r.first_clipped = "first: joint " + std::to_string(st.first_clipped_joint + 1) + " " + st.first_clipped_signal;
    }
    progress.update(t);
  }
  r.duration_s = sim.time_s();
  if (sim.bus()) r.bus_load = sim.bus()->statistics().load();
  r.decode_errors = sim.coordinator().status().decode_errors.total();
  for (int j = 0; j < n; ++j) {
    r.pd_rms_nm.push_back(rms(pd[static_cast<std::size_t>(j)]));
    r.feedforward_rms_nm.push_back(rms(ff[static_cast<std::size_t>(j)]));
    r.operator_rms_nm.push_back(rms(op[static_cast<std::size_t>(j)]));
  }
  if (writer) {
    writer->close();
    r.recorded = writer->samples_written();
  }
  return r;
}

std::vector<std::string> guided_columns(int n, bool detail) {
  std::vector<std::string> c = {"t_s", "hand_force_n", "grasp_x_m", "grasp_y_m", "grasp_z_m",
                                "hand_x_m", "hand_y_m", "hand_z_m", "wall_force_n"};
  for (int j = 0; j < n; ++j) c.push_back(joint_col("tau_true_nm_", j));
  for (int j = 0; j < n; ++j) c.push_back(joint_col("tau_hat_nm_", j));
  for (int j = 0; j < n; ++j) c.push_back(joint_col("friction_true_nm_", j));
  for (int j = 0; j < n; ++j) c.push_back(joint_col("friction_model_nm_", j));
  for (int j = 0; j < n; ++j) c.push_back(joint_col("velocity_true_rad_s_", j));
  if (detail) {
    for (const char* s : {"qd_ref_rad_s", "qd_rad_s", "pd_torque_nm", "friction_ff_dither_nm", "gravity_nm"}) c.push_back(s);
  }
  return c;
}

// The estimate's quality per joint where the operator loads it (estimate_quality.hpp), as
// metrics "<prefix>joint k (name) estimate error / true RMS", "... correlation", "... slope",
// "... true torque RMS", and the worst of each over the joints the hand loads by more than
// kLoadedJointRmsNm (a joint the hand barely turns says little about the estimate).
constexpr double kLoadedJointRmsNm = 0.02;

// Only the worst-joint figures of the per-joint figures (for variant runs).
void add_estimate_summary(ScenarioResult& r, const GuidedRun& run, const std::string& prefix) {
  double worst_ratio = 0.0, worst_correlation = 1.0;
  int loaded = 0;
  for (std::size_t j = 0; j < run.tau_true_nm.size(); ++j) {
    const JointEstimateQuality q = estimate_quality(run.tau_true_nm[j], run.tau_hat_nm[j]);
    if (!(q.true_rms_nm > kLoadedJointRmsNm)) continue;
    ++loaded;
    worst_ratio = std::isnan(q.error_ratio) || std::isnan(worst_ratio) ? kNaN : std::max(worst_ratio, q.error_ratio);
    worst_correlation = std::isnan(q.correlation) || std::isnan(worst_correlation) ? kNaN
                                                                                   : std::min(worst_correlation, q.correlation);
  }
  const std::string over = std::to_string(loaded) + " joints with true RMS above 0.02 Nm";
  r.metrics.push_back({prefix + "worst estimate error / true RMS", loaded ? worst_ratio : kNaN, "", over});
  r.metrics.push_back({prefix + "lowest estimate correlation", loaded ? worst_correlation : kNaN, "", over});
}

void add_estimate_metrics(ScenarioResult& r, const GuidedRun& run, const host::Model& model, const std::string& prefix) {
  for (std::size_t j = 0; j < run.tau_true_nm.size(); ++j) {
    const JointEstimateQuality q = estimate_quality(run.tau_true_nm[j], run.tau_hat_nm[j]);
    const std::string joint = prefix + "joint " + std::to_string(j + 1) + " (" + model.actuated(static_cast<int>(j)).name + ") ";
    r.metrics.push_back({joint + "true torque RMS", q.true_rms_nm, "Nm", "samples above 5 % of the joint's peak"});
    // A joint the hand does not load (true torque at rounding level, e.g. an axis through the
    // grasp point) has no estimate quality to score: its ratios would divide by noise.
    if (!(q.true_rms_nm > 1e-6)) continue;
    r.metrics.push_back({joint + "estimate error / true RMS", q.error_ratio, "", ""});
    r.metrics.push_back({joint + "estimate correlation", q.correlation, "", ""});
    r.metrics.push_back({joint + "estimate slope", q.slope, "", "least squares, tau_hat on tau_true"});
  }
  add_estimate_summary(r, run, prefix);
}

bool has_presliding(const host::Model& model) {
  for (int j = 0; j < model.actuated_joints(); ++j) {
    if (model.actuated(j).actuator.friction.presliding) return true;
  }
  return false;
}

std::string hand_summary(const SimConfig& config) {
  if (!config.plant.hand) return "no hand";
  std::ostringstream s;
  s << "spring of the hand: " << config.plant.hand->stiffness_n_m << " N/m";
  return s.str();
}

// ---- demo -------------------------------------------------------------------------------------

ScenarioResult run_demo(const RunOptions& o) {
  const auto start = Clock::now();
  SimConfig config = load(o, "demo.yaml");
  ScenarioResult r{"demo", "Teach session: the operator guides the " + config.robot.model.name + " arm along its hand path (active lead-through)", {}, {}, {}, {}, {}, 0, 0, cpu_s()};
  const int n = config.robot.model.actuated_joints();
  Csv csv(guided_columns(n, false));
  GuidedOptions g;
  g.mode = HostMode::active;
  g.duration_s = o.duration_s.value_or(9.0);
  g.name = "demo";
  g.record_to = o.out_dir / "demo.ltpdemo";
  g.csv = &csv;
  const GuidedRun run = guided(config, o, g);
  teach::ReadReport report;
  const teach::Demonstration demo = teach::read_demonstration(*g.record_to, &report);
  r.metrics.push_back({"joints (firmware nodes)", static_cast<double>(n), "", "4 kHz ticks, plant 10 kHz, host 1 kHz"});
  r.metrics.push_back({"samples recorded", static_cast<double>(run.recorded), "", g.record_to->filename().string()});
  r.metrics.push_back({"samples read back", static_cast<double>(report.records), "", report.dropped_reason});
  r.metrics.push_back({"hand-to-grasp distance RMS", 1e3 * rms(run.follow_error_m), "mm", hand_summary(config)});
  r.metrics.push_back({"operator force RMS", rms(run.force_n), "N", ""});
  r.metrics.push_back({"operator force peak", run.peak_force_n, "N", ""});
  r.metrics.push_back({"tau_ext estimate error RMS (moving joints)", rms(run.tau_error_moving_nm), "Nm", "host view, at each joint's wire scale"});
  r.metrics.push_back({"bus load", 100.0 * run.bus_load, "%", "CAN FD 1/5 Mbit/s"});
  r.metrics.push_back({"decode errors", static_cast<double>(run.decode_errors), "", ""});
  r.metrics.push_back({"safe stop", run.safe_stop ? 1.0 : 0.0, "", run.safe_stop ? "at " + std::to_string(run.safe_stop_s) + " s: " + run.safe_stop_reason : "none"});
  r.metrics.push_back({"host values clipped to the wire's range", static_cast<double>(run.wire_clipped), "",
                       run.first_clipped.empty() ? "none" : run.first_clipped});
  add_estimate_metrics(r, run, config.robot.model, "");
  // What the boards' friction model is worth, and how much it needs to be right: the same run
  // with the seed-000 static model only (the config's presliding block removed), and with the
  // presliding stiffness or the breakaway excess over the sliding level off by a factor of 2
  // (an identification that missed). Only where the config has presliding.
  double variants_simulated_s = 0.0;  // counted in the real-time factor with the main run
  GuidedOptions v = g;
  v.record_to.reset();
  v.csv = nullptr;
  // One variant: the same guided session with config c, its figures under the label.
  auto run_variant = [&](const std::string& label, const SimConfig& c, bool report_stop) {
    v.name = label.c_str();
    const GuidedRun vr = guided(c, o, v);
    variants_simulated_s += vr.duration_s;
    const std::string prefix = label + ": ";
    r.metrics.push_back({prefix + "operator force RMS", rms(vr.force_n), "N", ""});
    r.metrics.push_back({prefix + "hand-to-grasp distance RMS", 1e3 * rms(vr.follow_error_m), "mm", ""});
    if (report_stop) r.metrics.push_back({prefix + "safe stop", vr.safe_stop ? 1.0 : 0.0, "", ""});
    add_estimate_summary(r, vr, prefix);
  };
  if (has_presliding(config.robot.model)) {
    auto friction_variant = [&](const char* label, double stiffness_factor, double excess_factor, bool remove) {
      SimConfig c = config;
      for (host::Joint& joint : c.robot.model.joints) {
        std::optional<host::FrictionModel::Presliding>& pre = joint.actuator.friction.presliding;
        if (!pre) continue;
        if (remove) {
          pre.reset();
          continue;
        }
        const double level = joint.actuator.friction.sliding_half_band_nm();
        pre->stiffness_nm_rad *= stiffness_factor;
        pre->breakaway_nm = level + excess_factor * (pre->breakaway_nm - level);
      }
      run_variant(label, c, false);
    };
    friction_variant("static friction model (seed 000)", 1.0, 1.0, true);
    friction_variant("presliding stiffness x 0.5", 0.5, 1.0, false);
    friction_variant("presliding stiffness x 2", 2.0, 1.0, false);
    friction_variant("breakaway excess x 0.5", 1.0, 0.5, false);
    friction_variant("breakaway excess x 2", 1.0, 2.0, false);
  }
  // What the encoder costs the estimate: the same run with 17-bit motor encoders.
  run_variant("17-bit motor encoders", with_finer_encoders(config, 8), true);
  (void)demo;
  // The last panel shows the arm's last two joints, whatever its joint count.
  const int joints = config.robot.model.actuated_joints();
  const std::string a = std::to_string(std::max(1, joints - 1)), b = std::to_string(joints);
  finish(r, o, csv, "demo: active lead-through, operator force and estimated vs true joint torques",
         {"hand_force_n", "grasp_x_m,hand_x_m,grasp_y_m,hand_y_m", "tau_true_nm_1,tau_hat_nm_1,tau_true_nm_2,tau_hat_nm_2",
          "tau_true_nm_" + a + ",tau_hat_nm_" + a + ",tau_true_nm_" + b + ",tau_hat_nm_" + b},
         start, run.duration_s + variants_simulated_s);
  return r;
}

// ---- fig6: active vs passive --------------------------------------------------------------------

ScenarioResult run_fig6(const RunOptions& o) {
  const auto start = Clock::now();
  ScenarioResult r{"fig6", "Seed 000 Fig. 6: active vs passive lead-through, same hand path", {}, {}, {}, {}, {}, 0, 0, cpu_s()};
  const double duration = o.duration_s.value_or(5.0);
  SimConfig config = load(o, "demo.yaml");
  const int n = config.robot.model.actuated_joints();
  Csv passive_csv(guided_columns(n, false)), active_csv(guided_columns(n, false));
  GuidedOptions g;
  g.duration_s = duration;
  g.mode = HostMode::passive;
  g.name = "fig6 passive";
  g.csv = &passive_csv;
  const GuidedRun passive = guided(config, o, g);
  g.mode = HostMode::active;
  g.name = "fig6 active";
  g.csv = &active_csv;
  const GuidedRun active = guided(config, o, g);
  // What the rotors cost, measured: the plant's motors reflect N^2 J_rotor = 0.002 kg m^2 per
  // joint. The same pair with the host's model blind to it (as before the armature term: the
  // boards' observers and Mtilde without the rotors), and with no rotors anywhere.
  const SimConfig no_armature = without_host_armature(config);
  const SimConfig no_rotor = without_rotors(config);
  g.csv = nullptr;
  g.mode = HostMode::passive;
  g.name = "fig6 passive, host without armature";
  const GuidedRun passive_na = guided(no_armature, o, g);
  g.mode = HostMode::active;
  g.name = "fig6 active, host without armature";
  const GuidedRun active_na = guided(no_armature, o, g);
  g.mode = HostMode::passive;
  g.name = "fig6 passive, no rotors";
  const GuidedRun passive_nr = guided(no_rotor, o, g);
  g.mode = HostMode::active;
  g.name = "fig6 active, no rotors";
  const GuidedRun active_nr = guided(no_rotor, o, g);
  // The admittance's own parameters, measured the same way (active runs only; passive has no
  // admittance): the virtual damping Dtilde either side of the config's value, and the lightest
  // virtual inertia seed 000 allows, Mtilde = M / 2.
  auto active_ratio_with = [&](double inertia_scale, double damping, const char* name) {
    SimConfig c = config;
    c.settings.coordinator.admittance.inertia_scale = inertia_scale;
    c.settings.coordinator.admittance.damping_nms_per_rad.setConstant(damping);
    g.name = name;
    const GuidedRun run = guided(c, o, g);
    return std::pair<double, bool>{rms(run.force_n) / rms(passive.force_n), run.safe_stop};
  };
  const double d0 = config.admittance_damping_nms_per_rad, a0 = config.admittance_inertia_scale;
  const auto [ratio_low_d, stop_low_d] = active_ratio_with(a0, 0.25 * d0, "fig6 active, Dtilde / 4");
  const auto [ratio_high_d, stop_high_d] = active_ratio_with(a0, 2.0 * d0, "fig6 active, Dtilde x 2");
  const auto [ratio_half_m, stop_half_m] = active_ratio_with(0.5, d0, "fig6 active, Mtilde = M / 2");
  // What the admittance itself delivers, and what the estimate costs: the admittance driven by
  // the plant's true hand torque J^T F instead of the boards' estimates (analysis only; no
  // sensor gives this), at the config's Dtilde and at Dtilde x 2.
  auto true_torque_ratio_with = [&](double damping, const char* name) {
    SimConfig c = config;
    c.settings.coordinator.analysis_only_external_torque = true;
    c.settings.coordinator.admittance.damping_nms_per_rad.setConstant(damping);
    g.name = name;
    const GuidedRun run = guided(c, o, g);
    return std::pair<double, bool>{rms(run.force_n) / rms(passive.force_n), run.safe_stop};
  };
  const auto [ratio_true, stop_true] = true_torque_ratio_with(d0, "fig6 active, admittance on the true torque");
  const auto [ratio_true_high_d, stop_true_high_d] = true_torque_ratio_with(2.0 * d0, "fig6 active, true torque, Dtilde x 2");
  // Dtilde / 2 runs the whole guided session (not only the ratio): what it costs the estimate.
  SimConfig half_damping = config;
  half_damping.settings.coordinator.admittance.damping_nms_per_rad.setConstant(0.5 * d0);
  g.name = "fig6 active, Dtilde / 2";
  const GuidedRun active_half_d = guided(half_damping, o, g);
  const double ratio_half_d = rms(active_half_d.force_n) / rms(passive.force_n);
  // Seed 000's eq. (5) damps the measured velocity; the admittance damps its own qd_ref by
  // default (admittance.hpp). The same active run with eq. (5) as written:
  SimConfig measured_damping = config;
  measured_damping.settings.coordinator.admittance.damp_measured_velocity = true;
  g.name = "fig6 active, eq. (5) damping on the measured velocity";
  const GuidedRun active_measured = guided(measured_damping, o, g);
  // The same pair with 17-bit motor encoders (counts x 8): what the 14-bit encoder's step in
  // the presliding friction costs (docs/results.md, "Joint 6 is limited by the motor encoder").
  const SimConfig fine = with_finer_encoders(config, 8);
  g.mode = HostMode::passive;
  g.name = "fig6 passive, 17-bit encoders";
  const GuidedRun passive_fine = guided(fine, o, g);
  g.mode = HostMode::active;
  g.name = "fig6 active, 17-bit encoders";
  const GuidedRun active_fine = guided(fine, o, g);
  const double ratio = rms(active.force_n) / rms(passive.force_n);
  const double ratio_na = rms(active_na.force_n) / rms(passive_na.force_n);
  const double ratio_nr = rms(active_nr.force_n) / rms(passive_nr.force_n);
  const double hand_starts_s = 0.5;  // the configured path holds still for the first 0.5 s
  r.metrics.push_back({"operator force RMS, passive", rms(passive.force_n), "N", ""});
  r.metrics.push_back({"operator force RMS, active", rms(active.force_n), "N", ""});
  r.metrics.push_back({"active / passive force RMS", rms(active.force_n) / rms(passive.force_n), "", "paper: about 0.5"});
  r.metrics.push_back({"operator force peak, passive", passive.peak_force_n, "N", ""});
  r.metrics.push_back({"operator force peak, active", active.peak_force_n, "N", ""});
  r.metrics.push_back({"onset of motion after the hand starts, passive", 1e3 * (passive.onset_s - hand_starts_s), "ms", "grasp point 5 mm from its start"});
  r.metrics.push_back({"onset of motion after the hand starts, active", 1e3 * (active.onset_s - hand_starts_s), "ms", ""});
  r.metrics.push_back({"safe stops", (passive.safe_stop ? 1.0 : 0.0) + (active.safe_stop ? 1.0 : 0.0), "", ""});
  add_estimate_metrics(r, active, config.robot.model, "active: ");
  add_estimate_metrics(r, passive, config.robot.model, "passive: ");
  r.metrics.push_back({"host model without armature: operator force RMS, passive", rms(passive_na.force_n), "N", "as before 18 Dec"});
  r.metrics.push_back({"host model without armature: operator force RMS, active", rms(active_na.force_n), "N", ""});
  r.metrics.push_back({"host model without armature: active / passive", ratio_na, "", ""});
  r.metrics.push_back({"no rotors (plant and host): operator force RMS, passive", rms(passive_nr.force_n), "N", "PD sized for the lighter joints"});
  r.metrics.push_back({"no rotors (plant and host): operator force RMS, active", rms(active_nr.force_n), "N", ""});
  r.metrics.push_back({"no rotors (plant and host): active / passive", ratio_nr, "", ""});
  {
    std::ostringstream d_low, d_high;
    d_low << "active / passive with Dtilde = " << 0.25 * d0 << " Nm s/rad";
    d_high << "active / passive with Dtilde = " << 2.0 * d0 << " Nm s/rad";
    r.metrics.push_back({d_low.str(), ratio_low_d, "", stop_low_d ? "safe stop" : ""});
    r.metrics.push_back({d_high.str(), ratio_high_d, "", stop_high_d ? "safe stop" : ""});
    std::ostringstream d_half;
    d_half << "active / passive with Dtilde = " << 0.5 * d0 << " Nm s/rad";
    r.metrics.push_back({d_half.str(), ratio_half_d, "", active_half_d.safe_stop ? "safe stop" : ""});
    r.metrics.push_back({"Dtilde / 2: hand-to-grasp distance RMS", 1e3 * rms(active_half_d.follow_error_m), "mm", ""});
    add_estimate_summary(r, active_half_d, "Dtilde / 2: ");
    r.metrics.push_back({"active / passive with Mtilde = M / 2 (alpha 0.5)", ratio_half_m, "", stop_half_m ? "safe stop" : "seed 000's lower bound"});
    r.metrics.push_back({"active / passive with eq. (5)'s damping of the measured velocity", rms(active_measured.force_n) / rms(passive.force_n),
                         "", active_measured.safe_stop ? "safe stop" : "the default damps qd_ref"});
    r.metrics.push_back({"eq. (5)'s measured-velocity damping: hand-to-grasp distance RMS", 1e3 * rms(active_measured.follow_error_m), "mm",
                         "active, qd_ref damping: " + std::to_string(1e3 * rms(active.follow_error_m)) + " mm"});
    add_estimate_summary(r, active_measured, "eq. (5)'s measured-velocity damping: ");
    r.metrics.push_back({"17-bit motor encoders: active / passive", rms(active_fine.force_n) / rms(passive_fine.force_n), "",
                         (passive_fine.safe_stop || active_fine.safe_stop) ? "safe stop" : "passive with the same encoders"});
    add_estimate_summary(r, active_fine, "17-bit motor encoders: ");
    std::ostringstream t_cfg, t_high;
    t_cfg << "admittance on the true hand torque, Dtilde = " << d0 << ": active / passive";
    t_high << "admittance on the true hand torque, Dtilde = " << 2.0 * d0 << ": active / passive";
    r.metrics.push_back({t_cfg.str(), ratio_true, "", stop_true ? "safe stop" : "analysis only: what the admittance delivers"});
    r.metrics.push_back({t_high.str(), ratio_true_high_d, "", stop_true_high_d ? "safe stop" : ""});
  }
  r.metrics.push_back({"safe stops in the rotor runs", (passive_na.safe_stop ? 1.0 : 0.0) + (active_na.safe_stop ? 1.0 : 0.0) +
                       (passive_nr.safe_stop ? 1.0 : 0.0) + (active_nr.safe_stop ? 1.0 : 0.0), "", ""});
  if (ratio > 0.5) {
    std::ostringstream note;
    note << std::setprecision(3) << "Misses the paper's ratio (active about half of passive): " << ratio
         << ". The admittance driven by the true hand torque gives " << ratio_true << " at the same Dtilde ("
         << d0 << " Nm s/rad) and " << ratio_true_high_d << " at " << 2.0 * d0
         << ": the difference to the measured ratio is what the estimate costs, the rest is the admittance's damping.";
    r.notes.push_back(note.str());
  }
  // One CSV with both runs' forces side by side for the plot.
  active_csv.write(o.out_dir / "fig6_active.csv");
  passive_csv.write(o.out_dir / "fig6_passive.csv");
  Csv both({"t_s", "force_passive_n", "force_active_n"});
  for (std::size_t k = 0; k < std::min(passive.force_n.size(), active.force_n.size()); ++k) {
    both.row({static_cast<double>(k) * config.settings.host_cycle_s, passive.force_n[k], active.force_n[k]});
  }
  finish(r, o, both, "fig6: operator force, passive vs active lead-through", {"force_passive_n,force_active_n"}, start,
         passive.duration_s + active.duration_s + passive_na.duration_s + active_na.duration_s + passive_nr.duration_s +
             active_nr.duration_s + 6.0 * active.duration_s + passive_fine.duration_s + active_fine.duration_s);
  return r;
}

// ---- fig5: the admittance's contribution ------------------------------------------------------

ScenarioResult run_fig5(const RunOptions& o) {
  const auto start = Clock::now();
  ScenarioResult r{"fig5", "Seed 000 Fig. 5: the admittance controller's contribution during a guided motion", {}, {}, {}, {}, {}, 0, 0, cpu_s()};
  SimConfig config = load(o, "demo.yaml");
  const int n = config.robot.model.actuated_joints();
  const int detail = 0;  // joint 1: the base rotation carries most of the square's x motion
  Csv csv(guided_columns(n, true));
  GuidedOptions g;
  g.mode = HostMode::active;
  g.duration_s = o.duration_s.value_or(5.0);
  g.name = "fig5";
  g.csv = &csv;
  g.detail_joint = detail;
  const GuidedRun run = guided(config, o, g);
  double pd_sum = 0.0, ff_sum = 0.0, op_sum = 0.0;
  for (int j = 0; j < n; ++j) {
    pd_sum += run.pd_rms_nm[static_cast<std::size_t>(j)];
    ff_sum += run.feedforward_rms_nm[static_cast<std::size_t>(j)];
    op_sum += run.operator_rms_nm[static_cast<std::size_t>(j)];
  }
  r.metrics.push_back({"PD (admittance) torque RMS, joint 1", run.pd_rms_nm[detail], "Nm", ""});
  r.metrics.push_back({"friction feedforward + dither RMS, joint 1", run.feedforward_rms_nm[detail], "Nm", ""});
  r.metrics.push_back({"operator torque RMS, joint 1", run.operator_rms_nm[detail], "Nm", ""});
  r.metrics.push_back({"admittance share of the assist, all joints", pd_sum / (pd_sum + ff_sum), "", "RMS PD / (RMS PD + RMS feedforward)"});
  r.metrics.push_back({"operator torque RMS summed over joints", op_sum, "Nm", ""});
  add_estimate_metrics(r, run, config.robot.model, "");
  finish(r, o, csv, "fig5: joint 1 in active lead-through: admittance reference and torque terms",
         {"tau_true_nm_1,tau_hat_nm_1", "qd_ref_rad_s,qd_rad_s", "pd_torque_nm,friction_ff_dither_nm"}, start, run.duration_s);
  return r;
}

// ---- wall: stiff contact -----------------------------------------------------------------------

ScenarioResult run_wall(const RunOptions& o) {
  const auto start = Clock::now();
  ScenarioResult r{"wall", "Stiff contact: active lead-through pressing on a table, Mtilde = M vs 0.3 M", {}, {}, {}, {}, {}, 0, 0, cpu_s()};
  const double duration = o.duration_s.value_or(3.0);
  auto configure = [&](bool unsafe) {
    SimConfig c = load(o, "demo.yaml");
    // The hand presses the flange 3 cm down into a table 1 cm below it (stiff: 1e5 N/m).
    OperatorHandParameters& h = *c.plant.hand;
    h.waypoints = {{0.0, Eigen::Vector3d::Zero()}, {0.3, Eigen::Vector3d::Zero()}, {1.0, Eigen::Vector3d(0, 0, -0.03)}};
    Simulation probe(c.robot, c.plant, c.initial_position, c.settings);
    const double z0 = grasp_position(probe).z();
    WallParameters wall;
    wall.contact = h.grasp;
    wall.normal = Eigen::Vector3d::UnitZ();
    wall.offset_m = z0 - 0.01;
    wall.stiffness_n_m = 1e5;
    wall.damping_ns_m = 50.0;
    c.plant.walls = {wall};
    if (unsafe) {
      c.settings.coordinator.test_only_allow_unsafe_inertia = true;
      c.settings.coordinator.test_only_inertia_factor = 0.6;  // with alpha = 0.5: Mtilde = 0.3 M
      c.settings.coordinator.admittance.inertia_scale = 0.5;
    }
    return c;
  };
  Csv safe_csv(guided_columns(7, false)), unsafe_csv(guided_columns(7, false));
  GuidedOptions g;
  g.mode = HostMode::active;
  g.duration_s = duration;
  g.name = "wall alpha 1";
  g.csv = &safe_csv;
  const GuidedRun safe = guided(configure(false), o, g);
  g.name = "wall alpha 0.3";
  g.csv = &unsafe_csv;
  const GuidedRun unsafe = guided(configure(true), o, g);
  // Oscillation of the contact force in the last second (steady pressing).
  auto tail_std = [](const std::vector<double>& v) {
    const std::size_t k = v.size() > 1000 ? v.size() - 1000 : 0;
    double mean = 0.0;
    for (std::size_t i = k; i < v.size(); ++i) mean += v[i];
    mean /= static_cast<double>(v.size() - k);
    double s = 0.0;
    for (std::size_t i = k; i < v.size(); ++i) s += (v[i] - mean) * (v[i] - mean);
    return std::sqrt(s / static_cast<double>(v.size() - k));
  };
  // Fraction of the last second with no contact (the force at 0: the arm bounced off).
  auto tail_lost = [](const std::vector<double>& v) {
    const std::size_t k = v.size() > 1000 ? v.size() - 1000 : 0;
    std::size_t lost = 0;
    for (std::size_t i = k; i < v.size(); ++i) lost += v[i] <= 0.0 ? 1u : 0u;
    return v.size() > k ? static_cast<double>(lost) / static_cast<double>(v.size() - k) : kNaN;
  };
  const double lost_full = tail_lost(safe.wall_force_n), lost_light = tail_lost(unsafe.wall_force_n);
  const double std_full_n = tail_std(safe.wall_force_n);
  const double std_light_n = tail_std(unsafe.wall_force_n);
  r.metrics.push_back({"wall force peak, Mtilde = M", safe.peak_wall_force_n, "N", ""});
  r.metrics.push_back({"wall force std in the last 1 s, Mtilde = M", std_full_n, "N", "bounded: no growing oscillation"});
  r.metrics.push_back({"wall force peak, Mtilde = 0.3 M (test-only override)", unsafe.peak_wall_force_n, "N", ""});
  r.metrics.push_back({"wall force std in the last 1 s, Mtilde = 0.3 M", std_light_n, "N", ""});
  const double fluctuation_ratio = std_light_n / std_full_n;
  r.metrics.push_back({"wall force std, 0.3 M / M", fluctuation_ratio, "", ""});
  r.metrics.push_back({"share of the last 1 s without contact, Mtilde = M", lost_full, "", "force 0: bounced off the table"});
  r.metrics.push_back({"share of the last 1 s without contact, Mtilde = 0.3 M", lost_light, "", ""});
  r.metrics.push_back({"safe stop, Mtilde = M", safe.safe_stop ? 1.0 : 0.0, "", ""});
  r.metrics.push_back({"safe stop, Mtilde = 0.3 M", unsafe.safe_stop ? 1.0 : 0.0, "", ""});
  add_estimate_metrics(r, safe, load(o, "demo.yaml").robot.model, "Mtilde = M: ");
  if (fluctuation_ratio >= 2.0 && !unsafe.safe_stop) {
    std::ostringstream n;
    n << std::setprecision(3) << "With Mtilde = 0.3 M the contact force fluctuates " << fluctuation_ratio
      << " times as much as with Mtilde = M (std " << std_light_n << " vs " << std_full_n
      << " N in the last second), the arm bouncing on the table harder, and nothing stops: within this run seed"
         " 000's rule shows as a worse contact, not as a divergence (a longer run, --duration, shows whether it"
         " keeps bounded). In the last second the arm is off the table " << 100.0 * lost_light << " % of the time with"
         " Mtilde = 0.3 M and " << 100.0 * lost_full << " % with Mtilde = M.";
    r.notes.push_back(n.str());
  }
  if (fluctuation_ratio < 2.0 && !unsafe.safe_stop) {
    r.notes.push_back(
        "Mtilde = 0.3 M did not destabilise the contact here: this disagrees with the reason seed 000 gives for"
        " keeping Mtilde above M/2. Likely cause, not verified: the loop from the contact through each board's"
        " observer (bandwidth about 30 rad/s), the 1 kHz admittance and the boards' PD (30 rad/s) low-passes the"
        " contact force enough that the lighter virtual inertia stays stable against 1e5 N/m; the paper's robot"
        " closes a stiffer position loop. The test-only override (CoordinatorSettings::test_only_inertia_factor)"
        " is the only way to get there. Not tuned.");
  }
  Csv both({"t_s", "wall_force_alpha1_n", "wall_force_alpha03_n"});
  for (std::size_t k = 0; k < std::min(safe.wall_force_n.size(), unsafe.wall_force_n.size()); ++k) {
    both.row({static_cast<double>(k) * 1e-3, safe.wall_force_n[k], unsafe.wall_force_n[k]});
  }
  safe_csv.write(o.out_dir / "wall_alpha1.csv");
  unsafe_csv.write(o.out_dir / "wall_alpha03.csv");
  finish(r, o, both, "wall: contact force, Mtilde = M vs 0.3 M", {"wall_force_alpha1_n,wall_force_alpha03_n"}, start,
         safe.duration_s + unsafe.duration_s);
  return r;
}

// ---- the wrist bench (fig3, fig4) ----------------------------------------------------------------

struct BenchRun {
  std::vector<double> t, tau_true, tau_hat, qd;
  double onset_s = kNaN;       // |qd| above the motion threshold for 20 ms
  double onset_torque_nm = kNaN;
};

// force_n(t): the tangential push at 0.1 m; stop_at_onset ends the run 0.1 s after onset.
BenchRun bench(SimConfig config, const RunOptions& o, const std::vector<TimedVector>& force_profile, double duration_s,
               double dither_fraction, bool stop_at_onset, const char* name, Csv* csv) {
  config.plant.hand->waypoints = force_profile;
  config.settings.arm.board.dither_fraction = dither_fraction;
  Simulation sim(config.robot, config.plant, config.initial_position, config.settings);
  sim.coordinator().request_mode(HostMode::passive);
  Progress progress(name, duration_s, o.progress);
  BenchRun r;
  int moving_cycles = 0;
  while (sim.time_s() < duration_s) {
    sim.run_host_cycle();
    const double t = sim.time_s();
    const double tau_true = sim.arm().plant().hand_torque_nm()[0];
    const double tau_hat = sim.coordinator().estimated_external_torque_nm()[0];
    const double qd = sim.arm().plant().velocity()[0];
    r.t.push_back(t);
    r.tau_true.push_back(tau_true);
    r.tau_hat.push_back(tau_hat);
    r.qd.push_back(qd);
    moving_cycles = std::abs(qd) > 0.02 ? moving_cycles + 1 : 0;
    if (std::isnan(r.onset_s) && moving_cycles == 20) {
      r.onset_s = t - 0.019;
      r.onset_torque_nm = r.tau_true[r.tau_true.size() - 20];
    }
    if (csv) csv->row({t, tau_true, tau_hat, qd, sim.arm().node(0).module().terms().dither_nm.to_double()});
    progress.update(t);
    if (stop_at_onset && !std::isnan(r.onset_s) && t > r.onset_s + 0.1) break;
  }
  return r;
}

std::vector<TimedVector> push(std::vector<std::pair<double, double>> torque_nm_at) {
  std::vector<TimedVector> w;
  for (const auto& [t, tau] : torque_nm_at) w.push_back({t, Eigen::Vector3d(0.0, tau / 0.1, 0.0)});  // lever 0.1 m
  return w;
}

ScenarioResult run_fig4(const RunOptions& o) {
  const auto start = Clock::now();
  ScenarioResult r{"fig4", "Seed 000 Fig. 4: operator torque needed to start a wrist joint, without and with dither", {}, {}, {}, {}, {}, 0, 0, cpu_s()};
  const SimConfig config = load(o, "wrist_bench_sim.yaml");
  const double duration = o.duration_s.value_or(6.0);
  // A slow ramp, 0.1 Nm/s, from zero: the torque at which the joint starts is read at onset.
  const auto profile = push({{0.0, 0.0}, {0.2, 0.0}, {0.2 + duration, 0.1 * duration}});
  Csv plain_csv({"t_s", "tau_true_nm", "tau_hat_nm", "qd_rad_s", "dither_nm"});
  Csv dither_csv({"t_s", "tau_true_nm", "tau_hat_nm", "qd_rad_s", "dither_nm"});
  const BenchRun plain = bench(config, o, profile, duration, 0.0, true, "fig4 no dither", &plain_csv);
  const double fraction = config.settings.arm.board.dither_fraction;
  const BenchRun dithered = bench(config, o, profile, duration, fraction, true, "fig4 dither", &dither_csv);
  // Whether the rotor (0.002 kg m^2 reflected, about the wrist link's own 0.0019 kg m^2 about
  // its axis) matters here, measured: the same pair with no rotor in the plant or the host's
  // model (passive: the boards' PD, the only parameter sized with it, is not used).
  const SimConfig no_rotor = without_rotors(config);
  const BenchRun plain_nr = bench(no_rotor, o, profile, duration, 0.0, true, "fig4 no dither, no rotor inertia", nullptr);
  const BenchRun dithered_nr = bench(no_rotor, o, profile, duration, fraction, true, "fig4 dither, no rotor inertia", nullptr);
  const double fs = config.plant.joints[0].friction->stiction_nm;
  r.metrics.push_back({"plant breakaway (LuGre Fs)", fs, "Nm", "sliding Fc " + std::to_string(config.plant.joints[0].friction->coulomb_nm) + " Nm"});
  r.metrics.push_back({"operator torque to start, no dither", plain.onset_torque_nm, "Nm", ""});
  r.metrics.push_back({"operator torque to start, dither", dithered.onset_torque_nm, "Nm", "dither " + std::to_string(fraction) + " of the modelled Coulomb, 15 Hz"});
  r.metrics.push_back({"with / without dither", dithered.onset_torque_nm / plain.onset_torque_nm, "", "paper: about 0.5"});
  const double ratio_nr = dithered_nr.onset_torque_nm / plain_nr.onset_torque_nm;
  r.metrics.push_back({"with / without dither, no rotor inertia", ratio_nr, "",
                       "start torques " + std::to_string(plain_nr.onset_torque_nm) + " and " + std::to_string(dithered_nr.onset_torque_nm) + " Nm"});
  {
    const double ratio = dithered.onset_torque_nm / plain.onset_torque_nm;
    const double coulomb_model_nm = config.robot.model.actuated(0).actuator.friction.coulomb_max_nm;
    std::ostringstream n;
    n << std::setprecision(3) << "Dither lowered the torque to start the wrist by " << plain.onset_torque_nm - dithered.onset_torque_nm
      << " Nm (ratio " << ratio << "), " << (plain.onset_torque_nm - dithered.onset_torque_nm) / (fraction * coulomb_model_nm)
      << " times the dither amplitude (" << fraction << " x " << coulomb_model_nm << " Nm modelled Coulomb).";
    if (ratio > 0.65) {
      n << " This is less than the paper's about half. Cause: the dither amplitude is a fraction of the modelled"
           " sliding friction (0.04 Nm) while the joint sticks up to its breakaway Fs = 1.4 Fc = 0.28 Nm; a square"
           " wave of that size can only bring the joint 0.04 Nm (plus the presliding it relaxes) closer to"
           " breakaway. The paper does not give its friction numbers; a joint whose breakaway exceeds the model by"
           " less, or a larger dither, would show more. Not tuned.";
      n << " The rotor inertia is not the cause: without it (plant and model) the ratio is " << ratio_nr << ".";
    }
    r.notes.push_back(n.str());
  }
  plain_csv.write(o.out_dir / "fig4_no_dither.csv");
  dither_csv.write(o.out_dir / "fig4_dither.csv");
  Csv both({"t_s", "tau_no_dither_nm", "qd_no_dither_rad_s", "tau_dither_nm", "qd_dither_rad_s"});
  for (std::size_t k = 0; k < std::min(plain.t.size(), dithered.t.size()); ++k) {
    both.row({plain.t[k], plain.tau_true[k], plain.qd[k], dithered.tau_true[k], dithered.qd[k]});
  }
  finish(r, o, both, "fig4: push ramp on the wrist, without and with dither",
         {"tau_no_dither_nm,tau_dither_nm", "qd_no_dither_rad_s,qd_dither_rad_s"}, start,
         [&] {
           double total = 0.0;
           for (const BenchRun* b : {&plain, &dithered, &plain_nr, &dithered_nr}) total += b->t.empty() ? 0.0 : b->t.back();
           return total;
         }());
  return r;
}

ScenarioResult run_fig3(const RunOptions& o) {
  const auto start = Clock::now();
  ScenarioResult r{"fig3", "Seed 000 Fig. 3: estimated vs true external torque on a wrist joint", {}, {}, {}, {}, {}, 0, 0, cpu_s()};
  const SimConfig config = load(o, "wrist_bench_sim.yaml");
  const double duration = o.duration_s.value_or(4.5);
  // The operator's hand (a 300 N/m spring-damper at 0.1 m from the axis) pushes sideways:
  // first 5 mm (1.5 N, 0.15 Nm, below the 0.28 Nm breakaway: the joint sticks), then it leads
  // the joint through 0.1 m at 0.1 m/s (about 1 rad/s), holds, and brings it back.
  SimConfig path_config = config;
  OperatorHandParameters& hand = *path_config.plant.hand;
  hand.mode = OperatorHandParameters::Mode::path;
  hand.stiffness_n_m = 300.0;
  hand.damping_ns_m = 5.0;
  hand.path_relative_to_start = true;
  auto at = [](double t, double y) { return TimedVector{t, Eigen::Vector3d(0.0, y, 0.0)}; };
  const std::vector<TimedVector> profile = {at(0.0, 0.0), at(0.3, 0.0), at(0.8, 0.005), at(1.3, 0.005),
                                            at(2.3, 0.105), at(2.8, 0.105), at(3.8, 0.005), at(4.0, 0.0)};
  struct Fig3Figures {
    double stuck_true = kNaN, stuck_hat = kNaN, moving_error = kNaN, latency_ms = kNaN;
  };
  auto figures = [](const BenchRun& run) {
    std::vector<double> moving_err, stuck_hat, stuck_true;
    double detect_s = kNaN;
    double first_moving_s = kNaN;
    for (std::size_t k = 0; k < run.t.size(); ++k) {
      const bool moving = std::abs(run.qd[k]) > 0.02;
      if (moving) {
        moving_err.push_back(run.tau_hat[k] - run.tau_true[k]);
        if (std::isnan(first_moving_s)) first_moving_s = run.t[k];
      } else if (std::isnan(first_moving_s) && run.t[k] > 0.8 && run.t[k] < 1.3) {
        stuck_hat.push_back(run.tau_hat[k]);
        stuck_true.push_back(run.tau_true[k]);
      }
      if (!std::isnan(first_moving_s) && std::isnan(detect_s) &&
          std::abs(run.tau_hat[k] - run.tau_true[k]) < 0.2 * std::abs(run.tau_true[k])) {
        detect_s = run.t[k];
      }
    }
    Fig3Figures f;
    f.stuck_true = stuck_true.empty() ? kNaN : stuck_true.back();
    f.stuck_hat = stuck_hat.empty() ? kNaN : rms(stuck_hat);
    f.moving_error = rms(moving_err);
    f.latency_ms = 1e3 * (detect_s - first_moving_s);
    return f;
  };
  Csv csv({"t_s", "tau_true_nm", "tau_hat_nm", "qd_rad_s", "dither_nm"});
  const BenchRun run = bench(path_config, o, profile, duration, config.settings.arm.board.dither_fraction, false, "fig3", &csv);
  const Fig3Figures paper = figures(run);
  r.metrics.push_back({"true torque while sticking", paper.stuck_true, "Nm", "below breakaway 0.28 Nm; hand spring stretched 5 mm"});
  r.metrics.push_back({"estimate while sticking (mean |tau_hat|)", paper.stuck_hat, "Nm", "paper: undetected (near 0)"});
  r.metrics.push_back({"estimate RMS error while moving", paper.moving_error, "Nm", ""});
  r.metrics.push_back({"detection latency (motion onset to within 20 %)", paper.latency_ms, "ms", ""});
  // The same push with the boards' presliding friction (the YuMi config's yumi_joint_6 values:
  // stiffness 1e4 Nm/rad, breakaway 0.28 Nm, v_s 0.015 rad/s): what the paper's static model
  // cannot see while the joint sticks.
  SimConfig presliding_config = path_config;
  for (host::Joint& joint : presliding_config.robot.model.joints) {
    if (joint.actuator.friction.sliding_half_band_nm() > 0.0) {
      joint.actuator.friction.presliding = host::FrictionModel::Presliding{1.0e4, 0.28, 0.015};
    }
  }
  Csv presliding_csv({"t_s", "tau_true_nm", "tau_hat_nm", "qd_rad_s", "dither_nm"});
  const BenchRun pre_run = bench(presliding_config, o, profile, duration, config.settings.arm.board.dither_fraction, false,
                                 "fig3 presliding", &presliding_csv);
  const Fig3Figures pre = figures(pre_run);
  r.metrics.push_back({"presliding: estimate while sticking (mean |tau_hat|)", pre.stuck_hat, "Nm", "the true torque above"});
  r.metrics.push_back({"presliding: estimate RMS error while moving", pre.moving_error, "Nm", ""});
  r.metrics.push_back({"presliding: detection latency", pre.latency_ms, "ms", ""});
  presliding_csv.write(o.out_dir / "fig3_presliding.csv");
  finish(r, o, csv, "fig3: wrist joint, estimated vs true external torque", {"tau_true_nm,tau_hat_nm", "qd_rad_s"}, start,
         (run.t.empty() ? 0.0 : run.t.back()) + (pre_run.t.empty() ? 0.0 : pre_run.t.back()));
  return r;
}

// ---- fig8: seed 001 Figure 8, free-floating vs fixed-base model ---------------------------------

struct Fig8Run {
  std::vector<double> t;
  std::vector<Eigen::Vector2d> force_true_n, force_hat_n;
  std::vector<Eigen::Vector2d> force_board_n;  // from the boards' own (unquantised) estimates
  std::vector<double> moment_hat_nm;           // the wrench's moment about z (truth 0)
  std::vector<Eigen::Vector3d> tau_hat_nm, tau_true_g_nm, tau_true_m_nm, qd_rad_s, base;
  std::vector<double> plant_q;  // every coordinate per cycle: the two runs' motions compared
  double peak_torque_command_nm = 0.0;
  bool torque_limited = false;
  bool safe_stop = false;
  double duration_s = 0.0;
};

// The seed's experiment on the air-floating robot: the boards hold the desired angles with the
// seed's PD (host mode hold); a scripted force pushes the end point; the host turns the joints'
// reaction-force-observer estimates into the end-point force. free_floating_model: the host
// runs the floating model (H_g, c_g in the observers' terms, J_g for the force); otherwise the
// fixed-base model (H_m, c_m of the arm on a fixed base, J_m). Either way the base's pose and
// velocity come from the plant (the seed's motion capture) for the Jacobians' world frame.
Fig8Run fig8_run(const SimConfig& c, bool free_floating_model, double duration_s, const RunOptions& o, const char* name) {
  const host::LoadedRobot& host_robot = free_floating_model ? c.robot : *c.fixed_base_robot;
  Simulation sim(c.robot, host_robot, c.plant, c.initial_position, c.settings);
  const host::Model& model = c.robot.model;
  const int nb = model.base_coordinates;
  const int n = model.actuated_joints();
  if (nb != 3 || n != 3) throw ScenarioError("fig8 needs a planar floating base with 3 joints (seed 001's robot)");
  host::Data data(model);
  host::WrenchEstimator wrench(model);
  host::VectorX q = host::VectorX::Zero(model.coordinates());
  host::VectorX qd = host::VectorX::Zero(model.coordinates());
  host::VectorX q_base(nb), qd_base(nb);
  host::Jacobian jm(6, n);
  host::VectorX tau_board = host::VectorX::Zero(n);
  if (!sim.coordinator().request_mode(HostMode::hold)) throw ScenarioError("the coordinator refused mode hold");
  Progress progress(name, duration_s, o.progress);
  Fig8Run r;
  while (sim.time_s() < duration_s) {
    const Plant& plant = sim.arm().plant();
    q_base = plant.position().head(nb);
    qd_base = plant.velocity().head(nb);
    // The coordinator of the fixed-base model has no base coordinates: it is told nothing.
    if (free_floating_model) sim.coordinator().set_base_state(q_base, qd_base);
    sim.run_host_cycle();
    const double t = sim.time_s();
    // The host's view: the base from motion capture (now), the joints as measured (their
    // states answering the previous cycle), the estimates as received.
    q.head(nb) = plant.position().head(nb);
    qd.head(nb) = plant.velocity().head(nb);
    q.tail(n) = sim.coordinator().measured_position_rad();
    qd.tail(n) = sim.coordinator().measured_velocity_rad_s();
    host::cycle_terms(model, data, q, qd);
    const host::VectorX& tau_hat = sim.coordinator().estimated_external_torque_nm();
    jm = data.J.rightCols(n);
    const host::Vector6& w = wrench.estimate_from(free_floating_model ? data.Jg : jm, tau_hat);
    r.force_hat_n.push_back(w.head<2>());
    r.moment_hat_nm.push_back(w[5]);
    // The same from the boards' estimates before the state frame's quantisation (the
    // boards' newest, one tick fresher than the host's: a diagnostic, not the stack's path).
    for (int j = 0; j < n; ++j) {
      tau_board[j] = sim.arm().node(static_cast<std::size_t>(j)).module().state().external_torque_nm.to_double();
    }
    r.force_board_n.push_back(wrench.estimate_from(free_floating_model ? data.Jg : jm, tau_board).head<2>());
    const Eigen::Vector3d f_true = plant.hand_force_n();
    r.t.push_back(t);
    r.force_true_n.push_back(f_true.head<2>());
    r.tau_hat_nm.push_back(tau_hat.head(3));
    // The joints' share of the true force: J_g^T F in the reduced (floating) dynamics, seed 001
    // eq. (6), and J_m^T F, what a torque sensor in each joint would read.
    r.tau_true_g_nm.push_back(data.Jg.topRows(3).transpose() * f_true);
    r.tau_true_m_nm.push_back(jm.topRows(3).transpose() * f_true);
    r.qd_rad_s.push_back(plant.velocity().tail(n));
    r.base.push_back(plant.position().head(nb));
    for (int k = 0; k < model.coordinates(); ++k) r.plant_q.push_back(plant.position()[k]);
    for (std::size_t j = 0; j < static_cast<std::size_t>(n); ++j) {
      const joint::TickTerms& terms = sim.arm().node(j).module().terms();
      r.peak_torque_command_nm = std::max(r.peak_torque_command_nm, std::abs(terms.torque_command_nm.to_double()));
      if ((sim.arm().node(j).module().state().status_flags & joint::status::kTorqueLimited) != 0) r.torque_limited = true;
    }
    if (sim.coordinator().status().safe_stop) r.safe_stop = true;
    progress.update(t);
  }
  r.duration_s = sim.time_s();
  return r;
}

ScenarioResult run_fig8(const RunOptions& o) {
  const auto start = Clock::now();
  ScenarioResult r{"fig8", "Seed 001 Fig. 8: contact force by the reaction force observer, free-floating vs fixed-base model", {}, {}, {}, {}, {}, 0, 0, cpu_s()};
  SimConfig config = load(o, "air_floating_sim.yaml");
  if (!config.fixed_base_robot) {
    throw ScenarioError(config.source.string() + ": fig8 needs fixed_base_robot (the fixed-base comparison model)");
  }
  if (!config.plant.hand || config.plant.hand->mode != OperatorHandParameters::Mode::force_profile) {
    throw ScenarioError(config.source.string() + ": fig8 needs a plant hand in mode force_profile on the end point");
  }
  // Seed 001's eq. (13) is a pure PD: no host-side settling integrator in hold.
  config.settings.coordinator.settle_rate_per_s = 0.0;
  const double duration = o.duration_s.value_or(3.0);
  // The contact (seed 001 Figs. 6-8): along -x, from 1.0 s to about 1.4 s. The seed does not
  // give its size; a 2 N pulse with 50 ms ramps (plausible for a push on a table-top robot).
  constexpr double kContactStart = 1.0, kContactEnd = 1.4, kPeakN = 2.0;
  auto pulse = [&](const Eigen::Vector3d& direction) {
    return std::vector<TimedVector>{{0.0, Eigen::Vector3d::Zero()},
                                    {kContactStart, Eigen::Vector3d::Zero()},
                                    {kContactStart + 0.05, kPeakN * direction},
                                    {kContactEnd - 0.05, kPeakN * direction},
                                    {kContactEnd, Eigen::Vector3d::Zero()}};
  };
  config.plant.hand->waypoints = pulse(-Eigen::Vector3d::UnitX());
  const Fig8Run free = fig8_run(config, true, duration, o, "fig8 free-floating model");
  const Fig8Run fixed = fig8_run(config, false, duration, o, "fig8 fixed-base model");
  // Diagnostic pair (not the seed's experiment): the same pulse sideways, along -y, whose line
  // of action passes about 0.65 m from the robot's centre of mass: the base turns and the two models differ
  // in J as well as in H.
  SimConfig side_config = config;
  side_config.plant.hand->waypoints = pulse(-Eigen::Vector3d::UnitY());
  const Fig8Run side_free = fig8_run(side_config, true, duration, o, "fig8 sideways, free-floating model");
  const Fig8Run side_fixed = fig8_run(side_config, false, duration, o, "fig8 sideways, fixed-base model");
  // Diagnostic pair: the seed's push with a PD four times softer, so that the joints move and
  // accelerate where H_g and H_m differ.
  SimConfig soft_config = config;
  BoardTuning& soft = soft_config.settings.arm.board;
  if (!soft.kp_nm_rad || !soft.kd_nms_rad) throw ScenarioError(config.source.string() + ": fig8 needs explicit PD gains (board.kp_nm_rad, kd_nms_rad)");
  soft.kp_nm_rad = 0.25 * *soft.kp_nm_rad;
  soft.kd_nms_rad = 0.25 * *soft.kd_nms_rad;
  const Fig8Run soft_free = fig8_run(soft_config, true, duration, o, "fig8 softer PD, free-floating model");
  const Fig8Run soft_fixed = fig8_run(soft_config, false, duration, o, "fig8 softer PD, fixed-base model");

  // The observers do not act on the control (hold: PD on fixed references), so both runs must
  // move the plant identically; the comparison is then of the models alone.
  double motion_difference = 0.0;
  for (std::size_t k = 0; k < std::min(free.plant_q.size(), fixed.plant_q.size()); ++k) {
    motion_difference = std::max(motion_difference, std::abs(free.plant_q[k] - fixed.plant_q[k]));
  }
  auto window_rms = [](const Fig8Run& run, double from_s, double to_s, auto error_of) {
    std::vector<double> e;
    for (std::size_t k = 0; k < run.t.size(); ++k) {
      if (run.t[k] >= from_s && run.t[k] <= to_s) e.push_back(error_of(k));
    }
    return rms(e);
  };
  auto force_error = [](const Fig8Run& run) {
    return [&run](std::size_t k) { return (run.force_hat_n[k] - run.force_true_n[k]).norm(); };
  };
  const double end = free.duration_s;
  const double free_rms = window_rms(free, kContactStart, end, force_error(free));
  const double fixed_rms = window_rms(fixed, kContactStart, end, force_error(fixed));
  const double free_contact = window_rms(free, kContactStart, kContactEnd, force_error(free));
  const double fixed_contact = window_rms(fixed, kContactStart, kContactEnd, force_error(fixed));
  const double true_contact = window_rms(free, kContactStart, kContactEnd, [&](std::size_t k) { return free.force_true_n[k].norm(); });
  double peak_true = 0.0, peak_free = 0.0, peak_fixed = 0.0;
  for (std::size_t k = 0; k < free.t.size(); ++k) {
    peak_true = std::max(peak_true, free.force_true_n[k].norm());
    peak_free = std::max(peak_free, free.force_hat_n[k].norm());
  }
  for (const Eigen::Vector2d& f : fixed.force_hat_n) peak_fixed = std::max(peak_fixed, f.norm());
  double base_travel = 0.0, base_yaw = 0.0, joint_travel = 0.0;
  for (std::size_t k = 0; k < free.t.size(); ++k) {
    base_travel = std::max(base_travel, free.base[k].head<2>().norm());
    base_yaw = std::max(base_yaw, std::abs(free.base[k][2]));
    for (int j = 0; j < 3; ++j) {
      joint_travel = std::max(joint_travel, std::abs(free.plant_q[k * 6 + 3 + static_cast<std::size_t>(j)] -
                                                     config.initial_position[3 + j]));
    }
  }
  auto board_error = [](const Fig8Run& run) {
    return [&run](std::size_t k) { return (run.force_board_n[k] - run.force_true_n[k]).norm(); };
  };
  const double free_board = window_rms(free, kContactStart, end, board_error(free));
  const double fixed_board = window_rms(fixed, kContactStart, end, board_error(fixed));
  const double model_difference =
      window_rms(free, kContactStart, end, [&](std::size_t k) { return (free.force_hat_n[k] - fixed.force_hat_n[k]).norm(); });
  const double free_moment = window_rms(free, kContactStart, end, [&](std::size_t k) { return free.moment_hat_nm[k]; });
  const double fixed_moment = window_rms(fixed, kContactStart, end, [&](std::size_t k) { return fixed.moment_hat_nm[k]; });
  // How far the two models are apart at the seed's posture: inertia seen by each joint and the
  // Jacobian's change (relative Frobenius norm of J_g - J_m, linear rows).
  std::array<double, 3> inertia_ratio{};
  double jacobian_change = 0.0;
  {
    const host::Model& fm = config.robot.model;
    host::Data fd(fm), bd(config.fixed_base_robot->model);
    const host::VectorX q0 = config.initial_position;
    host::cycle_terms(fm, fd, q0, host::VectorX::Zero(fm.coordinates()));
    const host::VectorX qa = config.initial_position.tail(3);
    host::cycle_terms(config.fixed_base_robot->model, bd, qa, host::VectorX::Zero(3));
    for (int j = 0; j < 3; ++j) inertia_ratio[static_cast<std::size_t>(j)] = fd.Hg(j, j) / bd.M(j, j);
    jacobian_change = (fd.Jg.topRows(3) - fd.J.topRows(3).rightCols(3)).norm() / fd.J.topRows(3).rightCols(3).norm();
  }
  // The error of the observers' low-pass alone: the true force through g / (s + g) (backward
  // Euler at the host cycle, as the boards' filter), against the true force.
  double lag_rms = 0.0;
  {
    const double g_rad_s = config.robot.model.actuated(0).actuator.observer.cutoff_rad_s;
    const double alpha = g_rad_s * config.settings.host_cycle_s / (1.0 + g_rad_s * config.settings.host_cycle_s);
    Eigen::Vector2d z = Eigen::Vector2d::Zero();
    std::vector<double> e;
    for (std::size_t k = 0; k < free.t.size(); ++k) {
      z += alpha * (free.force_true_n[k] - z);
      if (free.t[k] >= kContactStart) e.push_back((z - free.force_true_n[k]).norm());
    }
    lag_rms = rms(e);
  }
  const double soft_free_rms = window_rms(soft_free, kContactStart, end, force_error(soft_free));
  const double soft_fixed_rms = window_rms(soft_fixed, kContactStart, end, force_error(soft_fixed));
  double soft_travel = 0.0;
  for (std::size_t k = 0; k < soft_free.t.size(); ++k) {
    for (int j = 0; j < 3; ++j) {
      soft_travel = std::max(soft_travel, std::abs(soft_free.plant_q[k * 6 + 3 + static_cast<std::size_t>(j)] -
                                                   config.initial_position[3 + j]));
    }
  }
  const double side_free_rms = window_rms(side_free, kContactStart, end, force_error(side_free));
  const double side_fixed_rms = window_rms(side_fixed, kContactStart, end, force_error(side_fixed));
  // How much the base's freedom changes the joints' share of the contact force: |(J_g - J_m)^T F|
  // relative to |J_m^T F| at the peak of the pulse.
  auto torque_share_change = [](const Fig8Run& run) {
    std::size_t k_peak = 0;
    for (std::size_t k = 0; k < run.t.size(); ++k) {
      if (run.force_true_n[k].norm() > run.force_true_n[k_peak].norm()) k_peak = k;
    }
    return (run.tau_true_g_nm[k_peak] - run.tau_true_m_nm[k_peak]).norm() / run.tau_true_m_nm[k_peak].norm();
  };
  const std::string window = "from contact (1.0 s) to the end";
  r.metrics.push_back({"contact force peak (true)", peak_true, "N", "along -x, 1.0 to 1.4 s; seed gives no size"});
  r.metrics.push_back({"force error RMS, free-floating model (H_g, J_g)", free_rms, "N", window});
  r.metrics.push_back({"force error RMS, fixed-base model (H_m, J_m)", fixed_rms, "N", window});
  r.metrics.push_back({"fixed-base / free-floating RMS error", fixed_rms / free_rms, "", "seed 001: free-floating clearly better"});
  r.metrics.push_back({"force error RMS during contact, free-floating", free_contact, "N", "true force RMS " + std::to_string(true_contact) + " N"});
  r.metrics.push_back({"force error RMS during contact, fixed-base", fixed_contact, "N", ""});
  r.metrics.push_back({"estimated force peak, free-floating", peak_free, "N", ""});
  r.metrics.push_back({"estimated force peak, fixed-base", peak_fixed, "N", ""});
  r.metrics.push_back({"force error RMS from the boards' unquantised estimates, free-floating", free_board, "N",
                       "diagnostic: before the state frame's tau_ext step"});
  r.metrics.push_back({"force error RMS from the boards' unquantised estimates, fixed-base", fixed_board, "N",
                       "ratio " + std::to_string(fixed_board / free_board)});
  r.metrics.push_back({"RMS difference between the two models' force estimates", model_difference, "N", window});
  r.metrics.push_back({"force error RMS of the low-pass alone (true force through g / (s + g))", lag_rms, "N",
                       window + "; the share of the error both models have"});
  r.metrics.push_back({"estimated moment about z RMS, free-floating", free_moment, "Nm", "truth 0 (a point force)"});
  r.metrics.push_back({"estimated moment about z RMS, fixed-base", fixed_moment, "Nm", ""});
  r.metrics.push_back({"norm(J_g - J_m) / norm(J_m) at the seed's posture", jacobian_change, "", "linear rows, Frobenius norm"});
  for (std::size_t j = 0; j < 3; ++j) {
    r.metrics.push_back({"H_g / H_m, joint " + std::to_string(j + 1) + " (diagonal, seed's posture)", inertia_ratio[j], "", ""});
  }
  r.metrics.push_back({"norm((J_g - J_m)^T F) / norm(J_m^T F) at the pulse's peak, push along -x", torque_share_change(free), "",
                       "what the base's freedom changes in the joints' torques"});
  r.metrics.push_back({"diagnostic push along -y: force error RMS, free-floating", side_free_rms, "N", window});
  r.metrics.push_back({"diagnostic push along -y: force error RMS, fixed-base", side_fixed_rms, "N",
                       "ratio " + std::to_string(side_fixed_rms / side_free_rms)});
  r.metrics.push_back({"norm((J_g - J_m)^T F) / norm(J_m^T F) at the pulse's peak, push along -y", torque_share_change(side_free), "", ""});
  r.metrics.push_back({"diagnostic PD / 4, push along -x: force error RMS, free-floating", soft_free_rms, "N",
                       "joints deflect up to " + std::to_string(soft_travel * 180.0 / std::numbers::pi) + " deg"});
  r.metrics.push_back({"diagnostic PD / 4, push along -x: force error RMS, fixed-base", soft_fixed_rms, "N",
                       "ratio " + std::to_string(soft_fixed_rms / soft_free_rms)});
  for (int j = 0; j < 3; ++j) {
    const auto tau_error = [j](const Fig8Run& run) {
      return [&run, j](std::size_t k) { return run.tau_hat_nm[k][j] - run.tau_true_g_nm[k][j]; };
    };
    r.metrics.push_back({"joint " + std::to_string(j + 1) + " torque error RMS, free-floating / fixed-base",
                         window_rms(free, kContactStart, end, tau_error(free)), "Nm",
                         "fixed-base " + std::to_string(window_rms(fixed, kContactStart, end, tau_error(fixed))) +
                             " Nm; truth J_g^T F"});
  }
  r.metrics.push_back({"base travel (largest)", 1e3 * base_travel, "mm", "yaw " + std::to_string(base_yaw * 180.0 / std::numbers::pi) + " deg"});
  r.metrics.push_back({"largest joint deflection", joint_travel * 180.0 / std::numbers::pi, "deg",
                       "PD Kp " + std::to_string(config.settings.arm.board.kp_nm_rad.value_or(kNaN)) + " Nm/rad, Kd " +
                           std::to_string(config.settings.arm.board.kd_nms_rad.value_or(kNaN)) + " Nm s/rad"});
  r.metrics.push_back({"largest joint torque command", std::max(free.peak_torque_command_nm, fixed.peak_torque_command_nm), "Nm",
                       (free.torque_limited || fixed.torque_limited) ? "torque limit reached" : "below the 0.85 Nm limit"});
  r.metrics.push_back({"plant motion difference between the runs", motion_difference, "rad or m", "0: same motion, only the model differs"});
  r.metrics.push_back({"safe stops", (free.safe_stop ? 1.0 : 0.0) + (fixed.safe_stop ? 1.0 : 0.0), "", ""});

  {
    double joint1_peak_nm = 0.0;  // the true J_g^T F on joint 1, which J_m^T F puts near 0 here
    for (const Eigen::Vector3d& tau : free.tau_true_g_nm) joint1_peak_nm = std::max(joint1_peak_nm, std::abs(tau[0]));
    std::ostringstream n;
    n << std::setprecision(3);
    if (fixed_rms / free_rms < 1.3) {
      n << "Disagrees with seed 001 (the free-floating model clearly better): for the seed's push along -x the"
           " fixed-base model's RMS force error is only " << fixed_rms / free_rms << " times the free-floating"
           " model's (" << fixed_rms << " vs " << free_rms << " N). Causes, measured in this run: (1) at the"
           " seed's posture the end point lies on the base's x axis, so a push along -x passes about 1 cm from the"
           " robot's centre of mass and mostly translates it; the base's freedom changes the joints' share of"
           " that force by only " << torque_share_change(free) << " of |J_m^T F| (joint 1 feels at most " <<
           joint1_peak_nm << " Nm), although the models differ much (H_g / H_m on the"
           " diagonal " << inertia_ratio[0] << ", " << inertia_ratio[1] << ", " << inertia_ratio[2] << "; |J_g - J_m|"
           " / |J_m| = " << jacobian_change << "); (2) the seed's PD, read as mA per degree (" <<
           config.settings.arm.board.kp_nm_rad.value_or(kNaN) << " Nm/rad), keeps the joints within " <<
           joint_travel * 180.0 / std::numbers::pi << " deg, so the inertia terms where H_g and H_m differ stay"
           " small: with a PD four times softer the joints move up to " << soft_travel * 180.0 / std::numbers::pi
        << " deg and the ratio becomes " << soft_fixed_rms / soft_free_rms << " (" << soft_fixed_rms << " vs "
        << soft_free_rms << " N); (3) most of the error is common to both models: the observer's low-pass (g = 50 rad/s) lags"
           " the 50 ms ramps (the true force through that filter alone is " << lag_rms << " N RMS off), and at rest after the push joint 2 keeps an offset, friction the boards' Coulomb model"
           " reads as 0 at rest. The"
           " same pulse sideways (along -y, about 0.65 m from the centre of mass) changes the joints' share by " <<
           torque_share_change(side_free) << ", and there the fixed-base model's error is " <<
           side_fixed_rms / side_free_rms << " times the free-floating one's (" << side_fixed_rms << " vs " <<
           side_free_rms << " N): the seed's claim holds whenever the contact turns the base. The seed's"
           " Table 1 is unreadable and its force size and PD units are not given, so its robot may have had a"
           " lighter base or a softer loop; not tuned.";
    } else {
      n << "Agrees with seed 001: the fixed-base model's RMS force error is " << fixed_rms / free_rms
        << " times the free-floating model's.";
    }
    r.notes.push_back(n.str());
    r.notes.push_back(
        "Setup: seed 001's air-floating robot (models/air_floating_planar: 12 kg base, Table 1 partly unreadable,"
        " plausible values), the firmware's reaction force observer on each joint at 1 kHz (g = 50 rad/s), the"
        " host at 1 kHz over the CAN FD bus, hold mode with the seed's PD at [45 -90 45] deg. The host turns the"
        " received estimates into the end-point wrench (host::WrenchEstimator, Fx, Fy and the moment from the"
        " three joints, seed 001 eq. 6) with J_g (free-floating: H_g and c_g in the boards' observer terms) or"
        " J_m (fixed-base model: air_floating_planar_fixed_base.yaml, H_m and c_m); the base's pose and velocity"
        " come from the plant, as the seed's motion capture. The truth is the plant's scripted end-point force."
        " The observers do not act on the control, so both runs move the plant identically (difference 0), and"
        " the plant's base starts at rest (the seed's constant drift does not change the joint dynamics).");
  }
  Csv csv({"t_s", "fx_true_n", "fy_true_n", "fx_free_n", "fy_free_n", "fx_fixed_n", "fy_fixed_n",
           "tau_true_g_nm_1", "tau_true_g_nm_2", "tau_true_g_nm_3", "tau_true_m_nm_1", "tau_true_m_nm_2", "tau_true_m_nm_3",
           "tau_free_nm_1", "tau_free_nm_2", "tau_free_nm_3", "tau_fixed_nm_1", "tau_fixed_nm_2", "tau_fixed_nm_3",
           "qd_rad_s_1", "qd_rad_s_2", "qd_rad_s_3", "base_x_m", "base_y_m", "base_yaw_rad",
           "side_fx_true_n", "side_fy_true_n", "side_fx_free_n", "side_fy_free_n", "side_fx_fixed_n", "side_fy_fixed_n"});
  const std::size_t rows = std::min({free.t.size(), fixed.t.size(), side_free.t.size(), side_fixed.t.size()});
  for (std::size_t k = 0; k < rows; ++k) {
    std::vector<double> row = {free.t[k], free.force_true_n[k].x(), free.force_true_n[k].y(), free.force_hat_n[k].x(),
                               free.force_hat_n[k].y(), fixed.force_hat_n[k].x(), fixed.force_hat_n[k].y()};
    for (int j = 0; j < 3; ++j) row.push_back(free.tau_true_g_nm[k][j]);
    for (int j = 0; j < 3; ++j) row.push_back(free.tau_true_m_nm[k][j]);
    for (int j = 0; j < 3; ++j) row.push_back(free.tau_hat_nm[k][j]);
    for (int j = 0; j < 3; ++j) row.push_back(fixed.tau_hat_nm[k][j]);
    for (int j = 0; j < 3; ++j) row.push_back(free.qd_rad_s[k][j]);
    for (int j = 0; j < 3; ++j) row.push_back(free.base[k][j]);
    for (const Eigen::Vector2d& f : {side_free.force_true_n[k], side_free.force_hat_n[k], side_fixed.force_hat_n[k]}) {
      row.push_back(f.x());
      row.push_back(f.y());
    }
    csv.row(std::move(row));
  }
  finish(r, o, csv, "fig8: air-floating robot, contact force by the RFOB: free-floating vs fixed-base model",
         {"qd_rad_s_1,qd_rad_s_2,qd_rad_s_3", "tau_true_g_nm_1,tau_free_nm_1,tau_fixed_nm_1",
          "tau_true_g_nm_2,tau_free_nm_2,tau_fixed_nm_2", "tau_true_g_nm_3,tau_free_nm_3,tau_fixed_nm_3",
          "fx_true_n,fx_free_n,fx_fixed_n", "fy_true_n,fy_free_n,fy_fixed_n",
          "side_fy_true_n,side_fy_free_n,side_fy_fixed_n"},
         start, free.duration_s + fixed.duration_s + side_free.duration_s + side_fixed.duration_s + soft_free.duration_s +
                    soft_fixed.duration_s);
  return r;
}

// ---- energy: the plant's integration error in free motion -------------------------------------

struct EnergyRun {
  std::vector<double> t, relative_error;  // (E(t) - E0) / peak kinetic energy
  double worst = 0.0;                     // largest |E - E0| / peak kinetic energy
  double final = 0.0;                     // the same at the end: the drift
  double worst_j = 0.0;
  double peak_kinetic_j = 0.0;
  double e0_j = 0.0;
  double peak_joint_speed_rad_s = 0.0;
  long steps = 0;
};

// The plant alone (no boards: they would put energy in) with friction, hand and walls removed and
// the motors at zero current, so that only the rigid body (gravity included, rotor inertia
// included) moves: its energy E = T + V + sum 1/2 N^2 J_rotor qd_i^2 is conserved exactly by the
// equations, and whatever changes is the integrator's error. A motor push (push_current_a for
// push_s) gives a robot without gravity in its plane something to do; E0 is taken after it.
EnergyRun free_motion(const host::LoadedRobot& robot, PlantParameters p, const Eigen::VectorXd& q0, double step_s,
                      double duration_s, const std::vector<double>& push_current_a, double push_s) {
  p.step_s = step_s;
  p.hand.reset();
  p.walls.clear();
  for (JointParameters& j : p.joints) j.friction.reset();
  auto model = std::make_shared<HostRigidBodyModel>(robot.model);
  Plant plant(model, p, q0);
  const int nb = p.free_coordinates;
  auto energy = [&]() {
    double rotor = 0.0;
    for (std::size_t j = 0; j < plant.joint_count(); ++j) {
      const double v = plant.velocity()[nb + static_cast<int>(j)];
      rotor += 0.5 * plant.motor(j).reflected_inertia_kgm2() * v * v;
    }
    const double kinetic = model->kinetic_energy_j(plant.position(), plant.velocity()) + rotor;
    return std::pair<double, double>{kinetic, kinetic + model->potential_energy_j(plant.position())};
  };
  for (std::size_t j = 0; j < push_current_a.size(); ++j) plant.command_current_a(j, push_current_a[j]);
  const auto push_steps = static_cast<long>(std::lround(push_s / step_s));
  for (long i = 0; i < push_steps; ++i) plant.step();
  for (std::size_t j = 0; j < plant.joint_count(); ++j) plant.command_current_a(j, 0.0);
  // The current loop (first order, 0.1 ms) decays in a few steps; 2 ms leave it below 1e-8.
  const auto settle_steps = static_cast<long>(std::lround(2e-3 / step_s));
  for (long i = 0; i < settle_steps; ++i) plant.step();
  EnergyRun r;
  r.e0_j = energy().second;
  std::vector<double> error_j;
  const auto steps = static_cast<long>(std::lround(duration_s / step_s));
  const long every = std::max(1L, static_cast<long>(std::lround(1e-3 / step_s)));
  for (long i = 1; i <= steps; ++i) {
    plant.step();
    const auto [kinetic, total] = energy();
    r.peak_kinetic_j = std::max(r.peak_kinetic_j, kinetic);
    r.peak_joint_speed_rad_s = std::max(r.peak_joint_speed_rad_s, plant.velocity().tail(static_cast<Eigen::Index>(plant.joint_count())).cwiseAbs().maxCoeff());
    r.worst_j = std::max(r.worst_j, std::abs(total - r.e0_j));
    if (i % every == 0 || i == steps) {
      r.t.push_back(static_cast<double>(i) * step_s);
      error_j.push_back(total - r.e0_j);
    }
  }
  r.steps = steps;
  for (double e : error_j) r.relative_error.push_back(e / r.peak_kinetic_j);
  r.worst = r.worst_j / r.peak_kinetic_j;
  r.final = error_j.empty() ? 0.0 : error_j.back() / r.peak_kinetic_j;
  return r;
}

ScenarioResult run_energy(const RunOptions& o) {
  const auto start = Clock::now();
  ScenarioResult r{"energy", "The plant's energy error in free motion (integration at 10 kHz)", {}, {}, {}, {}, {}, 0, 0, cpu_s()};
  const double duration = o.duration_s.value_or(10.0);
  // The YuMi arm released at rest from the demo's posture under gravity, frictionless: a
  // chaotic 7-joint swing. And seed 001's floating robot, pushed by its motors for 0.2 s and
  // then free: base and arm exchange momentum without gravity in the plane.
  const SimConfig yumi = load(o, "demo.yaml");
  const SimConfig floating = load_sim_config(o.source_dir / "sim/config/air_floating_sim.yaml");
  const std::vector<double> push = {0.3, -0.2, 0.05};  // A for 0.2 s: joints up to about 2 rad/s
  // The YuMi arm without gravity, pushed by its motors for 0.2 s; frictionless, the light wrist
  // joints take up speed from the others (a 10 times larger push whirls them at 36 rad/s).
  host::LoadedRobot weightless = yumi.robot;
  weightless.model.gravity_m_s2.setZero();
  const std::vector<double> yumi_push = {0.03, -0.03, 0.03, 0.02, 0.0, 0.0, 0.0};  // A for 0.2 s, joints 1-4
  const double h = yumi.plant.step_s;
  const EnergyRun w10 = free_motion(weightless, yumi.plant, yumi.initial_position, h, duration, yumi_push, 0.2);
  const EnergyRun w20 = free_motion(weightless, yumi.plant, yumi.initial_position, h / 2, duration, yumi_push, 0.2);
  const EnergyRun y10 = free_motion(yumi.robot, yumi.plant, yumi.initial_position, h, duration, {}, 0.0);
  const EnergyRun y20 = free_motion(yumi.robot, yumi.plant, yumi.initial_position, h / 2, duration, {}, 0.0);
  const EnergyRun f10 = free_motion(floating.robot, floating.plant, floating.initial_position, floating.plant.step_s, duration, push, 0.2);
  const EnergyRun f20 = free_motion(floating.robot, floating.plant, floating.initial_position, floating.plant.step_s / 2, duration, push, 0.2);
  auto step_note = [](double s) { return std::to_string(static_cast<int>(std::lround(1.0 / s))) + " Hz step"; };
  auto report = [&](const std::string& what, const EnergyRun& full, const EnergyRun& half, double step_s, const std::string& speed_note) {
    r.metrics.push_back({what + ": peak kinetic energy", full.peak_kinetic_j, "J", "the energy scale"});
    r.metrics.push_back({what + ": peak joint speed", full.peak_joint_speed_rad_s, "rad/s", speed_note});
    std::ostringstream after;
    after << step_note(step_s) << ", after " << duration << " s";
    r.metrics.push_back({what + ": largest energy error / peak kinetic energy", full.worst, "", step_note(step_s)});
    r.metrics.push_back({what + ": energy error at the end / peak kinetic energy", full.final, "", after.str()});
    r.metrics.push_back({what + ": largest energy error / peak kinetic energy, half step", half.worst, "", step_note(step_s / 2)});
    r.metrics.push_back({what + ": error ratio step / half step", full.worst / half.worst, "", "2 for a first-order method"});
  };
  report("YuMi arm, no gravity, pushed", w10, w20, h, "the YuMi's limits: 3.1 to 7.0 rad/s");
  report("YuMi arm, falling under gravity", y10, y20, h, "a frictionless free fall whirls the wrist, far beyond its limits");
  report("air-floating robot, pushed", f10, f20, floating.plant.step_s, "URDF limit 2 rad/s");
  r.metrics.push_back({"plant steps per run at 10 kHz", static_cast<double>(y10.steps), "", ""});
  r.notes.push_back(
      "The plant alone (no boards, which would put energy in), friction, hand and walls removed, motors at zero"
      " current after an optional 0.2 s push; E = kinetic (rigid body + reflected rotor inertia) + potential,"
      " E0 2 ms after the push. The integrator is linearly implicit Euler with q1 = q0 + h v1 (sim/plant/plant.hpp):"
      " first order (the error halves with the step). With the inertia depending on q the method is not"
      " symplectic, so nothing bounds the error over long times: at working speeds it wanders within a few 1e-4"
      " of the peak kinetic energy over 10 s, in the whirling free fall it grows in steps when the wrist spins"
      " fastest. Where energy matters over long runs, halve the step (the plant's step_s) or slow the motion.");
  Csv csv({"t_s", "yumi_pushed_rel_error", "yumi_pushed_rel_error_half_step", "yumi_falling_rel_error",
           "yumi_falling_rel_error_half_step", "floating_rel_error", "floating_rel_error_half_step"});
  const std::size_t rows = std::min({w10.t.size(), w20.t.size(), y10.t.size(), y20.t.size(), f10.t.size(), f20.t.size()});
  for (std::size_t k = 0; k < rows; ++k) {
    csv.row({y10.t[k], w10.relative_error[k], w20.relative_error[k], y10.relative_error[k], y20.relative_error[k],
             f10.relative_error[k], f20.relative_error[k]});
  }
  finish(r, o, csv, "energy: (E - E0) / peak kinetic energy in free motion, full and half step",
         {"yumi_pushed_rel_error,yumi_pushed_rel_error_half_step", "yumi_falling_rel_error,yumi_falling_rel_error_half_step",
          "floating_rel_error,floating_rel_error_half_step"},
         start, 6.0 * duration);
  return r;
}


// ---- soak: an hour of active lead-through with a wandering hand ------------------------------
// Issue 13: no drift in the estimate, no growth in memory, no missed deadline. The hand wanders
// (a new point every 1.5 .. 3 s, uniform in a 10 cm cube around where the grasp starts, from
// the run's seed) and the arm follows in active lead-through. Nothing is kept per cycle: per
// window sums only, so the run's own memory does not grow with its length.

long resident_memory_kb() {
  std::ifstream statm("/proc/self/statm");
  long pages = 0, resident_pages = 0;
  statm >> pages >> resident_pages;
  return resident_pages * (sysconf(_SC_PAGESIZE) / 1024);
}

std::vector<TimedVector> wandering_path(double duration_s, uint64_t seed) {
  std::mt19937_64 rng(seed ^ 0x50a4c0ffeeULL);
  std::uniform_real_distribution<double> step_s(1.5, 3.0), coordinate_m(-0.05, 0.05);
  std::vector<TimedVector> path = {{0.0, Eigen::Vector3d::Zero()}, {0.5, Eigen::Vector3d::Zero()}};
  for (double t = 0.5 + step_s(rng); t < duration_s + 3.0; t += step_s(rng)) {
    path.push_back({t, Eigen::Vector3d(coordinate_m(rng), coordinate_m(rng), coordinate_m(rng))});
  }
  return path;
}

struct SoakWindow {
  std::vector<double> error_sum, error_square_sum, true_square_sum;  // per joint
  double force_square_sum = 0.0;
  uint64_t samples = 0;
  explicit SoakWindow(int n) : error_sum(static_cast<std::size_t>(n)), error_square_sum(static_cast<std::size_t>(n)),
                                true_square_sum(static_cast<std::size_t>(n)) {}
  double mean_error(int j) const { return error_sum[static_cast<std::size_t>(j)] / static_cast<double>(samples); }
  double error_rms(int j) const { return std::sqrt(error_square_sum[static_cast<std::size_t>(j)] / static_cast<double>(samples)); }
  double true_rms(int j) const { return std::sqrt(true_square_sum[static_cast<std::size_t>(j)] / static_cast<double>(samples)); }
};

ScenarioResult run_soak(const RunOptions& o) {
  const auto start = Clock::now();
  ScenarioResult r{"soak", "Soak: an hour of active lead-through with a wandering hand", {}, {}, {}, {}, {}, 0, 0, cpu_s()};
  const double duration = o.duration_s.value_or(3600.0);
  SimConfig config = load(o, "demo.yaml");
  if (!config.plant.hand) throw ScenarioError("soak: the plant config has no hand");
  config.plant.hand->mode = OperatorHandParameters::Mode::path;
  config.plant.hand->path_relative_to_start = true;
  config.plant.hand->waypoints = wandering_path(duration, o.seed);
  Simulation sim(config.robot, config.plant, config.initial_position, config.settings);
  const int n = sim.coordinator().joint_count();
  if (!sim.coordinator().request_mode(HostMode::active)) throw ScenarioError("soak: the coordinator refused active mode");
  const double window_s = duration >= 600.0 ? 60.0 : duration / 10.0;
  std::vector<SoakWindow> windows;
  windows.emplace_back(n);
  SoakWindow whole(n);
  long memory_after_first_window_kb = -1;
  Progress progress("soak", duration, o.progress);
  bool safe_stop = false;
  double safe_stop_s = kNaN;
  while (sim.time_s() < duration) {
    sim.run_host_cycle();
    const double t = sim.time_s();
    const Plant& plant = sim.arm().plant();
    const auto& tau_hat = sim.coordinator().estimated_external_torque_nm();
    const Eigen::VectorXd& tau_true = plant.hand_torque_nm();
    if (t >= window_s * static_cast<double>(windows.size())) {
      if (memory_after_first_window_kb < 0) memory_after_first_window_kb = resident_memory_kb();
      windows.emplace_back(n);
    }
    const double f = plant.hand_force_n().norm();
    for (SoakWindow* w : {&windows.back(), &whole}) {
      for (int j = 0; j < n; ++j) {
        const double e = tau_hat[j] - tau_true[j];
        w->error_sum[static_cast<std::size_t>(j)] += e;
        w->error_square_sum[static_cast<std::size_t>(j)] += e * e;
        w->true_square_sum[static_cast<std::size_t>(j)] += tau_true[j] * tau_true[j];
      }
      w->force_square_sum += f * f;
      ++w->samples;
    }
    if (sim.coordinator().status().safe_stop && !safe_stop) {
      safe_stop = true;
      safe_stop_s = t;
    }
    progress.update(t);
  }
  const long memory_end_kb = resident_memory_kb();
  if (windows.size() > 1 && windows.back().samples < windows.front().samples / 2) windows.pop_back();  // a partial last window
  const SoakWindow& first = windows.front();
  const SoakWindow& last = windows.back();
  // Drift: per joint that the hand loads, the change of the estimate's mean error from the first
  // window to the last and its least-squares trend over all windows; and the change of its RMS
  // error relative to the joint's true RMS.
  double worst_mean_change = 0.0, worst_trend = 0.0, worst_rms_change = 0.0, worst_ratio_first = 0.0, worst_ratio_last = 0.0;
  std::string mean_change_joint = "none", trend_joint = "none";
  int loaded = 0;
  for (int j = 0; j < n; ++j) {
    if (whole.true_rms(j) <= 0.02) continue;
    ++loaded;
    const std::string name = config.robot.model.actuated(j).name;
    const double change = last.mean_error(j) - first.mean_error(j);
    if (std::abs(change) > std::abs(worst_mean_change)) {
      worst_mean_change = change;
      mean_change_joint = "joint " + std::to_string(j + 1) + " (" + name + ")";
    }
    double st = 0.0, se = 0.0, stt = 0.0, ste = 0.0;
    const double k = static_cast<double>(windows.size());
    for (std::size_t w = 0; w < windows.size(); ++w) {
      const double tw = (static_cast<double>(w) + 0.5) * window_s / 3600.0;  // hours
      st += tw;
      se += windows[w].mean_error(j);
      stt += tw * tw;
      ste += tw * windows[w].mean_error(j);
    }
    const double denominator = k * stt - st * st;
    const double trend = denominator > 0.0 ? (k * ste - st * se) / denominator : 0.0;  // Nm per hour
    if (std::abs(trend) > std::abs(worst_trend)) {
      worst_trend = trend;
      trend_joint = "joint " + std::to_string(j + 1) + " (" + name + ")";
    }
    worst_rms_change = std::max(worst_rms_change, std::abs(last.error_rms(j) - first.error_rms(j)) / whole.true_rms(j));
    worst_ratio_first = std::max(worst_ratio_first, first.error_rms(j) / std::max(first.true_rms(j), 1e-9));
    worst_ratio_last = std::max(worst_ratio_last, last.error_rms(j) / std::max(last.true_rms(j), 1e-9));
  }
  const LoopStatistics& stats = sim.statistics();
  const coordinator::CoordinatorStatus& st = sim.coordinator().status();
  unsigned fault_flags = 0;
  for (int j = 0; j < n; ++j) fault_flags |= sim.arm().node(static_cast<std::size_t>(j)).module().state().fault_flags;
  std::ostringstream window_note;
  window_note << windows.size() << " windows of " << window_s << " s";
  r.metrics.push_back({"simulated hand path", duration, "s", "a new point every 1.5 .. 3 s in a 10 cm cube, seed " + std::to_string(o.seed)});
  r.metrics.push_back({"joints the hand loads (true RMS above 0.02 Nm)", static_cast<double>(loaded), "", window_note.str()});
  r.metrics.push_back({"largest change of a joint's mean estimate error, first to last window", worst_mean_change, "Nm", mean_change_joint});
  r.metrics.push_back({"largest trend of a joint's mean estimate error", worst_trend, "Nm/h", trend_joint + ", least squares over the windows"});
  r.metrics.push_back({"largest change of a joint's error RMS, first to last window, over its true RMS", worst_rms_change, "", ""});
  r.metrics.push_back({"worst error / true RMS, first window", worst_ratio_first, "", ""});
  r.metrics.push_back({"worst error / true RMS, last window", worst_ratio_last, "", ""});
  r.metrics.push_back({"operator force RMS, first window", std::sqrt(first.force_square_sum / static_cast<double>(first.samples)), "N", ""});
  r.metrics.push_back({"operator force RMS, last window", std::sqrt(last.force_square_sum / static_cast<double>(last.samples)), "N", ""});
  r.metrics.push_back({"resident memory after the first window", static_cast<double>(memory_after_first_window_kb), "kB", "/proc/self/statm"});
  r.metrics.push_back({"resident memory at the end", static_cast<double>(memory_end_kb), "kB", ""});
  r.metrics.push_back({"resident memory growth after the first window", static_cast<double>(memory_end_kb - memory_after_first_window_kb), "kB", ""});
  r.metrics.push_back({"host cycles", static_cast<double>(stats.host_cycles), "", "1 kHz"});
  r.metrics.push_back({"host cycle work, max", 1e-3 * static_cast<double>(stats.host_cycle_work_max_ns), "us",
                       "CPU time of the coordinator's cycle (thread clock) on this machine"});
  r.metrics.push_back({"host cycle work, mean",
                       stats.host_cycles ? 1e-3 * static_cast<double>(stats.host_cycle_work_total_ns) / static_cast<double>(stats.host_cycles) : 0.0,
                       "us", ""});
  r.metrics.push_back({"host cycles whose work exceeded the 1 ms period", static_cast<double>(stats.host_cycles_over_period), "", "CPU time"});
  r.metrics.push_back({"host cycle wall time, max", 1e-3 * static_cast<double>(stats.host_cycle_wall_max_ns), "us",
                       "includes being descheduled by other work on the machine"});
  r.metrics.push_back({"host cycles whose wall time exceeded the 1 ms period", static_cast<double>(stats.host_cycles_wall_over_period), "", ""});
  r.metrics.push_back({"safe stop", safe_stop ? 1.0 : 0.0, "", safe_stop ? "at " + std::to_string(safe_stop_s) + " s" : "none"});
  r.metrics.push_back({"board fault flags at the end (OR over the joints)", static_cast<double>(fault_flags), "", ""});
  r.metrics.push_back({"decode errors", static_cast<double>(st.decode_errors.total()), "", ""});
  r.metrics.push_back({"implausible states", static_cast<double>(st.implausible_states_total), "", ""});
  Csv csv({"window_end_s", "force_rms_n", "mean_error_nm_1", "error_rms_nm_1", "mean_error_nm_2", "error_rms_nm_2"});
  for (std::size_t w = 0; w < windows.size(); ++w) {
    const SoakWindow& sw = windows[w];
    csv.row({(static_cast<double>(w) + 1.0) * window_s, std::sqrt(sw.force_square_sum / static_cast<double>(sw.samples)), sw.mean_error(0),
             sw.error_rms(0), n > 1 ? sw.mean_error(1) : 0.0, n > 1 ? sw.error_rms(1) : 0.0});
  }
  finish(r, o, csv, "soak: per window, operator force and the estimate error of joints 1 and 2",
         {"force_rms_n", "mean_error_nm_1,error_rms_nm_1,mean_error_nm_2,error_rms_nm_2"}, start, sim.time_s(), "window_end_s");
  return r;
}

}  // namespace

double ScenarioResult::metric(const std::string& metric_name) const {
  for (const Metric& m : metrics) {
    if (m.name == metric_name) return m.value;
  }
  throw ScenarioError("scenario " + name + " has no metric '" + metric_name + "'");
}

const std::vector<Scenario>& scenarios() {
  static const std::vector<Scenario> all = {
      {"demo", "7-joint YuMi teach session: the hand guides the arm along a square in active lead-through, recorded", 9.0, run_demo},
      {"fig3", "wrist joint: estimated vs true tau_ext (undetected while sticking, converging once moving)", 4.5, run_fig3},
      {"fig4", "wrist joint: operator torque to start it, without and with dither", 6.0, run_fig4},
      {"fig5", "the admittance controller's contribution during a guided motion", 5.0, run_fig5},
      {"fig6", "active vs passive lead-through on the same hand path: operator force, onset", 5.0, run_fig6},
      {"wall", "stiff contact in active lead-through: Mtilde = M against 0.3 M (test-only), force fluctuation and growth", 3.0, run_wall},
      {"energy", "the plant's energy error in free motion (YuMi under gravity, the floating robot), 10 kHz and half step", 10.0, run_energy},
      {"soak", "an hour of active lead-through with a wandering hand: estimate drift, memory, host cycle work", 3600.0, run_soak},
      {"fig8", "seed 001 air-floating robot: contact force by the reaction force observer, free-floating vs fixed-base model", 3.0, run_fig8},
      {"identify", "friction identification joint by joint (constant-velocity moves), against the plant's LuGre friction", 0.0, run_identify},
  };
  return all;
}

const Scenario& find_scenario(const std::string& name) {
  for (const Scenario& s : scenarios()) {
    if (s.name == name) return s;
  }
  std::string known;
  for (const Scenario& s : scenarios()) known += (known.empty() ? "" : ", ") + s.name;
  throw ScenarioError("unknown scenario '" + name + "' (known: " + known + ")");
}

std::string markdown_section(const ScenarioResult& r) {
  std::ostringstream md;
  md << "<!-- ltp-sim:" << r.name << " begin -->\n";
  md << "### " << r.name << ": " << r.title << "\n\n";
  md << "Generated by `ltp-sim run " << r.name << "`.\n\n";
  md << "| figure | value | unit | note |\n| --- | ---: | --- | --- |\n";
  // A '|' inside a cell (|tau_hat|) would end the cell: Markdown tables take it escaped.
  auto cell = [](const std::string& text) {
    std::string out;
    for (char ch : text) {
      if (ch == '|') out += '\\';
      out += ch;
    }
    return out;
  };
  for (const Metric& m : r.metrics) {
    std::ostringstream v;
    v << std::setprecision(4) << m.value;
    md << "| " << cell(m.name) << " | " << v.str() << " | " << cell(m.unit) << " | " << cell(m.note) << " |\n";
  }
  md << "\n";
  for (const std::string& n : r.notes) md << n << "\n\n";
  if (!r.png_path.empty()) md << "![" << r.name << "](plots/" << r.png_path.filename().string() << ")\n";
  md << "<!-- ltp-sim:" << r.name << " end -->\n";
  return md.str();
}

void update_results_file(const std::filesystem::path& file, const ScenarioResult& result) {
  std::string text;
  if (std::ifstream in{file}) {
    std::stringstream s;
    s << in.rdbuf();
    text = s.str();
  }
  const std::string begin = "<!-- ltp-sim:" + result.name + " begin -->";
  const std::string end = "<!-- ltp-sim:" + result.name + " end -->\n";
  const std::string section = markdown_section(result);
  const std::size_t a = text.find(begin);
  const std::size_t b = a == std::string::npos ? std::string::npos : text.find(end, a);
  if (a != std::string::npos && b != std::string::npos) {
    text.replace(a, b + end.size() - a, section);
  } else {
    if (!text.empty() && text.back() != '\n') text += "\n";
    text += "\n" + section;
  }
  std::ofstream out(file);
  if (!out) throw ScenarioError("cannot write " + file.string());
  out << text;
}

}  // namespace ltp::sim::app
