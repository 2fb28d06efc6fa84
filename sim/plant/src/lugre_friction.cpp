#include "ltp/sim/plant/lugre_friction.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace ltp::sim {

namespace {
void require(bool condition, const std::string& field, double value, const char* rule) {
  if (!condition) {
    throw std::invalid_argument("friction." + field + " = " + std::to_string(value) + ": " + rule);
  }
}
}  // namespace

void validate(const LuGreParameters& p) {
  require(std::isfinite(p.bristle_stiffness_nm_rad) && p.bristle_stiffness_nm_rad > 0.0,
          "bristle_stiffness_nm_rad", p.bristle_stiffness_nm_rad, "must be finite and > 0");
  require(std::isfinite(p.bristle_damping_nms_rad) && p.bristle_damping_nms_rad >= 0.0,
          "bristle_damping_nms_rad", p.bristle_damping_nms_rad, "must be finite and >= 0");
  require(std::isfinite(p.viscous_nms_rad) && p.viscous_nms_rad >= 0.0, "viscous_nms_rad",
          p.viscous_nms_rad, "must be finite and >= 0");
  require(std::isfinite(p.coulomb_nm) && p.coulomb_nm > 0.0, "coulomb_nm", p.coulomb_nm,
          "must be finite and > 0");
  require(std::isfinite(p.stiction_nm) && p.stiction_nm >= p.coulomb_nm, "stiction_nm",
          p.stiction_nm, "must be finite and >= coulomb_nm (breakaway is never below sliding)");
  require(std::isfinite(p.stribeck_velocity_rad_s) && p.stribeck_velocity_rad_s > 0.0,
          "stribeck_velocity_rad_s", p.stribeck_velocity_rad_s, "must be finite and > 0");
}

LuGreFriction::LuGreFriction(const LuGreParameters& parameters) : parameters_(parameters) {
  validate(parameters_);
}

double LuGreFriction::stribeck_torque_nm(double velocity_rad_s) const {
  const double ratio = velocity_rad_s / parameters_.stribeck_velocity_rad_s;
  return parameters_.coulomb_nm +
         (parameters_.stiction_nm - parameters_.coulomb_nm) * std::exp(-ratio * ratio);
}

double LuGreFriction::steady_state_torque_nm(double velocity_rad_s) const {
  const double sign = velocity_rad_s > 0.0 ? 1.0 : (velocity_rad_s < 0.0 ? -1.0 : 0.0);
  return sign * stribeck_torque_nm(velocity_rad_s) + parameters_.viscous_nms_rad * velocity_rad_s;
}

LuGreFriction::StepPrediction LuGreFriction::predict(double start_velocity_rad_s,
                                                     double step_s) const {
  const LuGreParameters& p = parameters_;
  const double rate_1_s = p.bristle_stiffness_nm_rad * std::abs(start_velocity_rad_s) /
                          stribeck_torque_nm(start_velocity_rad_s);
  const double retention = 1.0 / (1.0 + step_s * rate_1_s);
  const double z0 = bristle_deflection_rad_;
  // z1 = retention (z0 + h v1); zdot = (z1 - z0) / h = retention v1 - rate retention z0.
  // tau = sigma0 z1 + sigma1 zdot + sigma2 v1, collected into offset + damping v1.
  const double offset_nm = p.bristle_stiffness_nm_rad * retention * z0 -
                           p.bristle_damping_nms_rad * rate_1_s * retention * z0;
  const double damping_nms_rad = p.bristle_stiffness_nm_rad * retention * step_s +
                                 p.bristle_damping_nms_rad * retention + p.viscous_nms_rad;
  return StepPrediction{offset_nm, damping_nms_rad, retention, step_s};
}

void LuGreFriction::finish(const StepPrediction& prediction, double end_velocity_rad_s) {
  bristle_deflection_rad_ =
      prediction.retention * (bristle_deflection_rad_ + prediction.step_s * end_velocity_rad_s);
  torque_nm_ = prediction.offset_nm + prediction.damping_nms_rad * end_velocity_rad_s;
}

void LuGreFriction::step_at_velocity(double velocity_rad_s, double step_s) {
  finish(predict(velocity_rad_s, step_s), velocity_rad_s);
}

}  // namespace ltp::sim
