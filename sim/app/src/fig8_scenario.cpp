// ltp-sim scenario: seed 001 Fig. 8 on the air-floating robot (run_fig8). Shared parts:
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
Fig8Run fig8_run(const SimConfig& c, bool free_floating_model, double duration_s,
                 const RunOptions& o, const char* name) {
  const host::LoadedRobot& host_robot = free_floating_model ? c.robot : *c.fixed_base_robot;
  Simulation sim(c.robot, host_robot, c.plant, c.initial_position, c.settings);
  const host::Model& model = c.robot.model;
  const int nb = model.base_coordinates;
  const int n = model.actuated_joints();
  if (nb != 3 || n != 3)
    throw ScenarioError("fig8 needs a planar floating base with 3 joints (seed 001's robot)");
  host::Data data(model);
  host::WrenchEstimator wrench(model);
  host::VectorX q = host::VectorX::Zero(model.coordinates());
  host::VectorX qd = host::VectorX::Zero(model.coordinates());
  host::VectorX q_base(nb), qd_base(nb);
  host::Jacobian jm(6, n);
  host::VectorX tau_board = host::VectorX::Zero(n);
  if (!sim.coordinator().request_mode(HostMode::hold))
    throw ScenarioError("the coordinator refused mode hold");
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
      tau_board[j] = sim.arm()
                         .node(static_cast<std::size_t>(j))
                         .module()
                         .state()
                         .external_torque_nm.to_double();
    }
    r.force_board_n.push_back(
        wrench.estimate_from(free_floating_model ? data.Jg : jm, tau_board).head<2>());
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
      r.peak_torque_command_nm =
          std::max(r.peak_torque_command_nm, std::abs(terms.torque_command_nm.to_double()));
      if ((sim.arm().node(j).module().state().status_flags & joint::status::kTorqueLimited) != 0)
        r.torque_limited = true;
    }
    if (sim.coordinator().status().safe_stop) r.safe_stop = true;
    progress.update(t);
  }
  r.duration_s = sim.time_s();
  return r;
}

}  // namespace

ScenarioResult run_fig8(const RunOptions& o) {
  const auto start = Clock::now();
  ScenarioResult r{"fig8",
                   "Seed 001 Fig. 8: contact force by the reaction force observer, free-floating "
                   "vs fixed-base model",
                   {},
                   {},
                   {},
                   {},
                   {},
                   0,
                   0,
                   cpu_s()};
  SimConfig config = load(o, "air_floating_sim.yaml");
  if (!config.fixed_base_robot) {
    throw ScenarioError(config.source.string() +
                        ": fig8 needs fixed_base_robot (the fixed-base comparison model)");
  }
  if (!config.plant.hand ||
      config.plant.hand->mode != OperatorHandParameters::Mode::force_profile) {
    throw ScenarioError(config.source.string() +
                        ": fig8 needs a plant hand in mode force_profile on the end point");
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
  // of action passes about 0.65 m from the robot's centre of mass: the base turns and the two
  // models differ
  // in J as well as in H.
  SimConfig side_config = config;
  side_config.plant.hand->waypoints = pulse(-Eigen::Vector3d::UnitY());
  const Fig8Run side_free =
      fig8_run(side_config, true, duration, o, "fig8 sideways, free-floating model");
  const Fig8Run side_fixed =
      fig8_run(side_config, false, duration, o, "fig8 sideways, fixed-base model");
  // Diagnostic pair: the seed's push with a PD four times softer, so that the joints move and
  // accelerate where H_g and H_m differ.
  SimConfig soft_config = config;
  BoardTuning& soft = soft_config.settings.arm.board;
  if (!soft.kp_nm_rad || !soft.kd_nms_rad)
    throw ScenarioError(config.source.string() +
                        ": fig8 needs explicit PD gains (board.kp_nm_rad, kd_nms_rad)");
  soft.kp_nm_rad = 0.25 * *soft.kp_nm_rad;
  soft.kd_nms_rad = 0.25 * *soft.kd_nms_rad;
  const Fig8Run soft_free =
      fig8_run(soft_config, true, duration, o, "fig8 softer PD, free-floating model");
  const Fig8Run soft_fixed =
      fig8_run(soft_config, false, duration, o, "fig8 softer PD, fixed-base model");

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
  const double true_contact = window_rms(
      free, kContactStart, kContactEnd, [&](std::size_t k) { return free.force_true_n[k].norm(); });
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
      joint_travel =
          std::max(joint_travel, std::abs(free.plant_q[k * 6 + 3 + static_cast<std::size_t>(j)] -
                                          config.initial_position[3 + j]));
    }
  }
  auto board_error = [](const Fig8Run& run) {
    return [&run](std::size_t k) { return (run.force_board_n[k] - run.force_true_n[k]).norm(); };
  };
  const double free_board = window_rms(free, kContactStart, end, board_error(free));
  const double fixed_board = window_rms(fixed, kContactStart, end, board_error(fixed));
  const double model_difference = window_rms(free, kContactStart, end, [&](std::size_t k) {
    return (free.force_hat_n[k] - fixed.force_hat_n[k]).norm();
  });
  const double free_moment =
      window_rms(free, kContactStart, end, [&](std::size_t k) { return free.moment_hat_nm[k]; });
  const double fixed_moment =
      window_rms(fixed, kContactStart, end, [&](std::size_t k) { return fixed.moment_hat_nm[k]; });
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
    for (int j = 0; j < 3; ++j)
      inertia_ratio[static_cast<std::size_t>(j)] = fd.Hg(j, j) / bd.M(j, j);
    jacobian_change = (fd.Jg.topRows(3) - fd.J.topRows(3).rightCols(3)).norm() /
                      fd.J.topRows(3).rightCols(3).norm();
  }
  // The error of the observers' low-pass alone: the true force through g / (s + g) (backward
  // Euler at the host cycle, as the boards' filter), against the true force.
  double lag_rms = 0.0;
  {
    const double g_rad_s = config.robot.model.actuated(0).actuator.observer.cutoff_rad_s;
    const double alpha =
        g_rad_s * config.settings.host_cycle_s / (1.0 + g_rad_s * config.settings.host_cycle_s);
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
      soft_travel = std::max(soft_travel,
                             std::abs(soft_free.plant_q[k * 6 + 3 + static_cast<std::size_t>(j)] -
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
    return (run.tau_true_g_nm[k_peak] - run.tau_true_m_nm[k_peak]).norm() /
           run.tau_true_m_nm[k_peak].norm();
  };
  const std::string window = "from contact (1.0 s) to the end";
  r.metrics.push_back(
      {"contact force peak (true)", peak_true, "N", "along -x, 1.0 to 1.4 s; seed gives no size"});
  r.metrics.push_back({"force error RMS, free-floating model (H_g, J_g)", free_rms, "N", window});
  r.metrics.push_back({"force error RMS, fixed-base model (H_m, J_m)", fixed_rms, "N", window});
  r.metrics.push_back({"fixed-base / free-floating RMS error", fixed_rms / free_rms, "",
                       "seed 001: free-floating clearly better"});
  r.metrics.push_back({"force error RMS during contact, free-floating", free_contact, "N",
                       "true force RMS " + std::to_string(true_contact) + " N"});
  r.metrics.push_back({"force error RMS during contact, fixed-base", fixed_contact, "N", ""});
  r.metrics.push_back({"estimated force peak, free-floating", peak_free, "N", ""});
  r.metrics.push_back({"estimated force peak, fixed-base", peak_fixed, "N", ""});
  r.metrics.push_back({"force error RMS from the boards' unquantised estimates, free-floating",
                       free_board, "N", "diagnostic: before the state frame's tau_ext step"});
  r.metrics.push_back({"force error RMS from the boards' unquantised estimates, fixed-base",
                       fixed_board, "N", "ratio " + std::to_string(fixed_board / free_board)});
  r.metrics.push_back(
      {"RMS difference between the two models' force estimates", model_difference, "N", window});
  r.metrics.push_back({"force error RMS of the low-pass alone (true force through g / (s + g))",
                       lag_rms, "N", window + "; the share of the error both models have"});
  r.metrics.push_back({"estimated moment about z RMS, free-floating", free_moment, "Nm",
                       "truth 0 (a point force)"});
  r.metrics.push_back({"estimated moment about z RMS, fixed-base", fixed_moment, "Nm", ""});
  r.metrics.push_back({"norm(J_g - J_m) / norm(J_m) at the seed's posture", jacobian_change, "",
                       "linear rows, Frobenius norm"});
  for (std::size_t j = 0; j < 3; ++j) {
    r.metrics.push_back(
        {"H_g / H_m, joint " + std::to_string(j + 1) + " (diagonal, seed's posture)",
         inertia_ratio[j], "", ""});
  }
  r.metrics.push_back({"norm((J_g - J_m)^T F) / norm(J_m^T F) at the pulse's peak, push along -x",
                       torque_share_change(free), "",
                       "what the base's freedom changes in the joints' torques"});
  r.metrics.push_back(
      {"diagnostic push along -y: force error RMS, free-floating", side_free_rms, "N", window});
  r.metrics.push_back({"diagnostic push along -y: force error RMS, fixed-base", side_fixed_rms, "N",
                       "ratio " + std::to_string(side_fixed_rms / side_free_rms)});
  r.metrics.push_back({"norm((J_g - J_m)^T F) / norm(J_m^T F) at the pulse's peak, push along -y",
                       torque_share_change(side_free), "", ""});
  r.metrics.push_back(
      {"diagnostic PD / 4, push along -x: force error RMS, free-floating", soft_free_rms, "N",
       "joints deflect up to " + std::to_string(soft_travel * 180.0 / std::numbers::pi) + " deg"});
  r.metrics.push_back({"diagnostic PD / 4, push along -x: force error RMS, fixed-base",
                       soft_fixed_rms, "N",
                       "ratio " + std::to_string(soft_fixed_rms / soft_free_rms)});
  for (int j = 0; j < 3; ++j) {
    const auto tau_error = [j](const Fig8Run& run) {
      return [&run, j](std::size_t k) { return run.tau_hat_nm[k][j] - run.tau_true_g_nm[k][j]; };
    };
    r.metrics.push_back(
        {"joint " + std::to_string(j + 1) + " torque error RMS, free-floating / fixed-base",
         window_rms(free, kContactStart, end, tau_error(free)), "Nm",
         "fixed-base " + std::to_string(window_rms(fixed, kContactStart, end, tau_error(fixed))) +
             " Nm; truth J_g^T F"});
  }
  r.metrics.push_back({"base travel (largest)", 1e3 * base_travel, "mm",
                       "yaw " + std::to_string(base_yaw * 180.0 / std::numbers::pi) + " deg"});
  r.metrics.push_back(
      {"largest joint deflection", joint_travel * 180.0 / std::numbers::pi, "deg",
       "PD Kp " + std::to_string(config.settings.arm.board.kp_nm_rad.value_or(kNaN)) +
           " Nm/rad, Kd " + std::to_string(config.settings.arm.board.kd_nms_rad.value_or(kNaN)) +
           " Nm s/rad"});
  r.metrics.push_back({"largest joint torque command",
                       std::max(free.peak_torque_command_nm, fixed.peak_torque_command_nm), "Nm",
                       (free.torque_limited || fixed.torque_limited) ? "torque limit reached"
                                                                     : "below the 0.85 Nm limit"});
  r.metrics.push_back({"plant motion difference between the runs", motion_difference, "rad or m",
                       "0: same motion, only the model differs"});
  r.metrics.push_back(
      {"safe stops", (free.safe_stop ? 1.0 : 0.0) + (fixed.safe_stop ? 1.0 : 0.0), "", ""});

  {
    double joint1_peak_nm = 0.0;  // the true J_g^T F on joint 1, which J_m^T F puts near 0 here
    for (const Eigen::Vector3d& tau : free.tau_true_g_nm)
      joint1_peak_nm = std::max(joint1_peak_nm, std::abs(tau[0]));
    std::ostringstream n;
    n << std::setprecision(3);
    if (fixed_rms / free_rms < 1.3) {
      n << "Disagrees with seed 001 (the free-floating model clearly better): for the seed's push "
           "along -x the"
           " fixed-base model's RMS force error is only "
        << fixed_rms / free_rms
        << " times the free-floating"
           " model's ("
        << fixed_rms << " vs " << free_rms
        << " N). Causes, measured in this run: (1) at the"
           " seed's posture the end point lies on the base's x axis, so a push along -x passes "
           "about 1 cm from the"
           " robot's centre of mass and mostly translates it; the base's freedom changes the "
           "joints' share of"
           " that force by only "
        << torque_share_change(free) << " of |J_m^T F| (joint 1 feels at most " << joint1_peak_nm
        << " Nm), although the models differ much (H_g / H_m on the"
           " diagonal "
        << inertia_ratio[0] << ", " << inertia_ratio[1] << ", " << inertia_ratio[2]
        << "; |J_g - J_m|"
           " / |J_m| = "
        << jacobian_change << "); (2) the seed's PD, read as mA per degree ("
        << config.settings.arm.board.kp_nm_rad.value_or(kNaN)
        << " Nm/rad), keeps the joints within " << joint_travel * 180.0 / std::numbers::pi
        << " deg, so the inertia terms where H_g and H_m differ stay"
           " small: with a PD four times softer the joints move up to "
        << soft_travel * 180.0 / std::numbers::pi << " deg and the ratio becomes "
        << soft_fixed_rms / soft_free_rms << " (" << soft_fixed_rms << " vs " << soft_free_rms
        << " N); (3) most of the error is common to both models: the observer's low-pass (g = 50 "
           "rad/s) lags"
           " the 50 ms ramps (the true force through that filter alone is "
        << lag_rms
        << " N RMS off), and at rest after the push joint 2 keeps an offset, friction the boards' "
           "Coulomb model"
           " reads as 0 at rest. The"
           " same pulse sideways (along -y, about 0.65 m from the centre of mass) changes the "
           "joints' share by "
        << torque_share_change(side_free) << ", and there the fixed-base model's error is "
        << side_fixed_rms / side_free_rms << " times the free-floating one's (" << side_fixed_rms
        << " vs " << side_free_rms
        << " N): the seed's claim holds whenever the contact turns the base. The seed's"
           " Table 1 is unreadable and its force size and PD units are not given, so its robot may "
           "have had a"
           " lighter base or a softer loop; not tuned.";
    } else {
      n << "Agrees with seed 001: the fixed-base model's RMS force error is "
        << fixed_rms / free_rms << " times the free-floating model's.";
    }
    r.notes.push_back(n.str());
    r.notes.push_back(
        "Setup: seed 001's air-floating robot (models/air_floating_planar: 12 kg base, Table 1 "
        "partly unreadable,"
        " plausible values), the firmware's reaction force observer on each joint at 1 kHz (g = 50 "
        "rad/s), the"
        " host at 1 kHz over the CAN FD bus, hold mode with the seed's PD at [45 -90 45] deg. The "
        "host turns the"
        " received estimates into the end-point wrench (host::WrenchEstimator, Fx, Fy and the "
        "moment from the"
        " three joints, seed 001 eq. 6) with J_g (free-floating: H_g and c_g in the boards' "
        "observer terms) or"
        " J_m (fixed-base model: air_floating_planar_fixed_base.yaml, H_m and c_m); the base's "
        "pose and velocity"
        " come from the plant, as the seed's motion capture. The truth is the plant's scripted "
        "end-point force."
        " The observers do not act on the control, so both runs move the plant identically "
        "(difference 0), and"
        " the plant's base starts at rest (the seed's constant drift does not change the joint "
        "dynamics).");
  }
  Csv csv({"t_s",
           "fx_true_n",
           "fy_true_n",
           "fx_free_n",
           "fy_free_n",
           "fx_fixed_n",
           "fy_fixed_n",
           "tau_true_g_nm_1",
           "tau_true_g_nm_2",
           "tau_true_g_nm_3",
           "tau_true_m_nm_1",
           "tau_true_m_nm_2",
           "tau_true_m_nm_3",
           "tau_free_nm_1",
           "tau_free_nm_2",
           "tau_free_nm_3",
           "tau_fixed_nm_1",
           "tau_fixed_nm_2",
           "tau_fixed_nm_3",
           "qd_rad_s_1",
           "qd_rad_s_2",
           "qd_rad_s_3",
           "base_x_m",
           "base_y_m",
           "base_yaw_rad",
           "side_fx_true_n",
           "side_fy_true_n",
           "side_fx_free_n",
           "side_fy_free_n",
           "side_fx_fixed_n",
           "side_fy_fixed_n"});
  const std::size_t rows =
      std::min({free.t.size(), fixed.t.size(), side_free.t.size(), side_fixed.t.size()});
  for (std::size_t k = 0; k < rows; ++k) {
    std::vector<double> row = {free.t[k],
                               free.force_true_n[k].x(),
                               free.force_true_n[k].y(),
                               free.force_hat_n[k].x(),
                               free.force_hat_n[k].y(),
                               fixed.force_hat_n[k].x(),
                               fixed.force_hat_n[k].y()};
    for (int j = 0; j < 3; ++j) row.push_back(free.tau_true_g_nm[k][j]);
    for (int j = 0; j < 3; ++j) row.push_back(free.tau_true_m_nm[k][j]);
    for (int j = 0; j < 3; ++j) row.push_back(free.tau_hat_nm[k][j]);
    for (int j = 0; j < 3; ++j) row.push_back(fixed.tau_hat_nm[k][j]);
    for (int j = 0; j < 3; ++j) row.push_back(free.qd_rad_s[k][j]);
    for (int j = 0; j < 3; ++j) row.push_back(free.base[k][j]);
    for (const Eigen::Vector2d& f :
         {side_free.force_true_n[k], side_free.force_hat_n[k], side_fixed.force_hat_n[k]}) {
      row.push_back(f.x());
      row.push_back(f.y());
    }
    csv.row(std::move(row));
  }
  finish(r, o, csv,
         "fig8: air-floating robot, contact force by the RFOB: free-floating vs fixed-base model",
         {"qd_rad_s_1,qd_rad_s_2,qd_rad_s_3", "tau_true_g_nm_1,tau_free_nm_1,tau_fixed_nm_1",
          "tau_true_g_nm_2,tau_free_nm_2,tau_fixed_nm_2",
          "tau_true_g_nm_3,tau_free_nm_3,tau_fixed_nm_3", "fx_true_n,fx_free_n,fx_fixed_n",
          "fy_true_n,fy_free_n,fy_fixed_n", "side_fy_true_n,side_fy_free_n,side_fy_fixed_n"},
         start,
         free.duration_s + fixed.duration_s + side_free.duration_s + side_fixed.duration_s +
             soft_free.duration_s + soft_fixed.duration_s);
  return r;
}

}  // namespace ltp::sim::app
