#include "ltp/identify/friction_plan.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <sstream>

namespace ltp::identify {
namespace {

[[noreturn]] void fail(const std::string& what) {
  throw IdentificationError(what);
}

bool finite_positive(double v) {
  return std::isfinite(v) && v > 0.0;
}

// A move that starts at rest at `from`, ramps at `accel` to `velocity`, holds it, and ramps
// down to rest; `distance` is the whole travel (signed like velocity).
Move make_move(double from, double velocity, double accel, double steady_s, double start_time) {
  Move m;
  m.velocity_rad_s = velocity;
  m.start_rad = from;
  m.ramp_s = std::abs(velocity) / accel;
  m.start_time_s = start_time;
  m.steady_start_s = start_time + m.ramp_s;
  m.steady_end_s = m.steady_start_s + steady_s;
  const double ramp_distance = 0.5 * velocity * m.ramp_s;
  m.end_rad = from + 2.0 * ramp_distance + velocity * steady_s;
  return m;
}

double move_end_time(const Move& m) {
  return m.steady_end_s + m.ramp_s;
}

PlanPoint sample_move(const Move& m, double t) {
  const double a = m.ramp_s > 0.0 ? m.velocity_rad_s / m.ramp_s : 0.0;  // signed acceleration
  if (t <= m.start_time_s) return {m.start_rad, 0.0};
  if (t < m.steady_start_s) {
    const double u = t - m.start_time_s;
    return {m.start_rad + 0.5 * a * u * u, a * u};
  }
  const double ramp_distance = 0.5 * m.velocity_rad_s * m.ramp_s;
  if (t < m.steady_end_s) {
    return {m.start_rad + ramp_distance + m.velocity_rad_s * (t - m.steady_start_s),
            m.velocity_rad_s};
  }
  const double end_t = move_end_time(m);
  if (t < end_t) {
    const double u = end_t - t;  // time left to rest
    return {m.end_rad - 0.5 * a * u * u, a * u};
  }
  return {m.end_rad, 0.0};
}

}  // namespace

// Implements seed 000 II-B (docs/equations.md).
JointPlan plan_joint(int joint, double start_rad, double velocity_limit_rad_s,
                     double acceleration_limit_rad_s2, const ExperimentSettings& s) {
  const std::string where = "joint " + std::to_string(joint + 1) + ": ";
  if (!(std::isfinite(start_rad) && std::isfinite(s.range_min_rad) &&
        std::isfinite(s.range_max_rad) && s.range_min_rad < s.range_max_rad)) {
    fail(where + "the identification range must be two finite positions, min < max");
  }
  if (start_rad < s.range_min_rad || start_rad > s.range_max_rad) {
    std::ostringstream m;
    m << where << "the joint is at " << start_rad << " rad, outside the range [" << s.range_min_rad
      << ", " << s.range_max_rad << "] rad it may move in";
    fail(m.str());
  }
  if (!finite_positive(s.min_speed_rad_s) || !finite_positive(s.max_speed_rad_s) ||
      s.max_speed_rad_s < s.min_speed_rad_s) {
    fail(where + "speeds: min_speed_rad_s and max_speed_rad_s must be > 0 with min <= max");
  }
  if (s.speeds < 2) fail(where + "speeds: at least 2");
  if (!finite_positive(velocity_limit_rad_s) || !finite_positive(acceleration_limit_rad_s2)) {
    fail(where + "the joint's velocity and acceleration limits must be > 0");
  }
  if (!finite_positive(s.acceleration_rad_s2) || !finite_positive(s.steady_duration_s) ||
      !(s.pause_s >= 0.0) || !(s.settle_fraction >= 0.0 && s.settle_fraction < 1.0)) {
    fail(where +
         "acceleration_rad_s2, steady_duration_s must be > 0, pause_s >= 0, settle_fraction in [0, "
         "1)");
  }
  const double top = std::min(s.max_speed_rad_s, s.max_speed_fraction * velocity_limit_rad_s);
  const double bottom = std::min(s.min_speed_rad_s, top);
  const double accel = std::min(s.acceleration_rad_s2, acceleration_limit_rad_s2);
  JointPlan plan;
  plan.joint = joint;
  plan.start_rad = start_rad;
  // Each speed: from the start to the upper end of the range's usable part and back again,
  // then the same below the start (so that both directions are measured over the same range
  // and the joint ends where it began).
  double t = 0.0;
  double q = start_rad;
  auto add = [&](double velocity) {
    const double v = std::abs(velocity);
    const double ramp_s = v / accel;
    const double ramp_distance = v * ramp_s;  // both ramps together
    const double room = velocity > 0.0 ? s.range_max_rad - q : q - s.range_min_rad;
    const double steady_s = std::min(s.steady_duration_s, (room - ramp_distance) / v);
    if (!(steady_s >= s.min_steady_duration_s)) return false;
    const Move m = make_move(q, velocity, accel, steady_s, t);
    plan.moves.push_back(m);
    t = move_end_time(m) + s.pause_s;
    q = m.end_rad;
    return true;
  };
  for (int k = 0; k < s.speeds; ++k) {
    const double v =
        bottom * std::pow(top / bottom, static_cast<double>(k) / static_cast<double>(s.speeds - 1));
    // Up and back, then down and back: each direction from both halves of the range.
    const double up_room = s.range_max_rad - q, down_room = q - s.range_min_rad;
    if (up_room >= down_room) {
      if (add(v)) add(-v);
    } else {
      if (add(-v)) add(v);
    }
  }
  if (plan.moves.empty()) {
    std::ostringstream m;
    m << where << "the range [" << s.range_min_rad << ", " << s.range_max_rad
      << "] rad is too short for a " << s.min_steady_duration_s << " s move at " << bottom
      << " rad/s";
    fail(m.str());
  }
  // Back to the start, slowly (the last move may have ended elsewhere).
  if (std::abs(q - start_rad) > 1e-9) {
    const double v =
        std::copysign(std::max(bottom, std::min(top, 0.1 * velocity_limit_rad_s)), start_rad - q);
    const double ramp_s = std::abs(v) / accel;
    double steady_s = (std::abs(start_rad - q) - std::abs(v) * ramp_s) / std::abs(v);
    double speed = v;
    if (steady_s < 0.0) {  // too close for that speed: a slower one with no steady part
      speed = std::copysign(std::sqrt(std::abs(start_rad - q) * accel), v);
      steady_s = 0.0;
    }
    Move back = make_move(q, speed, accel, steady_s, t);
    back.end_rad = start_rad;  // exact, whatever the rounding
    plan.moves.push_back(back);
    t = move_end_time(back) + s.pause_s;
    plan.moves.back().measured = false;
  }
  plan.duration_s = t;
  // Waypoints every 20 ms (the replay's PCHIP through them follows the ramps within a few
  // microradians at these accelerations), and at every move's corners.
  for (double w = 0.0; w <= t + 1e-12; w += 0.02) {
    plan.waypoint_times_s.push_back(w);
    plan.waypoint_positions_rad.push_back(sample_plan(plan, w).q_rad);
  }
  return plan;
}

PlanPoint sample_plan(const JointPlan& plan, double t_s) {
  if (plan.moves.empty()) return {plan.start_rad, 0.0};
  if (t_s <= plan.moves.front().start_time_s) return {plan.start_rad, 0.0};
  for (std::size_t k = 0; k < plan.moves.size(); ++k) {
    const Move& m = plan.moves[k];
    const double next_start = k + 1 < plan.moves.size() ? plan.moves[k + 1].start_time_s : 1e300;
    if (t_s < next_start) return sample_move(m, t_s);
  }
  return {plan.moves.back().end_rad, 0.0};
}

std::string PlanRequest::to_line() const {
  char b[640];
  std::snprintf(b, sizeof b,
                "plan joint %d start_rad %.17g velocity_limit_rad_s %.17g "
                "acceleration_limit_rad_s2 %.17g min_speed_rad_s %.17g max_speed_rad_s %.17g "
                "max_speed_fraction %.17g speeds %d range_min_rad %.17g range_max_rad %.17g",
                joint + 1, start_rad, velocity_limit_rad_s, acceleration_limit_rad_s2,
                settings.min_speed_rad_s, settings.max_speed_rad_s, settings.max_speed_fraction,
                settings.speeds, settings.range_min_rad, settings.range_max_rad);
  return b;
}

PlanRequest PlanRequest::from_line(const std::string& line) {
  std::istringstream in(line);
  std::string word;
  if (!(in >> word) || word != "plan") fail("not a plan line: '" + line + "'");
  std::map<std::string, double> values;
  std::string key, value;
  while (in >> key) {
    if (!(in >> value)) fail("plan line: '" + key + "' has no value");
    char* end = nullptr;
    const double v = std::strtod(value.c_str(), &end);
    if (end == value.c_str() || *end != '\0' || !std::isfinite(v))
      fail("plan line: " + key + " '" + value + "' is not a finite number");
    values[key] = v;
  }
  auto take = [&](const char* k) {
    const auto it = values.find(k);
    if (it == values.end()) fail(std::string("plan line: no ") + k);
    return it->second;
  };
  PlanRequest r;
  const double joint = take("joint");
  if (joint != static_cast<int>(joint) || joint < 1) fail("plan line: joint must be 1 or more");
  r.joint = static_cast<int>(joint) - 1;
  r.start_rad = take("start_rad");
  r.velocity_limit_rad_s = take("velocity_limit_rad_s");
  r.acceleration_limit_rad_s2 = take("acceleration_limit_rad_s2");
  r.settings.min_speed_rad_s = take("min_speed_rad_s");
  r.settings.max_speed_rad_s = take("max_speed_rad_s");
  r.settings.max_speed_fraction = take("max_speed_fraction");
  const double speeds = take("speeds");
  if (speeds != static_cast<int>(speeds)) fail("plan line: speeds must be a whole number");
  r.settings.speeds = static_cast<int>(speeds);
  r.settings.range_min_rad = take("range_min_rad");
  r.settings.range_max_rad = take("range_max_rad");
  return r;
}

}  // namespace ltp::identify
