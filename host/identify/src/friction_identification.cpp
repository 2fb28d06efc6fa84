#include "ltp/identify/friction_identification.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include <Eigen/Dense>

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

double mean(const std::vector<double>& v) {
  double s = 0.0;
  for (double x : v) s += x;
  return v.empty() ? 0.0 : s / static_cast<double>(v.size());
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

std::vector<FrictionPoint> friction_points(const JointPlan& plan,
                                           const std::vector<Sample>& samples,
                                           const ExperimentSettings& settings,
                                           int* stick_slip_moves) {
  std::vector<FrictionPoint> points;
  int stuck = 0;
  for (const Move& m : plan.moves) {
    const double length = m.steady_end_s - m.steady_start_s;
    if (!m.measured || !(length > 0.0)) continue;
    const double from = m.steady_start_s + settings.settle_fraction * length;
    std::vector<double> torque, velocity;
    int window = 0;
    for (const Sample& s : samples) {
      if (s.time_s < from || s.time_s > m.steady_end_s) continue;
      ++window;
      if (!std::isfinite(s.friction_nm) || !std::isfinite(s.velocity_rad_s)) continue;
      if (std::abs(s.velocity_rad_s - m.velocity_rad_s) >
          settings.velocity_tolerance * std::abs(m.velocity_rad_s))
        continue;
      torque.push_back(s.friction_nm);
      velocity.push_back(s.velocity_rad_s);
    }
    if (window >= 5 &&
        static_cast<double>(torque.size()) < settings.min_sliding_fraction * window) {
      ++stuck;
      continue;
    }
    if (torque.size() < 5) continue;
    FrictionPoint p;
    p.velocity_rad_s = m.velocity_rad_s;
    p.measured_velocity_rad_s = mean(velocity);
    p.friction_nm = mean(torque);
    double var = 0.0;
    for (double x : torque) var += (x - p.friction_nm) * (x - p.friction_nm);
    p.spread_nm = std::sqrt(var / static_cast<double>(torque.size()));
    p.samples = static_cast<int>(torque.size());
    points.push_back(p);
  }
  if (stick_slip_moves) *stick_slip_moves = stuck;
  return points;
}

Breakaway breakaway_from_rest(const JointPlan& plan, const std::vector<Sample>& samples) {
  // Per direction, the slowest speed at which the joint broke away, and the moves at it.
  struct Candidate {
    double speed = 1e300;
    double peak_sum = 0.0;
    int moves = 0;
  } best[2];  // [positive, negative]
  for (const Move& m : plan.moves) {
    if (!m.measured) continue;
    const double sign = m.velocity_rad_s > 0.0 ? 1.0 : -1.0;
    double peak = 0.0;
    bool slipped = false;
    for (const Sample& s : samples) {
      if (s.time_s < m.start_time_s || s.time_s > m.steady_end_s) continue;
      peak = std::max(peak, sign * s.friction_nm);
      slipped = slipped || sign * s.velocity_rad_s > 0.5 * std::abs(m.velocity_rad_s);
    }
    if (!slipped) continue;  // it never broke away: its peak is not the static friction
    Candidate& c = best[sign > 0 ? 0 : 1];
    const double speed = std::abs(m.velocity_rad_s);
    if (speed < c.speed * (1.0 - 1e-9)) c = Candidate{speed, 0.0, 0};
    if (speed <= c.speed * (1.0 + 1e-9)) {
      c.peak_sum += peak;
      ++c.moves;
    }
  }
  Breakaway b;
  b.positive_moves = best[0].moves;
  b.negative_moves = best[1].moves;
  if (b.positive_moves) b.positive_nm = best[0].peak_sum / b.positive_moves;
  if (b.negative_moves) b.negative_nm = best[1].peak_sum / b.negative_moves;
  if (b.positive_moves) b.positive_speed_rad_s = best[0].speed;
  if (b.negative_moves) b.negative_speed_rad_s = best[1].speed;
  return b;
}

StribeckFit fit_stribeck(const std::vector<FrictionPoint>& points) {
  if (points.size() < 4)
    fail("Stribeck fit: " + std::to_string(points.size()) + " points, at least 4 needed");
  double vmin = 1e300, vmax = 0.0;
  for (const FrictionPoint& p : points) {
    vmin = std::min(vmin, std::abs(p.velocity_rad_s));
    vmax = std::max(vmax, std::abs(p.velocity_rad_s));
  }
  const int n = static_cast<int>(points.size());
  StribeckFit best;
  best.residual_rms_nm = 1e300;
  // vs from half the slowest speed to the fastest, 400 steps on a log grid: below the slowest
  // point the excess is unconstrained (a tiny vs with a huge excess fits the same points).
  const double lo = 0.5 * vmin, hi = vmax;
  for (int k = 0; k <= 400; ++k) {
    const double vs = lo * std::pow(hi / lo, k / 400.0);
    for (int with_excess = 1; with_excess >= 0; --with_excess) {
      const int cols = with_excess ? 3 : 2;
      Eigen::MatrixXd a(n, cols);
      Eigen::VectorXd b(n);
      for (int i = 0; i < n; ++i) {
        const double v = std::abs(points[static_cast<std::size_t>(i)].velocity_rad_s);
        a(i, 0) = 1.0;
        a(i, 1) = v;
        if (with_excess) a(i, 2) = std::exp(-(v / vs) * (v / vs));
        b(i) = std::abs(points[static_cast<std::size_t>(i)].friction_nm);
      }
      const Eigen::VectorXd x = a.colPivHouseholderQr().solve(b);
      if (with_excess && x(2) < 0.0) continue;  // no negative Stribeck excess: try without
      const double residual = std::sqrt((a * x - b).squaredNorm() / n);
      if (residual < best.residual_rms_nm) {
        best.coulomb_nm = x(0);
        best.viscous_nms_rad = x(1);
        best.breakaway_nm = x(0) + (with_excess ? x(2) : 0.0);
        best.stribeck_velocity_rad_s = vs;
        best.residual_rms_nm = residual;
      }
      break;  // with a non-negative excess, the 2-column fit cannot be better
    }
  }
  best.points = n;
  return best;
}

// Implements seed 001 2.3 (docs/equations.md).
CoulombViscousFit fit_coulomb_viscous(const std::vector<FrictionPoint>& points,
                                      double min_speed_rad_s) {
  std::vector<const FrictionPoint*> used;
  for (const FrictionPoint& p : points) {
    if (std::abs(p.velocity_rad_s) >= min_speed_rad_s) used.push_back(&p);
  }
  if (used.size() < 2)
    fail("Coulomb-viscous fit: fewer than 2 points above " + std::to_string(min_speed_rad_s) +
         " rad/s");
  const int n = static_cast<int>(used.size());
  Eigen::MatrixXd a(n, 2);
  Eigen::VectorXd b(n);
  for (int i = 0; i < n; ++i) {
    a(i, 0) = 1.0;
    a(i, 1) = std::abs(used[static_cast<std::size_t>(i)]->velocity_rad_s);
    b(i) = std::abs(used[static_cast<std::size_t>(i)]->friction_nm);
  }
  const Eigen::VectorXd x = a.colPivHouseholderQr().solve(b);
  CoulombViscousFit f;
  f.coulomb_nm = x(0);
  f.viscous_nms_rad = x(1);
  f.residual_rms_nm = std::sqrt((a * x - b).squaredNorm() / n);
  f.points = n;
  return f;
}

// Implements seed 000 II-B (docs/equations.md).
JointFrictionFit fit_joint(const std::vector<FrictionPoint>& points) {
  std::vector<FrictionPoint> positive, negative;
  for (const FrictionPoint& p : points) (p.velocity_rad_s > 0.0 ? positive : negative).push_back(p);
  JointFrictionFit f;
  auto fit_direction = [](const std::vector<FrictionPoint>& pts, const char* name) {
    DirectionFits d;
    try {
      d.stribeck = fit_stribeck(pts);
      // Seed 001's model on the points above the Stribeck zone, or on all of them when the
      // fit put the zone above all but one.
      try {
        d.coulomb_viscous = fit_coulomb_viscous(pts, 3.0 * d.stribeck.stribeck_velocity_rad_s);
      } catch (const IdentificationError&) {
        d.coulomb_viscous = fit_coulomb_viscous(pts, 0.0);
      }
    } catch (const IdentificationError& e) {
      fail(std::string(name) + " direction: " + e.what());
    }
    return d;
  };
  f.positive = fit_direction(positive, "positive");
  f.negative = fit_direction(negative, "negative");
  f.coulomb_max_nm = f.positive.stribeck.coulomb_nm;
  f.coulomb_min_nm = -f.negative.stribeck.coulomb_nm;
  f.viscous_nms_rad =
      0.5 * (f.positive.stribeck.viscous_nms_rad + f.negative.stribeck.viscous_nms_rad);
  f.coulomb_nm = 0.5 * (f.positive.stribeck.coulomb_nm + f.negative.stribeck.coulomb_nm);
  f.breakaway_nm = 0.5 * (f.positive.stribeck.breakaway_nm + f.negative.stribeck.breakaway_nm);
  f.stribeck_velocity_rad_s = std::sqrt(f.positive.stribeck.stribeck_velocity_rad_s *
                                        f.negative.stribeck.stribeck_velocity_rad_s);
  return f;
}

double stribeck_torque_nm(const JointFrictionFit& fit, double velocity_rad_s) {
  const StribeckFit& s = velocity_rad_s >= 0.0 ? fit.positive.stribeck : fit.negative.stribeck;
  const double v = std::abs(velocity_rad_s);
  const double x = v / s.stribeck_velocity_rad_s;
  const double magnitude =
      s.coulomb_nm + (s.breakaway_nm - s.coulomb_nm) * std::exp(-x * x) + s.viscous_nms_rad * v;
  return std::copysign(magnitude, velocity_rad_s);
}

// Implements seed 000 II-B (docs/equations.md).
UncertaintyLevels uncertainty_levels(const JointPlan& plan, const std::vector<Sample>& samples,
                                     const JointFrictionFit& fit,
                                     const ExperimentSettings& settings,
                                     double switch_velocity_rad_s, double sample_period_s) {
  if (!finite_positive(sample_period_s)) fail("uncertainty levels: the sample period must be > 0");
  std::vector<std::vector<double>> runs[2];  // [still, moving] residual series, one per move
  for (const Move& m : plan.moves) {
    const double length = m.steady_end_s - m.steady_start_s;
    if (!m.measured || !(length > 0.0)) continue;
    const double from = m.steady_start_s + settings.settle_fraction * length;
    std::vector<double> r;
    for (const Sample& s : samples) {
      if (s.time_s >= from && s.time_s <= m.steady_end_s) {
        r.push_back(s.friction_nm - stribeck_torque_nm(fit, m.velocity_rad_s));
      }
    }
    if (r.size() >= 5)
      runs[std::abs(m.velocity_rad_s) < switch_velocity_rad_s ? 0 : 1].push_back(std::move(r));
  }
  UncertaintyLevels out;
  for (int level = 0; level < 2; ++level) {
    UncertaintyLevel& u = level == 0 ? out.still : out.moving;
    double sum2 = 0.0;
    int count = 0;
    for (const auto& r : runs[level]) {
      for (double x : r) sum2 += x * x;
      count += static_cast<int>(r.size());
    }
    if (count == 0) continue;
    const double var = sum2 / count;
    u.sigma_nm = std::sqrt(var);
    u.samples = count;
    // Autocorrelation (about 0, the fit's value being the mean) pooled over the moves, up to
    // the lag where it falls below 1/e.
    int lag = 1;
    for (; lag < 5000; ++lag) {
      double c = 0.0;
      int pairs = 0;
      for (const auto& r : runs[level]) {
        for (std::size_t i = static_cast<std::size_t>(lag); i < r.size(); ++i) {
          c += r[i] * r[i - static_cast<std::size_t>(lag)];
          ++pairs;
        }
      }
      if (pairs == 0 || var <= 0.0 || c / pairs < var / std::exp(1.0)) break;
    }
    u.correlation_time_s = lag * sample_period_s;
    u.process_noise_nm2_s = 2.0 * var * u.correlation_time_s;
  }
  return out;
}

}  // namespace ltp::identify
