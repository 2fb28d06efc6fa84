// From a demonstration to a replayable trajectory.
//
// 1. reduce_to_waypoints(): keeps the fewest samples such that the piecewise-linear (in time)
//    interpolation between kept samples is within `tolerance_rad` of every recorded sample on
//    every joint (Ramer-Douglas-Peucker with the time-aligned max-norm distance).
// 2. ReplayTrajectory: per joint a shape-preserving piecewise cubic (PCHIP, Fritsch-Carlson
//    slopes) through the waypoints, at rest at both ends, timed like the demonstration divided
//    by the speed factor, then, where needed, slowed down segment by segment until every
//    joint's velocity and acceleration limit holds everywhere (checked analytically: a cubic's
//    velocity peaks at a segment end or its vertex, its acceleration at a segment end): only
//    the fast parts of a demonstration are slowed, not the whole replay. PCHIP rather than a C2
//    spline because it never overshoots: between two waypoints each joint stays between their
//    values, so a pause in the demonstration is a pause in the replay and no joint leaves the
//    range the operator showed. The price is C1 continuity (acceleration steps at waypoints,
//    bounded by the acceleration limit).
// 3. plan_replay(): refuses to start when the arm is farther than `start_tolerance_rad` from the
//    first waypoint, unless asked to approach first, in which case a rest-to-rest approach at
//    `approach_speed_fraction` of the limits comes before the replay.
#pragma once

#include <cstddef>
#include <stdexcept>
#include <string>
#include <vector>

#include "ltp/teach/demonstration.hpp"

namespace ltp::teach {

struct ReplayError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct Waypoint {
  double time_s = 0;
  JointArray q_rad{};
};

// Throws ReplayError for an empty demonstration, a negative tolerance or non-increasing times.
std::vector<Waypoint> reduce_to_waypoints(const Demonstration& demo, double tolerance_rad);

struct JointLimits {
  int joint_count = 0;
  JointArray velocity_rad_s{};
  JointArray acceleration_rad_s2{};
  // The joints' position range, when known (a replay refuses a file that leaves it).
  bool has_position_limits = false;
  JointArray position_min_rad{};
  JointArray position_max_rad{};
};

struct TrajectoryPoint {
  JointArray q_rad{};
  JointArray qd_rad_s{};
  JointArray qdd_rad_s2{};
};

class ReplayTrajectory {
 public:
  // speed_factor: 1 replays at the demonstrated pace, 2 twice as fast (limits permitting).
  ReplayTrajectory(const std::vector<Waypoint>& waypoints, const JointLimits& limits,
                   double speed_factor);

  double duration_s() const { return knots_s_.back(); }
  // Duration over the demonstrated duration at this speed factor: the slow-down the limits
  // cost (1 when none was needed).
  double limit_stretch() const { return stretch_; }
  // Replay time at waypoint k.
  double waypoint_time_s(std::size_t k) const { return knots_s_.at(k); }
  // Clamped to the first point before 0 and the last after the end (at rest there).
  TrajectoryPoint sample(double t_s) const;
  int joint_count() const { return joint_count_; }

 private:
  int joint_count_;
  std::vector<double> knots_s_;
  std::vector<JointArray> q_;      // positions at the knots
  std::vector<JointArray> slope_;  // velocities at the knots
  double stretch_ = 1;
};

struct ReplayOptions {
  double speed_factor = 1;
  double start_tolerance_rad = 0.02;
  bool approach_first = false;
  double approach_speed_fraction = 0.1;
};

struct ReplayPlan {
  std::vector<ReplayTrajectory> phases;  // the approach (if any), then the replay
  double duration_s() const;
  TrajectoryPoint sample(double t_s) const;
};

// Throws ReplayError naming the joint and the distance when the start is too far.
ReplayPlan plan_replay(const JointArray& current_q_rad, const std::vector<Waypoint>& waypoints,
                       const JointLimits& limits, const ReplayOptions& options);

}  // namespace ltp::teach
