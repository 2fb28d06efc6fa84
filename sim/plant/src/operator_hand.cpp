#include "ltp/sim/plant/operator_hand.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace ltp::sim {

void validate(const OperatorHandParameters& p) {
  if (p.waypoints.empty()) {
    throw std::invalid_argument("hand: needs at least one waypoint");
  }
  for (std::size_t i = 0; i < p.waypoints.size(); ++i) {
    const TimedVector& w = p.waypoints[i];
    if (!std::isfinite(w.time_s) || !w.value.allFinite()) {
      throw std::invalid_argument("hand: waypoint " + std::to_string(i) + " is not finite");
    }
    if (i > 0 && !(w.time_s > p.waypoints[i - 1].time_s)) {
      throw std::invalid_argument("hand: waypoint " + std::to_string(i) + " time " +
                                  std::to_string(w.time_s) +
                                  " s is not after the previous waypoint's");
    }
  }
  if (p.grasp.link < 0) {
    throw std::invalid_argument("hand: link must be >= 0");
  }
  if (!p.grasp.point_in_link_m.allFinite()) {
    throw std::invalid_argument("hand: point_in_link_m is not finite");
  }
  if (p.mode == OperatorHandParameters::Mode::path) {
    if (!(std::isfinite(p.stiffness_n_m) && p.stiffness_n_m > 0.0)) {
      throw std::invalid_argument("hand.stiffness_n_m = " + std::to_string(p.stiffness_n_m) +
                                  ": must be finite and > 0");
    }
    if (!(std::isfinite(p.damping_ns_m) && p.damping_ns_m >= 0.0)) {
      throw std::invalid_argument("hand.damping_ns_m = " + std::to_string(p.damping_ns_m) +
                                  ": must be finite and >= 0");
    }
  }
}

ScriptSample sample_script(const std::vector<TimedVector>& waypoints, double time_s) {
  if (time_s <= waypoints.front().time_s) {
    return {waypoints.front().value, Eigen::Vector3d::Zero()};
  }
  if (time_s >= waypoints.back().time_s) {
    return {waypoints.back().value, Eigen::Vector3d::Zero()};
  }
  std::size_t next = 1;
  while (waypoints[next].time_s <= time_s) ++next;
  const TimedVector& a = waypoints[next - 1];
  const TimedVector& b = waypoints[next];
  const Eigen::Vector3d rate = (b.value - a.value) / (b.time_s - a.time_s);
  return {a.value + rate * (time_s - a.time_s), rate};
}

OperatorHand::OperatorHand(const OperatorHandParameters& parameters,
                           const Eigen::Vector3d& grasp_start_position_m)
    : parameters_(parameters),
      path_origin_m_(parameters.path_relative_to_start ? grasp_start_position_m
                                                       : Eigen::Vector3d::Zero()) {
  validate(parameters_);
}

Eigen::Vector3d OperatorHand::hand_position_m(double time_s) const {
  return path_origin_m_ + sample_script(parameters_.waypoints, time_s).value;
}

LinearizedPointForce OperatorHand::linearize(double time_s, double step_s,
                                             const Eigen::Vector3d& point_position_m) const {
  LinearizedPointForce force;
  // The force over the step is the one at its end (the step is implicit in the spring).
  const ScriptSample sample = sample_script(parameters_.waypoints, time_s + step_s);
  if (parameters_.mode == OperatorHandParameters::Mode::force_profile) {
    force.offset_n = sample.value;
    return force;
  }
  const double k = parameters_.stiffness_n_m;
  const double d = parameters_.damping_ns_m;
  // p1 = p0 + h v: K (p_hand - p0 - h v) + D (v_hand - v).
  force.offset_n = k * (path_origin_m_ + sample.value - point_position_m) + d * sample.rate_per_s;
  force.velocity_gain_ns_m = (d + step_s * k) * Eigen::Matrix3d::Identity();
  return force;
}

}  // namespace ltp::sim
