#include "ltp/host/observer_gains.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <sstream>

#include <Eigen/Eigenvalues>
#include <Eigen/LU>

namespace ltp::host {
namespace {

using Matrix4 = Eigen::Matrix4d;

const Matrix2 kA = (Matrix2() << 0.0, 1.0, 0.0, 0.0).finished();
const Eigen::RowVector2d kC(1.0, 0.0);

Matrix2 process_noise(const KalmanNoise& n) {
  return Vector2(n.process_noise, n.torque_noise).asDiagonal();
}

Matrix2 discrete_transition(double t) {
  return (Matrix2() << 1.0, t, 0.0, 1.0).finished();
}

// Q_d = int_0^T e^{As} Q e^{A^T s} ds for A = [0 1; 0 0], Q = diag(Q_p, Q_tau).
Matrix2 discrete_process_noise(const KalmanNoise& n, double t) {
  const double qp = n.process_noise, qt = n.torque_noise;
  Matrix2 q;
  q << qp * t + qt * t * t * t / 3.0, qt * t * t / 2.0, qt * t * t / 2.0, qt * t;
  return q;
}

void check_tick(double tick_s) {
  if (!std::isfinite(tick_s) || tick_s <= 0.0 || tick_s > 1.0) {
    throw GainDesignError("board tick " + std::to_string(tick_s) + " s must be in (0, 1]");
  }
}

Eigen::Vector2cd error_poles(const Matrix2& closed_loop) {
  return Eigen::EigenSolver<Matrix2>(closed_loop, false).eigenvalues();
}

}  // namespace

void check(const KalmanNoise& noise) {
  auto positive = [](double v, const char* field) {
    if (!std::isfinite(v) || v <= 0.0) {
      std::ostringstream msg;
      msg << "KalmanNoise." << field << " = " << v << " must be finite and > 0";
      throw GainDesignError(msg.str());
    }
  };
  positive(noise.process_noise, "process_noise");
  positive(noise.torque_noise, "torque_noise");
  positive(noise.measurement_noise, "measurement_noise");
}

// Implements seed 000 eq. (17)-(19) (docs/equations.md).
KalmanGains continuous_kalman_gains(const KalmanNoise& noise) {
  check(noise);
  // Filter ARE A P + P A^T - P C^T R^-1 C P + Q = 0 is the control ARE of (A^T, C^T). Its
  // Hamiltonian [A^T, -C^T R^-1 C; -Q, -A] has two stable eigenvalues; with [U1; U2] their
  // eigenvectors, P = U2 U1^-1.
  const double r = noise.measurement_noise;
  Matrix4 h;
  h.topLeftCorner<2, 2>() = kA.transpose();
  h.topRightCorner<2, 2>() = -kC.transpose() * kC / r;
  h.bottomLeftCorner<2, 2>() = -process_noise(noise);
  h.bottomRightCorner<2, 2>() = -kA;
  const Eigen::EigenSolver<Matrix4> eig(h);
  Eigen::Matrix<std::complex<double>, 4, 2> stable;
  int found = 0;
  for (int i = 0; i < 4; ++i) {
    if (eig.eigenvalues()[i].real() < 0.0 && found < 2)
      stable.col(found++) = eig.eigenvectors().col(i);
  }
  if (found != 2)
    throw GainDesignError("continuous Riccati equation: no stable invariant subspace");
  const Eigen::Matrix2cd u1 = stable.topRows<2>();
  const Eigen::Matrix2cd u2 = stable.bottomRows<2>();
  Matrix2 p = (u2 * u1.inverse()).real();
  p = 0.5 * (p + p.transpose());
  KalmanGains g;
  g.covariance = p;
  const Vector2 k = p * kC.transpose() / r;
  g.k1_per_s = k[0];
  g.k2_per_s2 = k[1];
  g.poles_per_s = error_poles(kA - k * kC);
  return g;
}

KalmanGains continuous_kalman_gains_closed_form(const KalmanNoise& noise) {
  check(noise);
  const double r = noise.measurement_noise;
  KalmanGains g;
  g.k2_per_s2 = std::sqrt(noise.torque_noise / r);
  g.k1_per_s = std::sqrt(noise.process_noise / r + 2.0 * g.k2_per_s2);
  // P = R [k1 k2; k2 k1 k2] from the ARE's three scalar equations.
  g.covariance << r * g.k1_per_s, r * g.k2_per_s2, r * g.k2_per_s2, r * g.k1_per_s * g.k2_per_s2;
  const Vector2 k(g.k1_per_s, g.k2_per_s2);
  g.poles_per_s = error_poles(kA - k * kC);
  return g;
}

// Implements seed 000 eq. (17)-(19) (docs/equations.md).
KalmanGains discrete_kalman_gains(const KalmanNoise& noise, double tick_s) {
  check(noise);
  check_tick(tick_s);
  const Matrix2 ad = discrete_transition(tick_s);
  const double rd = noise.measurement_noise / tick_s;
  // Structure-preserving doubling (Chu, Fan, Lin 2005) for X = F^T X (I + G X)^-1 F + H with
  // F = A_d^T, G = C^T R_d^-1 C, H = Q_d: the a-priori covariance of the filter. Quadratic
  // convergence; a few tens of iterations even for poles very close to z = 1.
  Matrix2 f = ad.transpose();
  Matrix2 gm = kC.transpose() * kC / rd;
  Matrix2 x = discrete_process_noise(noise, tick_s);
  bool converged = false;
  for (int it = 0; it < 200 && !converged; ++it) {
    const Matrix2 w = (Matrix2::Identity() + gm * x).inverse();
    const Matrix2 f_next = f * w * f;
    const Matrix2 g_next = gm + f * w * gm * f.transpose();
    const Matrix2 x_next = x + f.transpose() * x * w * f;
    converged = (x_next - x).norm() <= 1e-15 * x_next.norm();
    f = f_next;
    gm = g_next;
    x = x_next;
  }
  if (!converged || !x.allFinite())
    throw GainDesignError("discrete Riccati equation: doubling did not converge");
  x = 0.5 * (x + x.transpose());
  KalmanGains g;
  g.covariance = x;
  const Vector2 kf = x * kC.transpose() / (kC * x * kC.transpose() + rd);
  const Vector2 l = ad * kf;
  g.k1_per_s = l[0] / tick_s;
  g.k2_per_s2 = l[1] / tick_s;
  const Eigen::Vector2cd z = error_poles(ad - l * kC);
  for (int i = 0; i < 2; ++i) g.poles_per_s[i] = std::log(z[i]) / tick_s;
  return g;
}

double continuous_riccati_residual(const KalmanNoise& noise, const Matrix2& p) {
  const Matrix2 q = process_noise(noise);
  const Matrix2 res =
      kA * p + p * kA.transpose() - p * kC.transpose() * kC * p / noise.measurement_noise + q;
  return res.norm() / q.norm();
}

double discrete_riccati_residual(const KalmanNoise& noise, double tick_s, const Matrix2& p) {
  const Matrix2 ad = discrete_transition(tick_s);
  const Matrix2 qd = discrete_process_noise(noise, tick_s);
  const double rd = noise.measurement_noise / tick_s;
  const Vector2 pc = ad * p * kC.transpose();
  const Matrix2 res =
      ad * p * ad.transpose() - pc * pc.transpose() / (kC * p * kC.transpose() + rd) + qd - p;
  return res.norm() / qd.norm();
}

JointObserverDesign design_observer(const Model& model, int index, std::optional<double> tick_s,
                                    std::optional<double> velocity_bandwidth_rad_s) {
  const Joint& joint = model.actuated(index);
  const ObserverDesign& o = joint.actuator.observer;
  JointObserverDesign d;
  d.joint = joint.name;
  d.kind = o.kind;
  d.tick_s = tick_s.value_or(model.board_tick_s);
  d.switch_velocity_rad_s = o.moving_threshold_rad_s;
  d.noise[0] = KalmanNoise{o.process_noise_still, o.torque_noise, o.measurement_noise};
  d.noise[1] = KalmanNoise{o.process_noise_moving, o.torque_noise, o.measurement_noise};
  d.rfob_cutoff_rad_s = o.cutoff_rad_s;
  try {
    if (!(std::isfinite(d.tick_s) && d.tick_s > 0.0))
      throw GainDesignError("board tick must be finite and > 0");
    const double tick_rate_hz = std::round(1.0 / d.tick_s);
    d.velocity_bandwidth_rad_s = velocity_bandwidth_rad_s.value_or(
        model.board.velocity_bandwidth_rad_s.value_or(default_velocity_bandwidth_rad_s(
            static_cast<uint32_t>(std::clamp(tick_rate_hz, 1.0, 4.0e9)))));
    if (!(std::isfinite(d.velocity_bandwidth_rad_s) && d.velocity_bandwidth_rad_s > 0.0)) {
      throw GainDesignError("velocity_bandwidth_rad_s must be finite and > 0");
    }
    if (o.kind == ObserverKind::kKalman && o.torque_noise > 0.0 && o.measurement_noise > 0.0) {
      d.configured_natural_frequency_rad_s = std::pow(o.torque_noise / o.measurement_noise, 0.25);
      const double cap_rad_s = d.velocity_bandwidth_rad_s / kObserverBelowVelocityLoop;
      if (d.configured_natural_frequency_rad_s > cap_rad_s) {
        d.natural_frequency_capped = true;
        const double torque_noise = std::pow(cap_rad_s, 4.0) * o.measurement_noise;
        d.noise[0].torque_noise = torque_noise;
        d.noise[1].torque_noise = torque_noise;
      }
    }
    for (int level = 0; level < 2; ++level) {
      d.continuous[level] = continuous_kalman_gains(d.noise[level]);
      d.discrete[level] = discrete_kalman_gains(d.noise[level], d.tick_s);
    }
  } catch (const GainDesignError& e) {
    throw GainDesignError(model.source + ": joint '" + joint.name + "': " + e.what());
  }
  return d;
}

std::vector<JointObserverDesign> design_observers(const Model& model, std::optional<double> tick_s,
                                                  std::optional<double> velocity_bandwidth_rad_s) {
  std::vector<JointObserverDesign> designs;
  for (int i = 0; i < model.actuated_joints(); ++i)
    designs.push_back(design_observer(model, i, tick_s, velocity_bandwidth_rad_s));
  return designs;
}

joint::JointParameters to_joint_parameters(const JointObserverDesign& design,
                                           const joint::JointParameters& base) {
  const std::string where = "joint '" + design.joint + "': ";
  joint::JointParameters p = base;
  const double rate = 1.0 / design.tick_s;
  const double rounded = std::round(rate);
  if (!(std::abs(rate - rounded) <= 1e-6 * rounded) || rounded < 1.0 || rounded > 4.0e9) {
    throw GainDesignError(where + "tick_rate_hz: the board tick " + std::to_string(design.tick_s) +
                          " s is not a whole number of ticks per second");
  }
  p.tick_rate_hz = static_cast<uint32_t>(rounded);
  p.observer = design.kind;

  // Each value must fit its format (from_double_saturating would silently saturate).
  auto fits = [&](double v, double lo, double hi, const char* field) {
    if (!std::isfinite(v) || v < lo || v > hi) {
      std::ostringstream msg;
      msg << where << field << " = " << v << " does not fit its fixed-point format [" << lo << ", "
          << hi << "]";
      throw GainDesignError(msg.str());
    }
    return v;
  };
  using joint::Q12;
  using joint::Q16;
  using joint::Q20;
  p.kalman_k1_low_speed_per_s = Q12::from_double_saturating(
      fits(design.discrete[0].k1_per_s, 0.0, Q12::max_real(), "kalman_k1_low_speed_per_s"));
  p.kalman_k2_low_speed_per_s2 = Q12::from_double_saturating(
      fits(design.discrete[0].k2_per_s2, 0.0, Q12::max_real(), "kalman_k2_low_speed_per_s2"));
  p.kalman_k1_high_speed_per_s = Q12::from_double_saturating(
      fits(design.discrete[1].k1_per_s, 0.0, Q12::max_real(), "kalman_k1_high_speed_per_s"));
  p.kalman_k2_high_speed_per_s2 = Q12::from_double_saturating(
      fits(design.discrete[1].k2_per_s2, 0.0, Q12::max_real(), "kalman_k2_high_speed_per_s2"));
  p.kalman_switch_velocity_rad_s = Q20::from_double_saturating(
      fits(design.switch_velocity_rad_s, 0.0, Q20::max_real(), "kalman_switch_velocity_rad_s"));
  p.rfob_cutoff_rad_s = Q16::from_double_saturating(
      fits(design.rfob_cutoff_rad_s, 0.0, Q16::max_real(), "rfob_cutoff_rad_s"));
  const joint::ParameterError error = joint::validate(p);
  if (error != joint::ParameterError::kOk) {
    throw GainDesignError(where + "the firmware rejects the parameter block: field " +
                          joint::parameter_error_name(error) +
                          " is out of its range (docs/firmware.md)");
  }
  return p;
}

}  // namespace ltp::host
