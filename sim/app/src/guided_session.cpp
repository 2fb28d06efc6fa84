#include "guided_session.hpp"

#include <cmath>
#include <cstdio>
#include <memory>
#include <sstream>

#include "ltp/host/dynamics.hpp"
#include "ltp/host/wrench.hpp"
#include "ltp/sim/app/estimate_quality.hpp"
#include "ltp/sim/loop/host_rigid_body_model.hpp"
#include "ltp/teach/recording_file.hpp"

namespace ltp::sim::app {

using coordinator::HostMode;

SimConfig without_host_armature(SimConfig c) {
  c.robot.model = host::without_rotor_inertia(std::move(c.robot.model));
  if (c.fixed_base_robot)
    c.fixed_base_robot->model = host::without_rotor_inertia(std::move(c.fixed_base_robot->model));
  return c;
}

SimConfig without_rotors(SimConfig c) {
  for (PlantJoint& j : c.plant.joints) j.motor.rotor_inertia_kgm2 = 0.0;
  return without_host_armature(std::move(c));
}

SimConfig with_finer_encoders(SimConfig c, int64_t factor) {
  for (PlantJoint& j : c.plant.joints) j.encoder.counts_per_turn *= factor;
  for (host::Joint& j : c.robot.model.joints) {
    if (j.actuator.encoder_counts_per_rev) *j.actuator.encoder_counts_per_rev *= factor;
  }
  return c;
}

std::string joint_col(const char* prefix, int j) {
  return std::string(prefix) + std::to_string(j + 1);
}

Eigen::Vector3d grasp_position(const Simulation& sim) {
  const OperatorHandParameters& h = sim.arm().plant().hand()->parameters();
  return sim.arm().rigid_body_model().point_position_m(h.grasp.link, h.grasp.point_in_link_m,
                                                       sim.arm().plant().position());
}

GuidedRun guided(const SimConfig& config, const RunOptions& o, const GuidedOptions& g) {
  Simulation sim(config.robot, config.plant, config.initial_position, config.settings);
  const int n = sim.coordinator().joint_count();
  if (!sim.coordinator().request_mode(g.mode))
    throw ScenarioError("the coordinator refused mode " + std::string(to_string(g.mode)));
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
  std::vector<std::vector<double>> pd(static_cast<std::size_t>(n)), ff(static_cast<std::size_t>(n)),
      op(static_cast<std::size_t>(n));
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
    r.grip_factor.push_back(sim.coordinator().grip_damping_factor());
    r.follow_error_m.push_back((hand - grasp).norm());
    if (std::isnan(r.onset_s) && (grasp - start).norm() > 0.005) r.onset_s = t;
    double wall_f = 0.0;
    for (std::size_t w = 0; w < plant.parameters().walls.size(); ++w)
      wall_f += plant.wall_force_n(w).norm();
    r.wall_force_n.push_back(wall_f);
    r.peak_wall_force_n = std::max(r.peak_wall_force_n, wall_f);
    const auto& tau_hat = sim.coordinator().estimated_external_torque_nm();
    const Eigen::VectorXd& tau_true = plant.hand_torque_nm();
    for (int j = 0; j < n; ++j) {
      if (std::abs(plant.velocity()[j]) > 0.05)
        r.tau_error_moving_nm.push_back(tau_hat[j] - tau_true[j]);
      r.tau_true_nm[static_cast<std::size_t>(j)].push_back(tau_true[j]);
      r.tau_hat_nm[static_cast<std::size_t>(j)].push_back(tau_hat[j]);
      const joint::TickTerms& terms = sim.arm().node(static_cast<std::size_t>(j)).module().terms();
      pd[static_cast<std::size_t>(j)].push_back(terms.pd_nm.to_double());
      ff[static_cast<std::size_t>(j)].push_back(terms.friction_feedforward_nm.to_double() +
                                                terms.dither_nm.to_double());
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
      std::vector<double> row = {t,        f,        grasp.x(), grasp.y(), grasp.z(),
                                 hand.x(), hand.y(), hand.z(),  wall_f};
      for (int j = 0; j < n; ++j) row.push_back(tau_true[j]);
      for (int j = 0; j < n; ++j) row.push_back(tau_hat[j]);
      // Where the estimate's error comes from: the plant's true friction against the board's
      // model of it (the observer's error is, to first order, their difference, low-passed).
      for (int j = 0; j < n; ++j)
        row.push_back(
            plant.friction_torque_nm()[plant.joint_coordinate(static_cast<std::size_t>(j))]);
      for (int j = 0; j < n; ++j) {
        row.push_back(sim.arm()
                          .node(static_cast<std::size_t>(j))
                          .module()
                          .terms()
                          .friction_mean_nm.to_double());
      }
      for (int j = 0; j < n; ++j)
        row.push_back(plant.velocity()[plant.joint_coordinate(static_cast<std::size_t>(j))]);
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
      r.safe_stop_reason = std::string(st.first_missing_joint >= 0 ? "missing" : "stopped") +
                           " joint " + std::to_string(j + 1);
      if (j >= 0) {
        r.safe_stop_reason += ", fault flags 0x" + [](unsigned v) {
          std::ostringstream h;
          h << std::hex << v;
          return h.str();
        }(sim.arm().node(static_cast<std::size_t>(j)).module().state().fault_flags);
      }
    }
    r.wire_clipped = sim.coordinator().status().wire_clipped_total;
    if (r.first_clipped.empty() && st.first_clipped_joint >= 0) {
      r.first_clipped = "first: joint " + std::to_string(st.first_clipped_joint + 1) + " " +
                        st.first_clipped_signal;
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
  std::vector<std::string> c = {"t_s",      "hand_force_n", "grasp_x_m", "grasp_y_m",   "grasp_z_m",
                                "hand_x_m", "hand_y_m",     "hand_z_m",  "wall_force_n"};
  for (int j = 0; j < n; ++j) c.push_back(joint_col("tau_true_nm_", j));
  for (int j = 0; j < n; ++j) c.push_back(joint_col("tau_hat_nm_", j));
  for (int j = 0; j < n; ++j) c.push_back(joint_col("friction_true_nm_", j));
  for (int j = 0; j < n; ++j) c.push_back(joint_col("friction_model_nm_", j));
  for (int j = 0; j < n; ++j) c.push_back(joint_col("velocity_true_rad_s_", j));
  if (detail) {
    for (const char* s :
         {"qd_ref_rad_s", "qd_rad_s", "pd_torque_nm", "friction_ff_dither_nm", "gravity_nm"})
      c.push_back(s);
  }
  return c;
}

void add_estimate_summary(ScenarioResult& r, const GuidedRun& run, const std::string& prefix) {
  double worst_ratio = 0.0, worst_correlation = 1.0;
  int loaded = 0;
  for (std::size_t j = 0; j < run.tau_true_nm.size(); ++j) {
    const JointEstimateQuality q = estimate_quality(run.tau_true_nm[j], run.tau_hat_nm[j]);
    if (!(q.true_rms_nm > kLoadedJointRmsNm)) continue;
    ++loaded;
    worst_ratio = std::isnan(q.error_ratio) || std::isnan(worst_ratio)
                      ? kNaN
                      : std::max(worst_ratio, q.error_ratio);
    worst_correlation = std::isnan(q.correlation) || std::isnan(worst_correlation)
                            ? kNaN
                            : std::min(worst_correlation, q.correlation);
  }
  const std::string over = std::to_string(loaded) + " joints with true RMS above 0.02 Nm";
  r.metrics.push_back(
      {prefix + "worst estimate error / true RMS", loaded ? worst_ratio : kNaN, "", over});
  r.metrics.push_back(
      {prefix + "lowest estimate correlation", loaded ? worst_correlation : kNaN, "", over});
}

void add_estimate_metrics(ScenarioResult& r, const GuidedRun& run, const host::Model& model,
                          const std::string& prefix) {
  for (std::size_t j = 0; j < run.tau_true_nm.size(); ++j) {
    const JointEstimateQuality q = estimate_quality(run.tau_true_nm[j], run.tau_hat_nm[j]);
    const std::string joint = prefix + "joint " + std::to_string(j + 1) + " (" +
                              model.actuated(static_cast<int>(j)).name + ") ";
    r.metrics.push_back(
        {joint + "true torque RMS", q.true_rms_nm, "Nm", "samples above 5 % of the joint's peak"});
    // A joint the hand does not load (true torque at rounding level, e.g. an axis through the
    // grasp point) has no estimate quality to score: its ratios would divide by noise.
    if (!(q.true_rms_nm > 1e-6)) continue;
    r.metrics.push_back({joint + "estimate error / true RMS", q.error_ratio, "", ""});
    r.metrics.push_back({joint + "estimate correlation", q.correlation, "", ""});
    r.metrics.push_back(
        {joint + "estimate slope", q.slope, "", "least squares, tau_hat on tau_true"});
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

std::string grip_damping_summary(const SimConfig& config) {
  const host::AdmittanceSettings& a = config.settings.coordinator.admittance;
  if (a.grip_damping.max_factor <= 1.0) return "off";
  std::ostringstream s;
  s << "on Dtilde " << a.damping_nms_per_rad[0] << " Nm s/rad, at most x"
    << a.grip_damping.max_factor;
  return s.str();
}

}  // namespace ltp::sim::app
