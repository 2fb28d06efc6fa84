// The operator's hand: the ground truth of every external-torque estimate.
//
// Either a spring-damper from a point on a link to a scripted hand path,
//   F = K (p_hand(t) - p) + D (v_hand(t) - v)   [N, world frame],
// or a scripted force profile F(t) applied at the point. Both scripts are piecewise linear in
// time between waypoints and hold their last value after the last waypoint (and their first
// before the first). A path may be given relative to where the point was when the hand took
// hold (the plant's start), so the same script fits any initial posture.
#pragma once

#include <vector>

#include <Eigen/Core>

#include "ltp/sim/plant/point_force.hpp"

namespace ltp::sim {

struct TimedVector {
  double time_s = 0.0;
  Eigen::Vector3d value = Eigen::Vector3d::Zero();  // a position [m] or a force [N]
};

struct OperatorHandParameters {
  enum class Mode { path, force_profile };
  AttachmentPoint grasp;
  Mode mode = Mode::path;
  double stiffness_n_m = 0.0;  // path mode only
  double damping_ns_m = 0.0;   // path mode only
  bool path_relative_to_start = true;
  std::vector<TimedVector> waypoints;  // positions (path) or forces (force profile)
};

// Throws std::invalid_argument naming the offending field: at least one waypoint, strictly
// increasing finite times, finite values, K > 0 and D >= 0 in path mode.
void validate(const OperatorHandParameters& parameters);

// Piecewise-linear evaluation of a script at time t: value and its time derivative.
struct ScriptSample {
  Eigen::Vector3d value;
  Eigen::Vector3d rate_per_s;
};
ScriptSample sample_script(const std::vector<TimedVector>& waypoints, double time_s);

class OperatorHand {
 public:
  // grasp_start_position_m: where the grasp point is when the hand takes hold.
  OperatorHand(const OperatorHandParameters& parameters,
               const Eigen::Vector3d& grasp_start_position_m);

  // The hand's force over the step [t, t + h] as a function of the grasp point's velocity.
  LinearizedPointForce linearize(double time_s, double step_s,
                                 const Eigen::Vector3d& point_position_m) const;
  // Where the hand is at time t (path mode: the spring's far end).
  Eigen::Vector3d hand_position_m(double time_s) const;
  const OperatorHandParameters& parameters() const { return parameters_; }

 private:
  OperatorHandParameters parameters_;
  Eigen::Vector3d path_origin_m_;
};

}  // namespace ltp::sim
