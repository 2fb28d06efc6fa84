#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "ltp/teach/replay.hpp"

namespace {

using namespace ltp::teach;

constexpr double kPi = 3.14159265358979323846;

// Joint j moves out and back, (0.3 + 0.05 j) * (1 - cos(2 pi t / T)) over T = samples/rate:
// at rest at both ends like a real demonstration; peak speed (0.3 + 0.05 j) 2 pi / T.
Demonstration smooth_demo(int joints, int samples, double rate_hz) {
  Demonstration d;
  d.info.joint_count = joints;
  d.info.rate_hz = rate_hz;
  const double period_s = (samples - 1) / rate_hz;
  for (int k = 0; k < samples; ++k) {
    Sample s;
    s.time_s = k / rate_hz;
    for (int j = 0; j < joints; ++j) {
      s.q_rad[j] = (0.3 + 0.05 * j) * (1 - std::cos(2 * kPi * s.time_s / period_s)) - 0.2 * j;
    }
    d.samples.push_back(s);
  }
  return d;
}

JointLimits limits(int joints, double v, double a) {
  JointLimits l;
  l.joint_count = joints;
  for (int j = 0; j < joints; ++j) {
    l.velocity_rad_s[j] = v;
    l.acceleration_rad_s2[j] = a;
  }
  return l;
}

double max_deviation(const Demonstration& d, const std::vector<Waypoint>& w) {
  // Piecewise-linear-in-time reconstruction from the waypoints, against every sample.
  double worst = 0;
  size_t seg = 0;
  const double t0 = d.samples.front().time_s;
  for (const Sample& s : d.samples) {
    const double t = s.time_s - t0;
    while (seg + 2 < w.size() && w[seg + 1].time_s < t) ++seg;
    const double u = (t - w[seg].time_s) / (w[seg + 1].time_s - w[seg].time_s);
    for (int j = 0; j < d.info.joint_count; ++j) {
      const double q = w[seg].q_rad[j] + u * (w[seg + 1].q_rad[j] - w[seg].q_rad[j]);
      worst = std::max(worst, std::fabs(q - s.q_rad[j]));
    }
  }
  return worst;
}

TEST(Waypoints, ReductionKeepsEverySampleWithinTheTolerance) {
  const Demonstration d = smooth_demo(7, 10000, 1000);  // 10 s at 1 kHz
  for (double tol : {1e-2, 1e-3, 1e-4}) {
    const auto w = reduce_to_waypoints(d, tol);
    EXPECT_LE(max_deviation(d, w), tol) << "tolerance " << tol;
    EXPECT_LT(w.size(), d.samples.size() / 5) << "tolerance " << tol;
    EXPECT_EQ(w.front().time_s, 0);
    EXPECT_EQ(w.back().q_rad, d.samples.back().q_rad);
  }
  // A tighter tolerance keeps more points.
  EXPECT_GT(reduce_to_waypoints(d, 1e-4).size(), reduce_to_waypoints(d, 1e-2).size());
}

TEST(Waypoints, BadInputIsRejected) {
  Demonstration empty;
  empty.info.joint_count = 7;
  EXPECT_THROW(reduce_to_waypoints(empty, 1e-3), ReplayError);
  Demonstration d = smooth_demo(2, 10, 100);
  EXPECT_THROW(reduce_to_waypoints(d, -1), ReplayError);
  d.samples[5].time_s = d.samples[4].time_s;
  EXPECT_THROW(reduce_to_waypoints(d, 1e-3), ReplayError);
}

// Samples the trajectory densely and returns the worst |qd|/limit and |qdd|/limit.
std::pair<double, double> worst_ratios(const ReplayTrajectory& tr, const JointLimits& l) {
  double v = 0, a = 0;
  for (double t = 0; t <= tr.duration_s(); t += 1e-4) {
    const TrajectoryPoint p = tr.sample(t);
    for (int j = 0; j < l.joint_count; ++j) {
      v = std::max(v, std::fabs(p.qd_rad_s[j]) / l.velocity_rad_s[j]);
      a = std::max(a, std::fabs(p.qdd_rad_s2[j]) / l.acceleration_rad_s2[j]);
    }
  }
  return {v, a};
}

TEST(ReplayTrajectory, PassesThroughWaypointsAndStartsAndEndsAtRest) {
  const Demonstration d = smooth_demo(7, 5000, 1000);
  const auto w = reduce_to_waypoints(d, 1e-3);
  const ReplayTrajectory tr(w, limits(7, 3, 30), 1.0);
  for (std::size_t k = 0; k < w.size(); ++k) {
    const TrajectoryPoint p = tr.sample(tr.waypoint_time_s(k));
    for (int j = 0; j < 7; ++j) EXPECT_NEAR(p.q_rad[j], w[k].q_rad[j], 1e-12);
  }
  const TrajectoryPoint start = tr.sample(0), end = tr.sample(tr.duration_s());
  for (int j = 0; j < 7; ++j) {
    EXPECT_EQ(start.qd_rad_s[j], 0);
    EXPECT_EQ(end.qd_rad_s[j], 0);
  }
}

TEST(ReplayTrajectory, RespectsLimitsAtEverySpeedFactor) {
  const Demonstration d = smooth_demo(7, 5000, 1000);
  const auto w = reduce_to_waypoints(d, 1e-3);
  const JointLimits l = limits(7, 2.0, 8.0);
  double previous_duration = 1e9;
  for (double speed : {0.5, 1.0, 2.0, 4.0}) {
    const ReplayTrajectory tr(w, l, speed);
    const auto [v, a] = worst_ratios(tr, l);
    EXPECT_LE(v, 1 + 1e-9) << "speed " << speed;
    EXPECT_LE(a, 1 + 1e-9) << "speed " << speed;
    EXPECT_LE(tr.duration_s(), previous_duration + 1e-9);
    previous_duration = tr.duration_s();
  }
  // At 1x (peaks: 0.6 * 2 pi / 5 = 0.75 rad/s, 0.95 rad/s^2 on the last joint) no stretch is
  // needed at these limits; at 4x the speed limit forces one; tight limits force one at 1x.
  const ReplayTrajectory normal(w, l, 1.0);
  EXPECT_EQ(normal.limit_stretch(), 1.0);
  EXPECT_NEAR(normal.duration_s(), 4.999, 1e-9);
  const ReplayTrajectory fast(w, l, 4.0);
  EXPECT_GT(fast.limit_stretch(), 1.0);
  EXPECT_GT(fast.duration_s(), 4.999 / 4);
  const JointLimits tight = limits(7, 0.2, 0.2);
  const ReplayTrajectory slow(w, tight, 1.0);
  EXPECT_GT(slow.limit_stretch(), 1.5);
  const auto [v, a] = worst_ratios(slow, tight);
  EXPECT_LE(v, 1 + 1e-9);
  EXPECT_LE(a, 1 + 1e-9);
  EXPECT_GT(std::max(v, a), 0.99);  // the stretch is no larger than needed
}

// Only the part that breaks a limit is slowed: a quick push then ten seconds of rest replays
// as the push at the limits (rest to rest: 0.5 rad needs 0.775 s at 5 rad/s^2) then the same
// ten seconds, not the whole replay stretched by 3.9 (39.5 s).
TEST(ReplayTrajectory, SlowsOnlyTheSegmentsThatBreakALimit) {
  std::vector<Waypoint> w = {{0, {}}, {0.2, {}}, {10.2, {}}};
  w[1].q_rad[0] = 0.5;
  w[2].q_rad[0] = 0.5;
  const JointLimits l = limits(1, 1.0, 5.0);
  const ReplayTrajectory tr(w, l, 1.0);
  const auto [v, a] = worst_ratios(tr, l);
  EXPECT_LE(v, 1 + 1e-9);
  EXPECT_LE(a, 1 + 1e-9);
  EXPECT_NEAR(tr.waypoint_time_s(1), std::sqrt(6 * 0.5 / 5.0), 1e-6);
  EXPECT_NEAR(tr.waypoint_time_s(2) - tr.waypoint_time_s(1), 10.0,
              1e-6);  // the last pass may leave 1e-9 of stretch
  EXPECT_NEAR(tr.limit_stretch(), tr.duration_s() / 10.2, 1e-12);
  EXPECT_LT(tr.duration_s(), 10.8);
}

TEST(ReplayTrajectory, NeverOvershootsBetweenWaypoints) {
  // A demonstration with a pause: the replay must pause too (no spline ringing).
  std::vector<Waypoint> w = {{0, {}}, {1, {}}, {2, {}}, {3, {}}};
  w[1].q_rad[0] = 1.0;
  w[2].q_rad[0] = 1.0;  // held still from t = 1 to 2
  w[3].q_rad[0] = 0.0;
  const ReplayTrajectory tr(w, limits(1, 10, 100), 1.0);
  for (double t = 0; t <= tr.duration_s(); t += 1e-3) {
    const double q = tr.sample(t).q_rad[0];
    EXPECT_GE(q, -1e-12);
    EXPECT_LE(q, 1.0 + 1e-12);
    if (t > 1.0 && t < 2.0) {
      EXPECT_NEAR(q, 1.0, 1e-12);
    }
  }
}

TEST(ReplayPlan, RefusesToStartFarFromTheFirstPointUnlessAskedToApproach) {
  const Demonstration d = smooth_demo(7, 3000, 1000);
  const auto w = reduce_to_waypoints(d, 1e-3);
  const JointLimits l = limits(7, 2, 8);
  JointArray here = w.front().q_rad;
  here[3] += 0.5;
  ReplayOptions options;
  try {
    plan_replay(here, w, l, options);
    FAIL() << "started 0.5 rad away";
  } catch (const ReplayError& e) {
    EXPECT_NE(std::string(e.what()).find("joint 4 is 0.5 rad"), std::string::npos) << e.what();
  }
  options.approach_first = true;
  const ReplayPlan plan = plan_replay(here, w, l, options);
  ASSERT_EQ(plan.phases.size(), 2u);
  // The approach goes from here to the first waypoint within 10 % of the limits.
  JointLimits slow = l;
  for (int j = 0; j < 7; ++j) {
    slow.velocity_rad_s[j] *= 0.1;
    slow.acceleration_rad_s2[j] *= 0.1;
  }
  const auto [v, a] = worst_ratios(plan.phases[0], slow);
  EXPECT_LE(v, 1 + 1e-9);
  EXPECT_LE(a, 1 + 1e-9);
  EXPECT_NEAR(plan.sample(0).q_rad[3], here[3], 1e-12);
  EXPECT_NEAR(plan.sample(plan.phases[0].duration_s()).q_rad[3], w.front().q_rad[3], 1e-12);
  EXPECT_NEAR(plan.sample(plan.duration_s()).q_rad[3], w.back().q_rad[3], 1e-12);
  // Close enough: no approach phase.
  EXPECT_EQ(plan_replay(w.front().q_rad, w, l, ReplayOptions{}).phases.size(), 1u);
}

TEST(ReplayPlan, NonFinitePositionIsRefused) {
  const auto w = reduce_to_waypoints(smooth_demo(2, 100, 100), 1e-3);
  JointArray here = w.front().q_rad;
  here[1] = std::nan("");
  ReplayOptions options;
  options.approach_first = true;
  EXPECT_THROW(plan_replay(here, w, limits(2, 1, 1), options), ReplayError);
}

}  // namespace
