// ltp-sim scenario: seed 000 Fig. 5, the admittance's contribution (run_fig5). Shared parts:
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

// ---- fig5: the admittance's contribution ------------------------------------------------------

}  // namespace

ScenarioResult run_fig5(const RunOptions& o) {
  const auto start = Clock::now();
  ScenarioResult r{
      "fig5", "Seed 000 Fig. 5: the admittance controller's contribution during a guided motion",
      {},     {},
      {},     {},
      {},     0,
      0,      cpu_s()};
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
  r.metrics.push_back(
      {"friction feedforward + dither RMS, joint 1", run.feedforward_rms_nm[detail], "Nm", ""});
  r.metrics.push_back({"operator torque RMS, joint 1", run.operator_rms_nm[detail], "Nm", ""});
  r.metrics.push_back({"admittance share of the assist, all joints", pd_sum / (pd_sum + ff_sum), "",
                       "RMS PD / (RMS PD + RMS feedforward)"});
  r.metrics.push_back({"operator torque RMS summed over joints", op_sum, "Nm", ""});
  add_estimate_metrics(r, run, config.robot.model, "");
  finish(
      r, o, csv, "fig5: joint 1 in active lead-through: admittance reference and torque terms",
      {"tau_true_nm_1,tau_hat_nm_1", "qd_ref_rad_s,qd_rad_s", "pd_torque_nm,friction_ff_dither_nm"},
      start, run.duration_s);
  return r;
}

}  // namespace ltp::sim::app
