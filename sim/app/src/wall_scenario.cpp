// ltp-sim scenario: stiff contact (run_wall). Shared parts: guided_session.hpp,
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

// ---- wall: stiff contact -----------------------------------------------------------------------

}  // namespace

ScenarioResult run_wall(const RunOptions& o) {
  const auto start = Clock::now();
  ScenarioResult r{
      "wall", "Stiff contact: active lead-through pressing on a table, Mtilde = M vs 0.3 M",
      {},     {},
      {},     {},
      {},     0,
      0,      cpu_s()};
  const double duration = o.duration_s.value_or(3.0);
  auto configure = [&](bool unsafe) {
    SimConfig c = load(o, "demo.yaml");
    // The hand presses the flange 3 cm down into a table 1 cm below it (stiff: 1e5 N/m).
    OperatorHandParameters& h = *c.plant.hand;
    h.waypoints = {{0.0, Eigen::Vector3d::Zero()},
                   {0.3, Eigen::Vector3d::Zero()},
                   {1.0, Eigen::Vector3d(0, 0, -0.03)}};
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
  const double lost_full = tail_lost(safe.wall_force_n),
               lost_light = tail_lost(unsafe.wall_force_n);
  const double std_full_n = tail_std(safe.wall_force_n);
  const double std_light_n = tail_std(unsafe.wall_force_n);
  r.metrics.push_back({"wall force peak, Mtilde = M", safe.peak_wall_force_n, "N", ""});
  r.metrics.push_back({"wall force std in the last 1 s, Mtilde = M", std_full_n, "N",
                       "bounded: no growing oscillation"});
  r.metrics.push_back(
      {"wall force peak, Mtilde = 0.3 M (test-only override)", unsafe.peak_wall_force_n, "N", ""});
  r.metrics.push_back({"wall force std in the last 1 s, Mtilde = 0.3 M", std_light_n, "N", ""});
  const double fluctuation_ratio = std_light_n / std_full_n;
  r.metrics.push_back({"wall force std, 0.3 M / M", fluctuation_ratio, "", ""});
  r.metrics.push_back({"share of the last 1 s without contact, Mtilde = M", lost_full, "",
                       "force 0: bounced off the table"});
  r.metrics.push_back(
      {"share of the last 1 s without contact, Mtilde = 0.3 M", lost_light, "", ""});
  r.metrics.push_back({"safe stop, Mtilde = M", safe.safe_stop ? 1.0 : 0.0, "", ""});
  r.metrics.push_back({"safe stop, Mtilde = 0.3 M", unsafe.safe_stop ? 1.0 : 0.0, "", ""});
  add_estimate_metrics(r, safe, load(o, "demo.yaml").robot.model, "Mtilde = M: ");
  if (fluctuation_ratio >= 2.0 && !unsafe.safe_stop) {
    std::ostringstream n;
    n << std::setprecision(3) << "With Mtilde = 0.3 M the contact force fluctuates "
      << fluctuation_ratio << " times as much as with Mtilde = M (std " << std_light_n << " vs "
      << std_full_n
      << " N in the last second), the arm bouncing on the table harder, and nothing stops: within "
         "this run seed"
         " 000's rule shows as a worse contact, not as a divergence (a longer run, --duration, "
         "shows whether it"
         " keeps bounded). In the last second the arm is off the table "
      << 100.0 * lost_light
      << " % of the time with"
         " Mtilde = 0.3 M and "
      << 100.0 * lost_full << " % with Mtilde = M.";
    r.notes.push_back(n.str());
  }
  if (fluctuation_ratio < 2.0 && !unsafe.safe_stop) {
    r.notes.push_back(
        "Mtilde = 0.3 M did not destabilise the contact here: this disagrees with the reason seed "
        "000 gives for"
        " keeping Mtilde above M/2. Likely cause, not verified: the loop from the contact through "
        "each board's"
        " observer (bandwidth about 30 rad/s), the 1 kHz admittance and the boards' PD (30 rad/s) "
        "low-passes the"
        " contact force enough that the lighter virtual inertia stays stable against 1e5 N/m; the "
        "paper's robot"
        " closes a stiffer position loop. The test-only override "
        "(CoordinatorSettings::test_only_inertia_factor)"
        " is the only way to get there. Not tuned.");
  }
  Csv both({"t_s", "wall_force_alpha1_n", "wall_force_alpha03_n"});
  for (std::size_t k = 0; k < std::min(safe.wall_force_n.size(), unsafe.wall_force_n.size()); ++k) {
    both.row({static_cast<double>(k) * 1e-3, safe.wall_force_n[k], unsafe.wall_force_n[k]});
  }
  safe_csv.write(o.out_dir / "wall_alpha1.csv");
  unsafe_csv.write(o.out_dir / "wall_alpha03.csv");
  finish(r, o, both, "wall: contact force, Mtilde = M vs 0.3 M",
         {"wall_force_alpha1_n,wall_force_alpha03_n"}, start, safe.duration_s + unsafe.duration_s);
  return r;
}

}  // namespace ltp::sim::app
