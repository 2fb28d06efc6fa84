// ltp-sim scenario: the wrist bench: seed 000 Figs. 3 and 4 (run_fig3, run_fig4). Shared parts:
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

// ---- the wrist bench (fig3, fig4)
// ----------------------------------------------------------------

struct BenchRun {
  std::vector<double> t, tau_true, tau_hat, qd;
  double onset_s = kNaN;  // |qd| above the motion threshold for 20 ms
  double onset_torque_nm = kNaN;
};

// force_n(t): the tangential push at 0.1 m; stop_at_onset ends the run 0.1 s after onset.
BenchRun bench(SimConfig config, const RunOptions& o, const std::vector<TimedVector>& force_profile,
               double duration_s, double dither_fraction, bool stop_at_onset, const char* name,
               Csv* csv) {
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
    if (csv)
      csv->row(
          {t, tau_true, tau_hat, qd, sim.arm().node(0).module().terms().dither_nm.to_double()});
    progress.update(t);
    if (stop_at_onset && !std::isnan(r.onset_s) && t > r.onset_s + 0.1) break;
  }
  return r;
}

std::vector<TimedVector> push(std::vector<std::pair<double, double>> torque_nm_at) {
  std::vector<TimedVector> w;
  for (const auto& [t, tau] : torque_nm_at)
    w.push_back({t, Eigen::Vector3d(0.0, tau / 0.1, 0.0)});  // lever 0.1 m
  return w;
}

}  // namespace

ScenarioResult run_fig4(const RunOptions& o) {
  const auto start = Clock::now();
  ScenarioResult r{
      "fig4",
      "Seed 000 Fig. 4: operator torque needed to start a wrist joint, without and with dither",
      {},
      {},
      {},
      {},
      {},
      0,
      0,
      cpu_s()};
  const SimConfig config = load(o, "wrist_bench_sim.yaml");
  const double duration = o.duration_s.value_or(6.0);
  // A slow ramp, 0.1 Nm/s, from zero: the torque at which the joint starts is read at onset.
  const auto profile = push({{0.0, 0.0}, {0.2, 0.0}, {0.2 + duration, 0.1 * duration}});
  Csv plain_csv({"t_s", "tau_true_nm", "tau_hat_nm", "qd_rad_s", "dither_nm"});
  Csv dither_csv({"t_s", "tau_true_nm", "tau_hat_nm", "qd_rad_s", "dither_nm"});
  const BenchRun plain =
      bench(config, o, profile, duration, 0.0, true, "fig4 no dither", &plain_csv);
  const double fraction = config.settings.arm.board.dither_fraction;
  const BenchRun dithered =
      bench(config, o, profile, duration, fraction, true, "fig4 dither", &dither_csv);
  // Whether the rotor (0.002 kg m^2 reflected, about the wrist link's own 0.0019 kg m^2 about
  // its axis) matters here, measured: the same pair with no rotor in the plant or the host's
  // model (passive: the boards' PD, the only parameter sized with it, is not used).
  const SimConfig no_rotor = without_rotors(config);
  const BenchRun plain_nr =
      bench(no_rotor, o, profile, duration, 0.0, true, "fig4 no dither, no rotor inertia", nullptr);
  const BenchRun dithered_nr = bench(no_rotor, o, profile, duration, fraction, true,
                                     "fig4 dither, no rotor inertia", nullptr);
  const double fs = config.plant.joints[0].friction->stiction_nm;
  r.metrics.push_back(
      {"plant breakaway (LuGre Fs)", fs, "Nm",
       "sliding Fc " + std::to_string(config.plant.joints[0].friction->coulomb_nm) + " Nm"});
  r.metrics.push_back({"operator torque to start, no dither", plain.onset_torque_nm, "Nm", ""});
  r.metrics.push_back({"operator torque to start, dither", dithered.onset_torque_nm, "Nm",
                       "dither " + std::to_string(fraction) + " of the modelled Coulomb, 15 Hz"});
  r.metrics.push_back({"with / without dither", dithered.onset_torque_nm / plain.onset_torque_nm,
                       "", "paper: about 0.5"});
  const double ratio_nr = dithered_nr.onset_torque_nm / plain_nr.onset_torque_nm;
  r.metrics.push_back({"with / without dither, no rotor inertia", ratio_nr, "",
                       "start torques " + std::to_string(plain_nr.onset_torque_nm) + " and " +
                           std::to_string(dithered_nr.onset_torque_nm) + " Nm"});
  {
    const double ratio = dithered.onset_torque_nm / plain.onset_torque_nm;
    const double coulomb_model_nm = config.robot.model.actuated(0).actuator.friction.coulomb_max_nm;
    std::ostringstream n;
    n << std::setprecision(3) << "Dither lowered the torque to start the wrist by "
      << plain.onset_torque_nm - dithered.onset_torque_nm << " Nm (ratio " << ratio << "), "
      << (plain.onset_torque_nm - dithered.onset_torque_nm) / (fraction * coulomb_model_nm)
      << " times the dither amplitude (" << fraction << " x " << coulomb_model_nm
      << " Nm modelled Coulomb).";
    if (ratio > 0.65) {
      n << " This is less than the paper's about half. Cause: the dither amplitude is a fraction "
           "of the modelled"
           " sliding friction (0.04 Nm) while the joint sticks up to its breakaway Fs = 1.4 Fc = "
           "0.28 Nm; a square"
           " wave of that size can only bring the joint 0.04 Nm (plus the presliding it relaxes) "
           "closer to"
           " breakaway. The paper does not give its friction numbers; a joint whose breakaway "
           "exceeds the model by"
           " less, or a larger dither, would show more. Not tuned.";
      n << " The rotor inertia is not the cause: without it (plant and model) the ratio is "
        << ratio_nr << ".";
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
         {"tau_no_dither_nm,tau_dither_nm", "qd_no_dither_rad_s,qd_dither_rad_s"}, start, [&] {
           double total = 0.0;
           for (const BenchRun* b : {&plain, &dithered, &plain_nr, &dithered_nr})
             total += b->t.empty() ? 0.0 : b->t.back();
           return total;
         }());
  return r;
}

ScenarioResult run_fig3(const RunOptions& o) {
  const auto start = Clock::now();
  ScenarioResult r{"fig3", "Seed 000 Fig. 3: estimated vs true external torque on a wrist joint",
                   {},     {},
                   {},     {},
                   {},     0,
                   0,      cpu_s()};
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
  const std::vector<TimedVector> profile = {at(0.0, 0.0),   at(0.3, 0.0),   at(0.8, 0.005),
                                            at(1.3, 0.005), at(2.3, 0.105), at(2.8, 0.105),
                                            at(3.8, 0.005), at(4.0, 0.0)};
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
  const BenchRun run = bench(path_config, o, profile, duration,
                             config.settings.arm.board.dither_fraction, false, "fig3", &csv);
  const Fig3Figures paper = figures(run);
  r.metrics.push_back({"true torque while sticking", paper.stuck_true, "Nm",
                       "below breakaway 0.28 Nm; hand spring stretched 5 mm"});
  r.metrics.push_back({"estimate while sticking (mean |tau_hat|)", paper.stuck_hat, "Nm",
                       "paper: undetected (near 0)"});
  r.metrics.push_back({"estimate RMS error while moving", paper.moving_error, "Nm", ""});
  r.metrics.push_back(
      {"detection latency (motion onset to within 20 %)", paper.latency_ms, "ms", ""});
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
  const BenchRun pre_run =
      bench(presliding_config, o, profile, duration, config.settings.arm.board.dither_fraction,
            false, "fig3 presliding", &presliding_csv);
  const Fig3Figures pre = figures(pre_run);
  r.metrics.push_back({"presliding: estimate while sticking (mean |tau_hat|)", pre.stuck_hat, "Nm",
                       "the true torque above"});
  r.metrics.push_back({"presliding: estimate RMS error while moving", pre.moving_error, "Nm", ""});
  r.metrics.push_back({"presliding: detection latency", pre.latency_ms, "ms", ""});
  presliding_csv.write(o.out_dir / "fig3_presliding.csv");
  finish(r, o, csv, "fig3: wrist joint, estimated vs true external torque",
         {"tau_true_nm,tau_hat_nm", "qd_rad_s"}, start,
         (run.t.empty() ? 0.0 : run.t.back()) + (pre_run.t.empty() ? 0.0 : pre_run.t.back()));
  return r;
}

}  // namespace ltp::sim::app
