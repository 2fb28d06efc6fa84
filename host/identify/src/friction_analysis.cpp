#include "ltp/identify/friction_analysis.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>

#include "ltp/host/dynamics.hpp"

namespace ltp::identify {

std::vector<Sample> friction_samples(const JointPlan& plan, const teach::Demonstration& recording,
                                     const host::ActuatorConfig& board, const host::Model* model,
                                     double gravity_lag_s) {
  if (plan.joint < 0 || plan.joint >= recording.info.joint_count)
    throw IdentificationError("joint " + std::to_string(plan.joint + 1) +
                              " is not in the recording (" +
                              std::to_string(recording.info.joint_count) + " joints)");
  if (model && model->actuated_joints() != recording.info.joint_count)
    throw IdentificationError("the recording has " + std::to_string(recording.info.joint_count) +
                              " joints, the robot config " +
                              std::to_string(model->actuated_joints()));
  const auto j = static_cast<std::size_t>(plan.joint);
  std::optional<host::Data> data;
  host::VectorX q;
  if (model && gravity_lag_s != 0.0) {
    data.emplace(*model);
    q = host::VectorX::Zero(model->coordinates());
  }
  // dG_j/dq_j at the recorded posture, by central differences over 1 mrad.
  auto gravity_slope = [&](const teach::Sample& s) {
    for (int i = 0; i < model->actuated_joints(); ++i)
      q[model->base_coordinates + i] = s.q_rad[static_cast<std::size_t>(i)];
    const int c = model->base_coordinates + plan.joint;
    constexpr double kStep_rad = 1e-3;
    double g[2];
    for (int side = 0; side < 2; ++side) {
      host::VectorX qs = q;
      qs[c] += side == 0 ? kStep_rad : -kStep_rad;
      host::forward_kinematics(*model, *data, qs);
      host::mass_matrix(*model, *data);
      host::gravity(*model, *data);
      g[side] = data->G[c];
    }
    return (g[0] - g[1]) / (2.0 * kStep_rad);
  };
  std::vector<Sample> out;
  out.reserve(recording.samples.size());
  DesignedBlockSampler sampler(plan, board);
  for (const teach::Sample& s : recording.samples) {
    if (!(s.time_s >= 0.0 && s.time_s <= plan.duration_s)) continue;
    Sample x = sampler.sample(s.time_s, s.q_rad[j], s.qd_rad_s[j], s.tau_ext_nm[j]);
    // The board subtracted G(q - v lag) = G(q) - v lag G': its estimate is short of that.
    if (data) x.friction_nm -= s.qd_rad_s[j] * gravity_lag_s * gravity_slope(s);
    out.push_back(x);
  }
  return out;
}

FrictionAnalysis analyse_friction(const JointPlan& plan, const std::vector<Sample>& samples,
                                  const ExperimentSettings& settings,
                                  const host::ActuatorConfig& configured, double sample_period_s) {
  FrictionAnalysis a;
  a.points = friction_points(plan, samples, settings, &a.stick_slip_moves);
  a.breakaway = breakaway_from_rest(plan, samples);
  a.breakaway_nm = a.breakaway.positive_moves && a.breakaway.negative_moves
                       ? 0.5 * (a.breakaway.positive_nm + a.breakaway.negative_nm)
                       : std::numeric_limits<double>::quiet_NaN();
  try {
    a.fit = fit_joint(a.points);
  } catch (const IdentificationError& e) {
    a.not_identified = e.what();
    return a;
  }
  const JointFrictionFit& fit = *a.fit;
  a.levels = uncertainty_levels(plan, samples, fit, settings,
                                configured.observer.moving_threshold_rad_s, sample_period_s);
  const host::FrictionModel& f = configured.friction;
  if (f.kind == host::FrictionModel::Kind::two_sigmoid) {
    a.update.coulomb_min_nm = fit.coulomb_min_nm;
    a.update.coulomb_max_nm = fit.coulomb_max_nm;
    a.update.viscous_nm_s_rad = fit.viscous_nms_rad;
  } else if (f.kind == host::FrictionModel::Kind::coulomb_viscous) {
    a.update.coulomb_nm = fit.coulomb_nm;
    a.update.viscous_nm_s_rad = fit.viscous_nms_rad;
  }
  if (f.presliding) {
    if (std::isfinite(a.breakaway_nm)) a.update.breakaway_nm = a.breakaway_nm;
    // The Stribeck velocity only where the sliding points reach into its zone and the fit's
    // excess over the sliding level agrees with the breakaway measured from rest (at least
    // half of it): a joint that stuck at the slow speeds has a fitted "zone" that is only
    // curvature in the noise (the YuMi wrists: 0.17 rad/s, excess 0.005 Nm against 0.13), and
    // keeps the config's.
    double slowest_point = std::numeric_limits<double>::infinity();
    for (const FrictionPoint& p : a.points)
      slowest_point = std::min(slowest_point, std::abs(p.velocity_rad_s));
    const double fitted_excess = fit.breakaway_nm - fit.coulomb_nm,
                 measured_excess = a.breakaway_nm - fit.coulomb_nm;
    if (slowest_point < fit.stribeck_velocity_rad_s && std::isfinite(measured_excess) &&
        fitted_excess >= 0.5 * measured_excess) {
      a.update.stribeck_velocity_rad_s = fit.stribeck_velocity_rad_s;
    }
  }
  return a;
}

}  // namespace ltp::identify
