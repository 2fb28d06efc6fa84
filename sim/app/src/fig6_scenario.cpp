// ltp-sim scenario: seed 000 Fig. 6, active vs passive (run_fig6). Shared parts:
// guided_session.hpp, scenario_output.hpp.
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

// ---- fig6: active vs passive --------------------------------------------------------------------

}  // namespace

ScenarioResult run_fig6(const RunOptions& o) {
  const auto start = Clock::now();
  ScenarioResult r{"fig6", "Seed 000 Fig. 6: active vs passive lead-through, same hand path",
                   {},     {},
                   {},     {},
                   {},     0,
                   0,      cpu_s()};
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
  const double ratio = rms(active.force_n) / rms(passive.force_n);
  const double hand_starts_s = 0.5;  // the configured path holds still for the first 0.5 s
  double simulated_s = passive.duration_s + active.duration_s;
  r.metrics.push_back({"operator force RMS, passive", rms(passive.force_n), "N", ""});
  r.metrics.push_back({"operator force RMS, active", rms(active.force_n), "N", ""});
  r.metrics.push_back({"active / passive force RMS", ratio, "", "paper: about 0.5"});
  r.metrics.push_back({"operator force peak, passive", passive.peak_force_n, "N", ""});
  r.metrics.push_back({"operator force peak, active", active.peak_force_n, "N", ""});
  r.metrics.push_back({"onset of motion after the hand starts, passive",
                       1e3 * (passive.onset_s - hand_starts_s), "ms",
                       "grasp point 5 mm from its start"});
  r.metrics.push_back({"onset of motion after the hand starts, active",
                       1e3 * (active.onset_s - hand_starts_s), "ms", ""});
  r.metrics.push_back(
      {"safe stops", (passive.safe_stop ? 1.0 : 0.0) + (active.safe_stop ? 1.0 : 0.0), "", ""});
  add_estimate_metrics(r, active, config.robot.model, "active: ");
  add_estimate_metrics(r, passive, config.robot.model, "passive: ");
  g.csv = nullptr;
  // The variant runs, by group (RunOptions::variant_groups; ltp-sim makes them all).
  // "rotors": what the rotors cost. The plant's motors reflect N^2 J_rotor = 0.002 kg m^2 per
  // joint; the same pair with the host's model blind to it (as before the armature term: the
  // boards' observers and Mtilde without the rotors), and with no rotors anywhere.
  if (o.wants_variants("rotors")) {
    const SimConfig no_armature = without_host_armature(config);
    const SimConfig no_rotor = without_rotors(config);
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
    r.metrics.push_back({"host model without armature: operator force RMS, passive",
                         rms(passive_na.force_n), "N", "as before 18 Dec"});
    r.metrics.push_back({"host model without armature: operator force RMS, active",
                         rms(active_na.force_n), "N", ""});
    r.metrics.push_back({"host model without armature: active / passive",
                         rms(active_na.force_n) / rms(passive_na.force_n), "", ""});
    r.metrics.push_back({"no rotors (plant and host): operator force RMS, passive",
                         rms(passive_nr.force_n), "N", "PD sized for the lighter joints"});
    r.metrics.push_back({"no rotors (plant and host): operator force RMS, active",
                         rms(active_nr.force_n), "N", ""});
    r.metrics.push_back({"no rotors (plant and host): active / passive",
                         rms(active_nr.force_n) / rms(passive_nr.force_n), "", ""});
    r.metrics.push_back({"safe stops in the rotor runs",
                         (passive_na.safe_stop ? 1.0 : 0.0) + (active_na.safe_stop ? 1.0 : 0.0) +
                             (passive_nr.safe_stop ? 1.0 : 0.0) + (active_nr.safe_stop ? 1.0 : 0.0),
                         "", ""});
    simulated_s +=
        passive_na.duration_s + active_na.duration_s + passive_nr.duration_s + active_nr.duration_s;
  }
  // The admittance's own parameters, measured the same way (active runs only; passive has no
  // admittance). With true_torque, the admittance is driven by the plant's hand torque J^T F
  // instead of the boards' estimates (analysis only; no sensor gives this).
  auto active_with = [&](double inertia_scale, double damping, const char* name,
                         bool true_torque = false) {
    SimConfig c = config;
    c.settings.coordinator.admittance.inertia_scale = inertia_scale;
    c.settings.coordinator.admittance.damping_nms_per_rad.setConstant(damping);
    c.settings.coordinator.analysis_only_external_torque = true_torque;
    g.name = name;
    const GuidedRun run = guided(c, o, g);
    simulated_s += run.duration_s;
    return run;
  };
  auto ratio_of = [&](const GuidedRun& run) { return rms(run.force_n) / rms(passive.force_n); };
  auto stop_note = [](const GuidedRun& run, const std::string& otherwise) {
    return run.safe_stop ? std::string("safe stop") : otherwise;
  };
  const double d0 = config.admittance_damping_nms_per_rad, a0 = config.admittance_inertia_scale;
  g.mode = HostMode::active;
  // "damping": the virtual damping Dtilde either side of the config's value, the lightest
  // virtual inertia seed 000 allows (Mtilde = M / 2), and eq. (5) as written.
  if (o.wants_variants("damping")) {
    const GuidedRun low_d = active_with(a0, 0.25 * d0, "fig6 active, Dtilde / 4");
    const GuidedRun high_d = active_with(a0, 2.0 * d0, "fig6 active, Dtilde x 2");
    const GuidedRun half_m = active_with(0.5, d0, "fig6 active, Mtilde = M / 2");
    // Dtilde / 2 with its estimate summary: what it costs the estimate.
    const GuidedRun half_d = active_with(a0, 0.5 * d0, "fig6 active, Dtilde / 2");
    // Seed 000's eq. (5) damps the measured velocity; the admittance damps its own qd_ref by
    // default (admittance.hpp). The same active run with eq. (5) as written:
    SimConfig measured_damping = config;
    measured_damping.settings.coordinator.admittance.damp_measured_velocity = true;
    g.name = "fig6 active, eq. (5) damping on the measured velocity";
    const GuidedRun measured = guided(measured_damping, o, g);
    simulated_s += measured.duration_s;
    std::ostringstream d_low, d_high, d_half;
    d_low << "active / passive with Dtilde = " << 0.25 * d0 << " Nm s/rad";
    d_high << "active / passive with Dtilde = " << 2.0 * d0 << " Nm s/rad";
    d_half << "active / passive with Dtilde = " << 0.5 * d0 << " Nm s/rad";
    r.metrics.push_back({d_low.str(), ratio_of(low_d), "", stop_note(low_d, "")});
    r.metrics.push_back({d_high.str(), ratio_of(high_d), "", stop_note(high_d, "")});
    r.metrics.push_back({d_half.str(), ratio_of(half_d), "", stop_note(half_d, "")});
    r.metrics.push_back(
        {"Dtilde / 2: hand-to-grasp distance RMS", 1e3 * rms(half_d.follow_error_m), "mm", ""});
    add_estimate_summary(r, half_d, "Dtilde / 2: ");
    r.metrics.push_back({"active / passive with Mtilde = M / 2 (alpha 0.5)", ratio_of(half_m), "",
                         stop_note(half_m, "seed 000's lower bound")});
    r.metrics.push_back({"active / passive with eq. (5)'s damping of the measured velocity",
                         ratio_of(measured), "", stop_note(measured, "the default damps qd_ref")});
    r.metrics.push_back(
        {"eq. (5)'s measured-velocity damping: hand-to-grasp distance RMS",
         1e3 * rms(measured.follow_error_m), "mm",
         "active, qd_ref damping: " + std::to_string(1e3 * rms(active.follow_error_m)) + " mm"});
    add_estimate_summary(r, measured, "eq. (5)'s measured-velocity damping: ");
  }
  // "encoder": the same pair with 17-bit motor encoders (counts x 8): what the 14-bit
  // encoder's step in the presliding friction costs (docs/results.md, "Joint 6 is limited by
  // the motor encoder").
  if (o.wants_variants("encoder")) {
    const SimConfig fine = with_finer_encoders(config, 8);
    g.mode = HostMode::passive;
    g.name = "fig6 passive, 17-bit encoders";
    const GuidedRun passive_fine = guided(fine, o, g);
    g.mode = HostMode::active;
    g.name = "fig6 active, 17-bit encoders";
    const GuidedRun active_fine = guided(fine, o, g);
    simulated_s += passive_fine.duration_s + active_fine.duration_s;
    r.metrics.push_back({"17-bit motor encoders: active / passive",
                         rms(active_fine.force_n) / rms(passive_fine.force_n), "",
                         (passive_fine.safe_stop || active_fine.safe_stop)
                             ? "safe stop"
                             : "passive with the same encoders"});
    add_estimate_summary(r, active_fine, "17-bit motor encoders: ");
  }
  // "true torque": what the admittance itself delivers, and so what the estimate costs: the
  // admittance driven by the plant's true hand torque at the config's Dtilde and at Dtilde x 2.
  if (o.wants_variants("true torque")) {
    g.mode = HostMode::active;
    const GuidedRun true_torque =
        active_with(a0, d0, "fig6 active, admittance on the true torque", true);
    const GuidedRun true_high_d =
        active_with(a0, 2.0 * d0, "fig6 active, true torque, Dtilde x 2", true);
    std::ostringstream t_cfg, t_high;
    t_cfg << "admittance on the true hand torque, Dtilde = " << d0 << ": active / passive";
    t_high << "admittance on the true hand torque, Dtilde = " << 2.0 * d0 << ": active / passive";
    r.metrics.push_back({t_cfg.str(), ratio_of(true_torque), "",
                         stop_note(true_torque, "analysis only: what the admittance delivers")});
    r.metrics.push_back({t_high.str(), ratio_of(true_high_d), "", stop_note(true_high_d, "")});
    if (ratio > 0.5) {
      std::ostringstream note;
      note << std::setprecision(3)
           << "Misses the paper's ratio (active about half of passive): " << ratio
           << ". The admittance driven by the true hand torque gives " << ratio_of(true_torque)
           << " at the same Dtilde (" << d0 << " Nm s/rad) and " << ratio_of(true_high_d) << " at "
           << 2.0 * d0
           << ": the difference to the measured ratio is what the estimate costs, the rest is "
              "the admittance's damping.";
      r.notes.push_back(note.str());
    }
  }
  // One CSV with both runs' forces side by side for the plot.
  active_csv.write(o.out_dir / "fig6_active.csv");
  passive_csv.write(o.out_dir / "fig6_passive.csv");
  Csv both({"t_s", "force_passive_n", "force_active_n"});
  for (std::size_t k = 0; k < std::min(passive.force_n.size(), active.force_n.size()); ++k) {
    both.row({static_cast<double>(k) * config.settings.host_cycle_s, passive.force_n[k],
              active.force_n[k]});
  }
  finish(r, o, both, "fig6: operator force, passive vs active lead-through",
         {"force_passive_n,force_active_n"}, start, simulated_s);
  return r;
}

}  // namespace ltp::sim::app
