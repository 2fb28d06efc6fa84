// ltp-sim scenario: an hour of active lead-through (run_soak). Shared parts: guided_session.hpp,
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
  explicit SoakWindow(int n)
      : error_sum(static_cast<std::size_t>(n)),
        error_square_sum(static_cast<std::size_t>(n)),
        true_square_sum(static_cast<std::size_t>(n)) {}
  double mean_error(int j) const {
    return error_sum[static_cast<std::size_t>(j)] / static_cast<double>(samples);
  }
  double error_rms(int j) const {
    return std::sqrt(error_square_sum[static_cast<std::size_t>(j)] / static_cast<double>(samples));
  }
  double true_rms(int j) const {
    return std::sqrt(true_square_sum[static_cast<std::size_t>(j)] / static_cast<double>(samples));
  }
};

}  // namespace

ScenarioResult run_soak(const RunOptions& o) {
  const auto start = Clock::now();
  ScenarioResult r{"soak", "Soak: an hour of active lead-through with a wandering hand",
                   {},     {},
                   {},     {},
                   {},     0,
                   0,      cpu_s()};
  const double duration = o.duration_s.value_or(3600.0);
  SimConfig config = load(o, "demo.yaml");
  if (!config.plant.hand) throw ScenarioError("soak: the plant config has no hand");
  config.plant.hand->mode = OperatorHandParameters::Mode::path;
  config.plant.hand->path_relative_to_start = true;
  config.plant.hand->waypoints = wandering_path(duration, o.seed);
  Simulation sim(config.robot, config.plant, config.initial_position, config.settings);
  const int n = sim.coordinator().joint_count();
  if (!sim.coordinator().request_mode(HostMode::active))
    throw ScenarioError("soak: the coordinator refused active mode");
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
  if (windows.size() > 1 && windows.back().samples < windows.front().samples / 2)
    windows.pop_back();  // a partial last window
  const SoakWindow& first = windows.front();
  const SoakWindow& last = windows.back();
  // Drift: per joint that the hand loads, the change of the estimate's mean error from the first
  // window to the last and its least-squares trend over all windows; and the change of its RMS
  // error relative to the joint's true RMS.
  double worst_mean_change = 0.0, worst_trend = 0.0, worst_rms_change = 0.0,
         worst_ratio_first = 0.0, worst_ratio_last = 0.0;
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
    const double trend =
        denominator > 0.0 ? (k * ste - st * se) / denominator : 0.0;  // Nm per hour
    if (std::abs(trend) > std::abs(worst_trend)) {
      worst_trend = trend;
      trend_joint = "joint " + std::to_string(j + 1) + " (" + name + ")";
    }
    worst_rms_change = std::max(
        worst_rms_change, std::abs(last.error_rms(j) - first.error_rms(j)) / whole.true_rms(j));
    worst_ratio_first =
        std::max(worst_ratio_first, first.error_rms(j) / std::max(first.true_rms(j), 1e-9));
    worst_ratio_last =
        std::max(worst_ratio_last, last.error_rms(j) / std::max(last.true_rms(j), 1e-9));
  }
  const LoopStatistics& stats = sim.statistics();
  const coordinator::CoordinatorStatus& st = sim.coordinator().status();
  unsigned fault_flags = 0;
  for (int j = 0; j < n; ++j)
    fault_flags |= sim.arm().node(static_cast<std::size_t>(j)).module().state().fault_flags;
  std::ostringstream window_note;
  window_note << windows.size() << " windows of " << window_s << " s";
  r.metrics.push_back(
      {"simulated hand path", duration, "s",
       "a new point every 1.5 .. 3 s in a 10 cm cube, seed " + std::to_string(o.seed)});
  r.metrics.push_back({"joints the hand loads (true RMS above 0.02 Nm)",
                       static_cast<double>(loaded), "", window_note.str()});
  r.metrics.push_back({"largest change of a joint's mean estimate error, first to last window",
                       worst_mean_change, "Nm", mean_change_joint});
  r.metrics.push_back({"largest trend of a joint's mean estimate error", worst_trend, "Nm/h",
                       trend_joint + ", least squares over the windows"});
  r.metrics.push_back(
      {"largest change of a joint's error RMS, first to last window, over its true RMS",
       worst_rms_change, "", ""});
  r.metrics.push_back({"worst error / true RMS, first window", worst_ratio_first, "", ""});
  r.metrics.push_back({"worst error / true RMS, last window", worst_ratio_last, "", ""});
  r.metrics.push_back({"operator force RMS, first window",
                       std::sqrt(first.force_square_sum / static_cast<double>(first.samples)), "N",
                       ""});
  r.metrics.push_back({"operator force RMS, last window",
                       std::sqrt(last.force_square_sum / static_cast<double>(last.samples)), "N",
                       ""});
  r.metrics.push_back({"resident memory after the first window",
                       static_cast<double>(memory_after_first_window_kb), "kB",
                       "/proc/self/statm"});
  r.metrics.push_back({"resident memory at the end", static_cast<double>(memory_end_kb), "kB", ""});
  r.metrics.push_back({"resident memory growth after the first window",
                       static_cast<double>(memory_end_kb - memory_after_first_window_kb), "kB",
                       ""});
  r.metrics.push_back({"host cycles", static_cast<double>(stats.host_cycles), "", "1 kHz"});
  r.metrics.push_back({"host cycle work, max",
                       1e-3 * static_cast<double>(stats.host_cycle_work_max_ns), "us",
                       "CPU time of the coordinator's cycle (thread clock) on this machine"});
  r.metrics.push_back({"host cycle work, mean",
                       stats.host_cycles
                           ? 1e-3 * static_cast<double>(stats.host_cycle_work_total_ns) /
                                 static_cast<double>(stats.host_cycles)
                           : 0.0,
                       "us", ""});
  r.metrics.push_back({"host cycles whose work exceeded the 1 ms period",
                       static_cast<double>(stats.host_cycles_over_period), "", "CPU time"});
  r.metrics.push_back({"host cycle wall time, max",
                       1e-3 * static_cast<double>(stats.host_cycle_wall_max_ns), "us",
                       "includes being descheduled by other work on the machine"});
  r.metrics.push_back({"host cycles whose wall time exceeded the 1 ms period",
                       static_cast<double>(stats.host_cycles_wall_over_period), "", ""});
  r.metrics.push_back({"safe stop", safe_stop ? 1.0 : 0.0, "",
                       safe_stop ? "at " + std::to_string(safe_stop_s) + " s" : "none"});
  r.metrics.push_back({"board fault flags at the end (OR over the joints)",
                       static_cast<double>(fault_flags), "", ""});
  r.metrics.push_back({"decode errors", static_cast<double>(st.decode_errors.total()), "", ""});
  r.metrics.push_back(
      {"implausible states", static_cast<double>(st.implausible_states_total), "", ""});
  Csv csv({"window_end_s", "force_rms_n", "mean_error_nm_1", "error_rms_nm_1", "mean_error_nm_2",
           "error_rms_nm_2"});
  for (std::size_t w = 0; w < windows.size(); ++w) {
    const SoakWindow& sw = windows[w];
    csv.row({(static_cast<double>(w) + 1.0) * window_s,
             std::sqrt(sw.force_square_sum / static_cast<double>(sw.samples)), sw.mean_error(0),
             sw.error_rms(0), n > 1 ? sw.mean_error(1) : 0.0, n > 1 ? sw.error_rms(1) : 0.0});
  }
  finish(r, o, csv, "soak: per window, operator force and the estimate error of joints 1 and 2",
         {"force_rms_n", "mean_error_nm_1,error_rms_nm_1,mean_error_nm_2,error_rms_nm_2"}, start,
         sim.time_s(), "window_end_s");
  return r;
}

}  // namespace ltp::sim::app
