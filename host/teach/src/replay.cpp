#include "ltp/teach/replay.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace ltp::teach {
namespace {

double deviation_from_chord(const Sample& a, const Sample& b, const Sample& s, int n) {
  const double span = b.time_s - a.time_s;
  const double u = span > 0 ? (s.time_s - a.time_s) / span : 0;
  double worst = 0;
  for (int j = 0; j < n; ++j) {
    const double on_chord = a.q_rad[j] + u * (b.q_rad[j] - a.q_rad[j]);
    worst = std::max(worst, std::fabs(s.q_rad[j] - on_chord));
  }
  return worst;
}

// Iterative Ramer-Douglas-Peucker over [first, last]: marks the samples to keep.
void mark_kept(const std::vector<Sample>& samples, int n, double tolerance,
               std::vector<char>& keep) {
  std::vector<std::pair<size_t, size_t>> stack{{0, samples.size() - 1}};
  while (!stack.empty()) {
    const auto [first, last] = stack.back();
    stack.pop_back();
    double worst = -1;
    size_t worst_index = first;
    for (size_t k = first + 1; k < last; ++k) {
      const double d = deviation_from_chord(samples[first], samples[last], samples[k], n);
      if (d > worst) {
        worst = d;
        worst_index = k;
      }
    }
    if (worst > tolerance) {
      keep[worst_index] = 1;
      stack.emplace_back(first, worst_index);
      stack.emplace_back(worst_index, last);
    }
  }
}

}  // namespace

std::vector<Waypoint> reduce_to_waypoints(const Demonstration& demo, double tolerance_rad) {
  const auto& samples = demo.samples;
  if (samples.empty()) throw ReplayError("demonstration has no samples");
  if (!(tolerance_rad >= 0)) throw ReplayError("waypoint tolerance must be >= 0 rad");
  for (size_t k = 1; k < samples.size(); ++k) {
    if (!(samples[k].time_s > samples[k - 1].time_s)) {
      throw ReplayError("sample " + std::to_string(k) + ": time does not increase");
    }
  }
  std::vector<char> keep(samples.size(), 0);
  keep.front() = 1;
  keep.back() = 1;
  if (samples.size() > 2) mark_kept(samples, demo.info.joint_count, tolerance_rad, keep);
  std::vector<Waypoint> out;
  for (size_t k = 0; k < samples.size(); ++k) {
    if (keep[k])
      out.push_back(Waypoint{samples[k].time_s - samples.front().time_s, samples[k].q_rad});
  }
  return out;
}

ReplayTrajectory::ReplayTrajectory(const std::vector<Waypoint>& waypoints,
                                   const JointLimits& limits, double speed_factor)
    : joint_count_(limits.joint_count) {
  if (waypoints.empty()) throw ReplayError("no waypoints");
  if (!(speed_factor > 0 && speed_factor <= 10))
    throw ReplayError("speed factor must be in (0, 10]");
  const int n = joint_count_;
  if (n < 1 || n > kMaxJoints) throw ReplayError("joint count out of range");
  for (int j = 0; j < n; ++j) {
    if (!(limits.velocity_rad_s[j] > 0) || !(limits.acceleration_rad_s2[j] > 0)) {
      throw ReplayError("joint " + std::to_string(j + 1) + ": limits must be positive");
    }
  }
  for (size_t k = 1; k < waypoints.size(); ++k) {
    if (!(waypoints[k].time_s > waypoints[k - 1].time_s)) {
      throw ReplayError("waypoint " + std::to_string(k) + ": time does not increase");
    }
  }
  for (const Waypoint& w : waypoints) {
    knots_s_.push_back((w.time_s - waypoints.front().time_s) / speed_factor);
    q_.push_back(w.q_rad);
  }
  const size_t m = knots_s_.size();
  const double nominal_s = knots_s_.back();
  slope_.assign(m, JointArray{});  // zero at both ends: the replay starts and stops at rest

  // Fritsch-Carlson slopes: zero at a local extremum or flat part, else a weighted harmonic
  // mean of the neighbouring secant slopes, which keeps every segment monotone.
  const auto update_slope = [&](size_t k) {  // knot k: depends on the segments k - 1 and k
    if (k == 0 || k + 1 >= m) return;
    const double h0 = knots_s_[k] - knots_s_[k - 1];
    const double h1 = knots_s_[k + 1] - knots_s_[k];
    for (int j = 0; j < n; ++j) {
      slope_[k][j] = 0;
      const double d0 = (q_[k][j] - q_[k - 1][j]) / h0;
      const double d1 = (q_[k + 1][j] - q_[k][j]) / h1;
      if (d0 * d1 <= 0) continue;
      const double w0 = 2 * h1 + h0;
      const double w1 = h1 + 2 * h0;
      slope_[k][j] = (w0 + w1) / (w0 / d0 + w1 / d1);
    }
  };
  const auto compute_slopes = [&] {
    for (size_t k = 1; k + 1 < m; ++k) update_slope(k);
  };
  // How much segment k must be slowed to respect the limits: peak velocity and acceleration
  // relative to the limits, analytically (q(x) = c0 + c1 x + c2 x^2 + c3 x^3 on [0, h]);
  // slowing a cubic down by s divides its velocities by s and accelerations by s^2.
  const auto segment_stretch = [&](size_t k) {
    const double h = knots_s_[k + 1] - knots_s_[k];
    double worst_v = 0, worst_a = 0;
    for (int j = 0; j < n; ++j) {
      const double delta = (q_[k + 1][j] - q_[k][j]) / h;
      const double m0 = slope_[k][j], m1 = slope_[k + 1][j];
      const double c2 = (3 * delta - 2 * m0 - m1) / h;
      const double c3 = (m0 + m1 - 2 * delta) / (h * h);
      auto velocity = [&](double x) { return m0 + 2 * c2 * x + 3 * c3 * x * x; };
      double v_peak = std::max(std::fabs(m0), std::fabs(m1));
      if (c3 != 0) {
        const double x_vertex = -c2 / (3 * c3);
        if (x_vertex > 0 && x_vertex < h) v_peak = std::max(v_peak, std::fabs(velocity(x_vertex)));
      }
      const double a_peak = std::max(std::fabs(2 * c2), std::fabs(2 * c2 + 6 * c3 * h));
      worst_v = std::max(worst_v, v_peak / limits.velocity_rad_s[j]);
      worst_a = std::max(worst_a, a_peak / limits.acceleration_rad_s2[j]);
    }
    return std::max(worst_v, std::sqrt(worst_a));
  };

  // Two candidates, the shorter wins:
  //   - uniform: the whole replay slowed by what its worst segment needs;
  //   - per segment: only the segments that break a limit are slowed, a tenth of what each
  //     needs per pass, until none does (a segment's knot slopes depend on its neighbours'
  //     timing; full steps overshot and cascaded). Then a uniform stretch of what is left.
  // The first is best for a demonstration that is fast throughout, the second for one with a
  // quick moment: a 15 s demonstration with a 1 s push needed a uniform stretch of 9.3 (144 s)
  // and replays per segment in 18 s.
  const auto worst_stretch = [&] {
    compute_slopes();
    double worst = 1.0;
    for (size_t k = 0; k + 1 < m; ++k) worst = std::max(worst, segment_stretch(k));
    return worst;
  };
  const std::vector<double> nominal_knots_s = knots_s_;
  const double uniform_s = nominal_s * worst_stretch();
  // Segment k's stretch depends on the slopes at knots k and k + 1, i.e. on the durations of
  // segments k - 1, k, k + 1: a pass re-checks only the segments next to one it slowed.
  if (m > 1) {
    compute_slopes();
    std::vector<double> duration_s(m - 1);
    for (size_t k = 0; k + 1 < m; ++k) duration_s[k] = knots_s_[k + 1] - knots_s_[k];
    std::vector<size_t> check(m - 1), slowed;
    for (size_t k = 0; k + 1 < m; ++k) check[k] = k;
    std::vector<char> queued(m - 1, 0);
    for (int pass = 0; pass < 1000 && !check.empty(); ++pass) {
      slowed.clear();
      for (const size_t k : check) {
        const double r = segment_stretch(k);
        if (r > 1 + 1e-9) {
          duration_s[k] *= 1 + 0.1 * (r - 1);
          slowed.push_back(k);
        }
      }
      if (slowed.empty()) break;
      for (size_t k = 0; k + 1 < m; ++k) knots_s_[k + 1] = knots_s_[k] + duration_s[k];
      check.clear();
      for (const size_t k : slowed) {
        update_slope(k);
        update_slope(k + 1);
        for (size_t i = (k == 0 ? 0 : k - 1); i <= k + 1 && i + 1 < m; ++i) {
          if (!queued[i]) {
            queued[i] = 1;
            check.push_back(i);
          }
        }
      }
      for (const size_t k : check) queued[k] = 0;
    }
  }
  double rest = worst_stretch();
  if (knots_s_.back() * rest > uniform_s) {
    knots_s_ = nominal_knots_s;
    rest = worst_stretch();
  }
  if (rest > 1) {
    for (double& t : knots_s_) t *= rest;
    for (auto& v : slope_) {
      for (int j = 0; j < n; ++j) v[j] /= rest;
    }
  }
  stretch_ = nominal_s > 0 ? knots_s_.back() / nominal_s : 1.0;
}

TrajectoryPoint ReplayTrajectory::sample(double t_s) const {
  TrajectoryPoint p;
  if (knots_s_.size() == 1 || t_s <= 0) {
    p.q_rad = q_.front();
    return p;
  }
  if (t_s >= knots_s_.back()) {
    p.q_rad = q_.back();
    return p;
  }
  const size_t k = static_cast<size_t>(std::upper_bound(knots_s_.begin(), knots_s_.end(), t_s) -
                                       knots_s_.begin()) -
                   1;
  const double h = knots_s_[k + 1] - knots_s_[k];
  const double x = t_s - knots_s_[k];
  for (int j = 0; j < joint_count_; ++j) {
    const double delta = (q_[k + 1][j] - q_[k][j]) / h;
    const double m0 = slope_[k][j], m1 = slope_[k + 1][j];
    const double c2 = (3 * delta - 2 * m0 - m1) / h;
    const double c3 = (m0 + m1 - 2 * delta) / (h * h);
    p.q_rad[j] = q_[k][j] + x * (m0 + x * (c2 + x * c3));
    p.qd_rad_s[j] = m0 + x * (2 * c2 + 3 * c3 * x);
    p.qdd_rad_s2[j] = 2 * c2 + 6 * c3 * x;
  }
  return p;
}

double ReplayPlan::duration_s() const {
  double total = 0;
  for (const auto& phase : phases) total += phase.duration_s();
  return total;
}

TrajectoryPoint ReplayPlan::sample(double t_s) const {
  for (size_t i = 0; i + 1 < phases.size(); ++i) {
    if (t_s < phases[i].duration_s()) return phases[i].sample(t_s);
    t_s -= phases[i].duration_s();
  }
  return phases.back().sample(t_s);
}

ReplayPlan plan_replay(const JointArray& current_q_rad, const std::vector<Waypoint>& waypoints,
                       const JointLimits& limits, const ReplayOptions& options) {
  if (waypoints.empty()) throw ReplayError("no waypoints");
  const int n = limits.joint_count;
  int far_joint = 0;
  double far_distance = 0;
  for (int j = 0; j < n; ++j) {
    const double d = std::fabs(current_q_rad[j] - waypoints.front().q_rad[j]);
    if (!(d <= far_distance)) {  // also catches a NaN position
      far_distance = d;
      far_joint = j;
    }
  }
  ReplayPlan plan;
  if (!(far_distance <= options.start_tolerance_rad)) {
    if (!options.approach_first) {
      std::ostringstream msg;
      msg << "replay refused: joint " << far_joint + 1 << " is " << far_distance
          << " rad from the first waypoint (tolerance " << options.start_tolerance_rad
          << " rad); ask for an approach to move there slowly first";
      throw ReplayError(msg.str());
    }
    if (!(options.approach_speed_fraction > 0 && options.approach_speed_fraction <= 1)) {
      throw ReplayError("approach speed fraction must be in (0, 1]");
    }
    if (!std::isfinite(far_distance)) throw ReplayError("current position is not finite");
    JointLimits slow = limits;
    for (int j = 0; j < n; ++j) {
      slow.velocity_rad_s[j] *= options.approach_speed_fraction;
      slow.acceleration_rad_s2[j] *= options.approach_speed_fraction;
    }
    // Two points at rest: the constructor stretches the nominal 0.1 s to the slow limits.
    plan.phases.emplace_back(
        std::vector<Waypoint>{{0, current_q_rad}, {0.1, waypoints.front().q_rad}}, slow, 1.0);
  }
  plan.phases.emplace_back(waypoints, limits, options.speed_factor);
  return plan;
}

}  // namespace ltp::teach
