// ltp-sim scenario: the default teach demo (run_demo). Shared parts: guided_session.hpp,
// scenario_output.hpp.
#include <unistd.h>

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

#include "guided_session.hpp"
#include "ltp/host/dynamics.hpp"
#include "ltp/host/wrench.hpp"
#include "ltp/sim/app/estimate_quality.hpp"
#include "ltp/sim/app/sim_config.hpp"
#include "ltp/sim/loop/host_rigid_body_model.hpp"
#include "ltp/teach/recording_file.hpp"
#include "scenario_list.hpp"
#include "scenario_output.hpp"

namespace ltp::sim::app {

using coordinator::HostMode;

namespace {

// ---- demo -------------------------------------------------------------------------------------

}  // namespace

ScenarioResult run_demo(const RunOptions& o) {
  const auto start = Clock::now();
  SimConfig config = load(o, "demo.yaml");
  ScenarioResult r{"demo",
                   "Teach session: the operator guides the " + config.robot.model.name +
                       " arm along its hand path (active lead-through)",
                   {},
                   {},
                   {},
                   {},
                   {},
                   0,
                   0,
                   cpu_s()};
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
  r.metrics.push_back({"joints (firmware nodes)", static_cast<double>(n), "",
                       "4 kHz ticks, plant 10 kHz, host 1 kHz"});
  r.metrics.push_back({"samples recorded", static_cast<double>(run.recorded), "",
                       g.record_to->filename().string()});
  r.metrics.push_back(
      {"samples read back", static_cast<double>(report.records), "", report.dropped_reason});
  r.metrics.push_back(
      {"hand-to-grasp distance RMS", 1e3 * rms(run.follow_error_m), "mm", hand_summary(config)});
  r.metrics.push_back({"operator force RMS", rms(run.force_n), "N", ""});
  r.metrics.push_back({"operator force peak", run.peak_force_n, "N", ""});
  r.metrics.push_back(
      {"grip damping factor, mean", mean(run.grip_factor), "", grip_damping_summary(config)});
  r.metrics.push_back({"grip damping factor, peak", max_of(run.grip_factor), "", ""});
  r.metrics.push_back({"tau_ext estimate error RMS (moving joints)", rms(run.tau_error_moving_nm),
                       "Nm", "host view, at each joint's wire scale"});
  r.metrics.push_back({"bus load", 100.0 * run.bus_load, "%", "CAN FD 1/5 Mbit/s"});
  r.metrics.push_back({"decode errors", static_cast<double>(run.decode_errors), "", ""});
  r.metrics.push_back({"safe stop", run.safe_stop ? 1.0 : 0.0, "",
                       run.safe_stop
                           ? "at " + std::to_string(run.safe_stop_s) + " s: " + run.safe_stop_reason
                           : "none"});
  r.metrics.push_back({"host values clipped to the wire's range",
                       static_cast<double>(run.wire_clipped), "",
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
    GuidedRun vr = guided(c, o, v);
    variants_simulated_s += vr.duration_s;
    const std::string prefix = label + ": ";
    r.metrics.push_back({prefix + "operator force RMS", rms(vr.force_n), "N", ""});
    r.metrics.push_back(
        {prefix + "hand-to-grasp distance RMS", 1e3 * rms(vr.follow_error_m), "mm", ""});
    if (report_stop) {
      r.metrics.push_back({prefix + "safe stop", vr.safe_stop ? 1.0 : 0.0, "", ""});
      r.metrics.push_back({prefix + "grip damping factor, mean", mean(vr.grip_factor), "", ""});
    }
    add_estimate_summary(r, vr, prefix);
    return vr;
  };
  if (o.wants_variants("friction") && has_presliding(config.robot.model)) {
    auto friction_variant = [&](const char* label, double stiffness_factor, double excess_factor,
                                bool remove) {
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
  // Damping that follows the grip (host/grip_damping.hpp): the same path held by a firmer hand,
  // with the grip damping as configured and with Dtilde fixed, and this hand with it off.
  const double max_factor = config.settings.coordinator.admittance.grip_damping.max_factor;
  if (o.wants_variants("grip") && config.plant.hand && max_factor > 1.0) {
    const auto grip_variant = [&](double stiffness_n_m, bool adaptive) {
      SimConfig c = config;
      std::ostringstream label;
      if (stiffness_n_m != config.plant.hand->stiffness_n_m)
        label << "grip " << stiffness_n_m << " N/m, ";
      label << (adaptive ? "grip damping on" : "grip damping off (Dtilde fixed)");
      c.plant.hand->stiffness_n_m = stiffness_n_m;
      if (!adaptive) c.settings.coordinator.admittance.grip_damping.max_factor = 1.0;
      return run_variant(label.str(), c, true);
    };
    grip_variant(config.plant.hand->stiffness_n_m, false);
    for (const double firm_n_m : {1000.0, 3000.0}) {
      const GuidedRun on = grip_variant(firm_n_m, true);
      const GuidedRun off = grip_variant(firm_n_m, false);
      if (firm_n_m != 1000.0) continue;
      // demo_grip.csv / .png: the 1000 N/m grip's operator force with and without the grip
      // damping, and the factor (docs/results.md, "Damping that follows the grip").
      Csv grip_csv(
          {"t_s", "force_grip_damping_on_n", "force_dtilde_fixed_n", "grip_damping_factor"});
      const std::size_t cycles = std::min(on.force_n.size(), off.force_n.size());
      for (std::size_t k = 0; k < cycles; ++k) {
        grip_csv.row({static_cast<double>(k + 1) * config.settings.host_cycle_s, on.force_n[k],
                      off.force_n[k], on.grip_factor[k]});
      }
      grip_csv.write(o.out_dir / "demo_grip.csv");
      plot(o, o.out_dir / "demo_grip.csv", o.out_dir / "demo_grip.png",
           "demo: a 1000 N per m grip, operator force with and without grip damping",
           {"force_grip_damping_on_n,force_dtilde_fixed_n", "grip_damping_factor"});
    }
  }
  // What the encoder costs the estimate: the same run with 17-bit motor encoders.
  if (o.wants_variants("encoder"))
    run_variant("17-bit motor encoders", with_finer_encoders(config, 8), true);
  (void)demo;
  // The last panel shows the arm's last two joints, whatever its joint count.
  const int joints = config.robot.model.actuated_joints();
  const std::string a = std::to_string(std::max(1, joints - 1)), b = std::to_string(joints);
  finish(r, o, csv, "demo: active lead-through, operator force and estimated vs true joint torques",
         {"hand_force_n", "grasp_x_m,hand_x_m,grasp_y_m,hand_y_m",
          "tau_true_nm_1,tau_hat_nm_1,tau_true_nm_2,tau_hat_nm_2",
          "tau_true_nm_" + a + ",tau_hat_nm_" + a + ",tau_true_nm_" + b + ",tau_hat_nm_" + b},
         start, run.duration_s + variants_simulated_s);
  return r;
}

}  // namespace ltp::sim::app
