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

double mean(const std::vector<double>& v) {
  double s = 0.0;
  for (double x : v) s += x;
  return v.empty() ? 0.0 : s / static_cast<double>(v.size());
}

}  // namespace

Sample friction_sample(const JointPlan& plan, const host::FrictionModel* board_model,
                       double plan_time_s, double velocity_rad_s, double tau_ext_nm) {
  Sample s;
  s.time_s = plan_time_s;
  s.velocity_rad_s = velocity_rad_s;
  if (!board_model) {
    s.friction_nm = -tau_ext_nm;
    return s;
  }
  constexpr double kSlowestModelled_rad_s = 1e-3;
  double v_model = velocity_rad_s;
  if (std::abs(v_model) < kSlowestModelled_rad_s) {
    const double reference = sample_plan(plan, plan_time_s).qd_rad_s;
    v_model = reference == 0.0 ? 0.0 : std::copysign(kSlowestModelled_rad_s, reference);
  }
  const double model_nm = v_model == 0.0 ? 0.0 : board_model->steady_torque_nm(v_model);
  s.friction_nm = model_nm - tau_ext_nm;
  return s;
}

DesignedBlockSampler::DesignedBlockSampler(const JointPlan& plan,
                                           const host::ActuatorConfig& actuator)
    : plan_(plan), model_(actuator.friction) {
  const auto& m = model_;
  if (!m.presliding || !actuator.encoder_counts_per_rev || *actuator.encoder_counts_per_rev <= 0 ||
      (m.kind != host::FrictionModel::Kind::two_sigmoid &&
       m.kind != host::FrictionModel::Kind::coulomb_viscous))
    return;
  constexpr double kTwoPi = 6.283185307179586;
  counts_per_rad_ = static_cast<double>(*actuator.encoder_counts_per_rev) / kTwoPi;
  half_band_nm_ = m.sliding_half_band_nm();
  excess_nm_ = m.presliding->breakaway_nm - half_band_nm_;
  fade_end_rad_s_ = 2.0 * m.presliding->stribeck_velocity_rad_s;
  centre_nm_ = m.kind == host::FrictionModel::Kind::two_sigmoid
                   ? 0.5 * (m.coulomb_max_nm + m.coulomb_min_nm)
                   : 0.0;
  const double reach = half_band_nm_ + excess_nm_;
  if (reach > 0.0)
    fraction_per_count_ = std::min(1.0, m.presliding->stiffness_nm_rad / counts_per_rad_ / reach);
  bristle_nm_ = centre_nm_;
}

Sample DesignedBlockSampler::sample(double plan_time_s, double position_rad, double velocity_rad_s,
                                    double tau_ext_nm) {
  if (!follows_bristle())
    return friction_sample(plan_, &model_, plan_time_s, velocity_rad_s, tau_ext_nm);
  const double counts = std::round(position_rad * counts_per_rad_);
  if (!started_) {
    started_ = true;
    last_counts_ = counts;
  }
  const double step = counts - last_counts_;
  last_counts_ = counts;
  if (step != 0.0) {
    const double speed = std::abs(velocity_rad_s);
    const double excess =
        speed >= fade_end_rad_s_ ? 0.0 : excess_nm_ * (1.0 - speed / fade_end_rad_s_);
    const double target = centre_nm_ + std::copysign(half_band_nm_ + excess, step);
    const double moved = 1.0 - std::pow(1.0 - fraction_per_count_, std::abs(step));
    bristle_nm_ += moved * (target - bristle_nm_);
  }
  Sample s;
  s.time_s = plan_time_s;
  s.velocity_rad_s = velocity_rad_s;
  s.friction_nm = bristle_nm_ + model_.viscous_nm_s_rad * velocity_rad_s - tau_ext_nm;
  return s;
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
