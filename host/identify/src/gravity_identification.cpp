// Gravity and payload identification: the plan and the fit (gravity_identification.hpp).
#include "ltp/identify/gravity_identification.hpp"

#include <algorithm>
#include <cmath>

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

GravityPlan to_gravity_plan(const GravityPostures& p) {
  auto vec = [](const std::vector<double>& v) {
    return host::VectorX(
        Eigen::Map<const Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size())));
  };
  GravityPlan plan;
  plan.waypoint_times_s = p.waypoint_times_s;
  for (const auto& q : p.waypoint_positions_rad) plan.waypoint_positions_rad.push_back(vec(q));
  for (const auto& q : p.postures_rad) plan.postures_rad.push_back(vec(q));
  plan.up_leg_middle_s = p.up_leg_middle_s;
  plan.down_leg_middle_s = p.down_leg_middle_s;
  plan.window_s = p.window_s;
  plan.duration_s = p.duration_s;
  return plan;
}

GravityPlan plan_gravity(const host::Model& model, const host::VectorX& start_rad,
                         const GravityPlanSettings& s) {
  require_fixed_base(model);
  const int n = model.actuated_joints();
  if (start_rad.size() != n)
    throw GravityIdentificationError("gravity identification: the start has " +
                                     std::to_string(start_rad.size()) + " joints, the robot " +
                                     std::to_string(n));
  std::vector<double> start(static_cast<std::size_t>(n)), lo(start.size()), hi(start.size());
  for (int j = 0; j < n; ++j) {
    const auto u = static_cast<std::size_t>(j);
    start[u] = start_rad[j];
    lo[u] = model.actuated(j).limits.position_min_rad;
    hi[u] = model.actuated(j).limits.position_max_rad;
  }
  return to_gravity_plan(plan_gravity_postures(start, lo, hi, s));
}

std::vector<GravitySample> gravity_samples(const teach::Demonstration& recording, int joints) {
  if (recording.info.joint_count != joints)
    throw GravityIdentificationError("gravity identification: the recording has " +
                                     std::to_string(recording.info.joint_count) +
                                     " joints, the robot " + std::to_string(joints));
  std::vector<GravitySample> out;
  out.reserve(recording.samples.size());
  for (const teach::Sample& r : recording.samples) {
    GravitySample s;
    s.time_s = r.time_s;
    s.position_rad.resize(joints);
    s.external_nm.resize(joints);
    for (int j = 0; j < joints; ++j) {
      s.position_rad[j] = r.q_rad[static_cast<std::size_t>(j)];
      s.external_nm[j] = r.tau_ext_nm[static_cast<std::size_t>(j)];
    }
    out.push_back(std::move(s));
  }
  return out;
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
