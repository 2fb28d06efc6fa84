// Gravity and payload identification: the plan and the fit (gravity_identification.hpp).
#include "ltp/identify/gravity_identification.hpp"

#include <algorithm>
#include <cmath>
#include <random>

#include <Eigen/Dense>

#include "ltp/host/dynamics.hpp"

namespace ltp::identify {

namespace {

host::Matrix3 skew(const host::Vector3& v) {
  host::Matrix3 s;
  s << 0.0, -v.z(), v.y(), v.z(), 0.0, -v.x(), -v.y(), v.x(), 0.0;
  return s;
}

void require_fixed_base(const host::Model& model) {
  if (model.base_coordinates != 0)
    throw GravityIdentificationError("gravity identification: the robot '" + model.name +
                                     "' has a moving base; only fixed-base arms are identified");
}

}  // namespace

GravityPlan plan_gravity(const host::Model& model, const host::VectorX& start_rad,
                         const GravityPlanSettings& s) {
  require_fixed_base(model);
  const int n = model.actuated_joints();
  if (start_rad.size() != n)
    throw GravityIdentificationError("gravity identification: the start has " +
                                     std::to_string(start_rad.size()) + " joints, the robot " +
                                     std::to_string(n));
  if (!(s.postures >= 2 && s.sweep_amplitude_rad > 0.0 && s.sweep_leg_s > 0.0 && s.move_s > 0.0 &&
        s.posture_spread_rad >= 0.0 && s.limit_margin_rad >= 0.0))
    throw GravityIdentificationError(
        "gravity identification: at least 2 postures, and positive sweep, leg and move times");
  // Each joint's range for the postures' centres: inside the limits by the margin and the sweep.
  std::vector<double> lo(static_cast<std::size_t>(n)), hi(static_cast<std::size_t>(n));
  for (int j = 0; j < n; ++j) {
    const host::JointLimits& l = model.actuated(j).limits;
    const double keep = s.limit_margin_rad + s.sweep_amplitude_rad;
    const double min = std::isfinite(l.position_min_rad) ? l.position_min_rad + keep : -1e9;
    const double max = std::isfinite(l.position_max_rad) ? l.position_max_rad - keep : 1e9;
    if (!(min < max))
      throw GravityIdentificationError(
          "gravity identification: joint " + std::to_string(j + 1) + " (" + model.actuated(j).name +
          ") has no room for a sweep of +-" + std::to_string(s.sweep_amplitude_rad) +
          " rad inside its limits");
    lo[static_cast<std::size_t>(j)] = min;
    hi[static_cast<std::size_t>(j)] = max;
  }
  GravityPlan plan;
  std::mt19937 random(s.seed);
  std::uniform_real_distribution<double> offset(-s.posture_spread_rad, s.posture_spread_rad);
  double t = 0.0;
  plan.waypoint_times_s.push_back(t);
  plan.waypoint_positions_rad.push_back(start_rad);
  for (int k = 0; k < s.postures; ++k) {
    host::VectorX p = start_rad;
    for (int j = 0; j < n; ++j) {
      const auto u = static_cast<std::size_t>(j);
      p[j] = std::clamp(start_rad[j] + (k == 0 ? 0.0 : offset(random)), lo[u], hi[u]);
    }
    plan.postures_rad.push_back(p);
    const host::VectorX below = p.array() - s.sweep_amplitude_rad;
    const host::VectorX above = p.array() + s.sweep_amplitude_rad;
    t += s.move_s;
    plan.waypoint_times_s.push_back(t);
    plan.waypoint_positions_rad.push_back(below);
    plan.up_leg_middle_s.push_back(t + 0.5 * s.sweep_leg_s);
    t += s.sweep_leg_s;
    plan.waypoint_times_s.push_back(t);
    plan.waypoint_positions_rad.push_back(above);
    plan.down_leg_middle_s.push_back(t + 0.5 * s.sweep_leg_s);
    t += s.sweep_leg_s;
    plan.waypoint_times_s.push_back(t);
    plan.waypoint_positions_rad.push_back(below);
  }
  // The middle third of each leg: the speed is near its top and changes least there.
  plan.window_s = s.sweep_leg_s / 3.0;
  plan.duration_s = t;
  return plan;
}

PayloadFit fit_payload(const host::Model& model, int frame, const GravityPlan& plan,
                       const std::vector<GravitySample>& samples) {
  require_fixed_base(model);
  if (frame < 0 || frame >= static_cast<int>(model.frames.size()))
    throw GravityIdentificationError("gravity identification: no frame " + std::to_string(frame));
  const int n = model.actuated_joints();
  const std::size_t postures = plan.postures_rad.size();
  host::Data data(model);
  // Each leg's mean tau_hat and the regressor at its mean measured position; the two legs'
  // means (the friction cancels between them), stacked over the postures.
  Eigen::MatrixXd a(static_cast<Eigen::Index>(postures) * n, 4);
  Eigen::VectorXd b(static_cast<Eigen::Index>(postures) * n);
  const host::Vector3 g = model.gravity_m_s2;
  for (std::size_t k = 0; k < postures; ++k) {
    Eigen::MatrixXd regressor = Eigen::MatrixXd::Zero(n, 4);
    Eigen::VectorXd measured = Eigen::VectorXd::Zero(n);
    for (const double middle : {plan.up_leg_middle_s[k], plan.down_leg_middle_s[k]}) {
      host::VectorX q_sum = host::VectorX::Zero(n), tau_sum = host::VectorX::Zero(n);
      int count = 0;
      for (const GravitySample& s : samples) {
        if (std::abs(s.time_s - middle) > 0.5 * plan.window_s) continue;
        if (s.position_rad.size() != n || s.external_nm.size() != n)
          throw GravityIdentificationError("gravity identification: a sample with " +
                                           std::to_string(s.position_rad.size()) +
                                           " joints, the robot has " + std::to_string(n));
        q_sum += s.position_rad;
        tau_sum += s.external_nm;
        ++count;
      }
      if (count == 0)
        throw GravityIdentificationError("gravity identification: posture " +
                                         std::to_string(k + 1) +
                                         " has no samples in one of its sweep's legs");
      const host::VectorX q = q_sum / count;
      host::forward_kinematics(model, data, q);
      host::frame_jacobian(model, data, frame);
      const host::Matrix3 r = host::frame_rotation(model, data, frame);
      const Eigen::MatrixXd jv = data.J.topRows(3), jw = data.J.bottomRows(3);
      regressor.col(0) += 0.5 * jv.transpose() * g;
      regressor.rightCols(3) += -0.5 * jw.transpose() * skew(g) * r;
      measured += 0.5 * (tau_sum / count);
    }
    a.middleRows(static_cast<Eigen::Index>(k) * n, n) = regressor;
    b.segment(static_cast<Eigen::Index>(k) * n, n) = measured;
  }
  const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(a);
  if (qr.rank() < 4)
    throw GravityIdentificationError(
        "gravity identification: the postures do not determine the payload (rank " +
        std::to_string(qr.rank()) + " of 4); spread them wider");
  const Eigen::Vector4d theta = qr.solve(b);
  PayloadFit fit;
  fit.postures_used = static_cast<int>(postures);
  fit.mass_kg = theta[0];
  const Eigen::VectorXd residual = b - a * theta;
  const auto rows = static_cast<double>(b.size());
  fit.residual_before_rms_nm = std::sqrt(b.squaredNorm() / rows);
  fit.residual_after_rms_nm = std::sqrt(residual.squaredNorm() / rows);
  const double sigma2 = residual.squaredNorm() / std::max(1.0, rows - 4.0);
  const Eigen::Matrix4d covariance = sigma2 * (a.transpose() * a).inverse();
  fit.mass_std_kg = std::sqrt(std::max(0.0, covariance(0, 0)));
  fit.payload_found = fit.mass_kg >= 0.01 && fit.mass_kg >= 3.0 * fit.mass_std_kg;
  fit.com_m =
      fit.payload_found ? host::Vector3(theta.tail<3>() / fit.mass_kg) : host::Vector3::Zero();
  return fit;
}

}  // namespace ltp::identify
