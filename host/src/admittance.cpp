#include "ltp/host/admittance.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>

namespace ltp::host {
namespace {

[[noreturn]] void reject(const std::string& field, const std::string& reason) {
  throw std::invalid_argument("AdmittanceSettings." + field + ": " + reason);
}

void check_vector(const Eigen::VectorXd& v, const char* field, int joints, bool zero_allowed) {
  if (v.size() != joints) {
    reject(field, "has " + std::to_string(v.size()) + " entries, the model has " +
                      std::to_string(joints) + " actuated joints");
  }
  for (int i = 0; i < joints; ++i) {
    const double x = v[i];
    if (!std::isfinite(x) || x < 0.0 || (!zero_allowed && x == 0.0)) {
      std::ostringstream msg;
      msg << "entry " << i << " = " << x << " must be finite and "
          << (zero_allowed ? ">= 0" : "> 0");
      reject(field, msg.str());
    }
  }
}

void check_scalar(double x, const char* field, double min, bool min_allowed) {
  if (!std::isfinite(x) || x < min || (!min_allowed && x == min)) {
    std::ostringstream msg;
    msg << "= " << x << " must be finite and " << (min_allowed ? ">= " : "> ") << min;
    reject(field, msg.str());
  }
}

}  // namespace

AdmittanceSettings AdmittanceSettings::defaults_for(const Model& model) {
  const int n = model.actuated_joints();
  AdmittanceSettings s;
  s.damping_nms_per_rad = Eigen::VectorXd::Constant(n, 2.0);
  s.velocity_limit_rad_s.resize(n);
  for (int i = 0; i < n; ++i) {
    const double v = model.actuated(i).limits.velocity_max_rad_s;
    s.velocity_limit_rad_s[i] = std::isfinite(v) ? 0.5 * v : 1.0;
  }
  s.acceleration_limit_rad_s2 = Eigen::VectorXd::Constant(n, 5.0);
  s.torque_deadband_nm = Eigen::VectorXd::Zero(n);
  s.grip_damping.max_factor = kDefaultGripDampingMaxFactor;
  return s;
}

void validate(const AdmittanceSettings& s, int joints) {
  if (!std::isfinite(s.inertia_scale) || s.inertia_scale < 0.5) {
    std::ostringstream msg;
    msg << "= " << s.inertia_scale
        << " is below 0.5: the desired inertia alpha M(q) must be at least half the mechanical one "
           "(seed 000's stability rule)";
    reject("inertia_scale", msg.str());
  }
  check_vector(s.damping_nms_per_rad, "damping_nms_per_rad", joints, true);
  check_vector(s.velocity_limit_rad_s, "velocity_limit_rad_s", joints, false);
  check_vector(s.acceleration_limit_rad_s2, "acceleration_limit_rad_s2", joints, false);
  if (s.torque_deadband_nm.size() != 0)
    check_vector(s.torque_deadband_nm, "torque_deadband_nm", joints, true);
  check_scalar(s.wall_width_rad, "wall_width_rad", 0.0, true);
  check_scalar(s.wall_stiffness_nm_per_rad, "wall_stiffness_nm_per_rad", 0.0, true);
  check_scalar(s.ramp_time_s, "ramp_time_s", 0.0, true);
  validate(s.grip_damping);
  if (!s.locked.empty() && static_cast<int>(s.locked.size()) != joints) {
    reject("locked", "has " + std::to_string(s.locked.size()) + " entries, the model has " +
                         std::to_string(joints) + " actuated joints (or leave it empty)");
  }
}

AdmittanceController::AdmittanceController(const Model& model, const AdmittanceSettings& s)
    : n_(model.actuated_joints()) {
  validate(s, n_);
  position_min_.resize(n_);
  position_max_.resize(n_);
  for (int i = 0; i < n_; ++i) {
    position_min_[i] = model.actuated(i).limits.position_min_rad;
    position_max_[i] = model.actuated(i).limits.position_max_rad;
  }
  to_ = to_parameters(s);
  from_ = to_;
  damp_measured_ = s.damp_measured_velocity;
  ramp_time_s_ = s.ramp_time_s;
  ramp_progress_ = 1.0;
  blend(1.0);
  grip_.change_settings(s.grip_damping);
  grip_.reset(n_);
  damping_used_ = damping_;
  q_ref_.setZero(n_);
  qd_ref_.setZero(n_);
  qdd_ref_.setZero(n_);
  tau_constraint_.setZero(n_);
  wall_rate_.setZero(n_);
  tau_driving_.setZero(n_);
  rhs_.setZero(n_);
  inertia_tilde_.setIdentity(n_, n_);
  llt_.compute(inertia_tilde_);
  for (int i = 0; i < n_; ++i) q_ref_[i] = std::clamp(0.0, position_min_[i], position_max_[i]);
}

AdmittanceController::Parameters AdmittanceController::to_parameters(
    const AdmittanceSettings& s) const {
  Parameters p;
  p.alpha = s.inertia_scale;
  p.damping = s.damping_nms_per_rad;
  p.velocity_limit = s.velocity_limit_rad_s;
  p.acceleration_limit = s.acceleration_limit_rad_s2;
  p.deadband =
      s.torque_deadband_nm.size() == 0 ? VectorX(VectorX::Zero(n_)) : VectorX(s.torque_deadband_nm);
  p.wall_width = s.wall_width_rad;
  p.wall_stiffness = s.wall_stiffness_nm_per_rad;
  p.lock.setZero(n_);
  for (std::size_t i = 0; i < s.locked.size(); ++i)
    p.lock[static_cast<int>(i)] = s.locked[i] ? 1.0 : 0.0;
  return p;
}

void AdmittanceController::blend(double progress) {
  if (progress >= 1.0) {
    alpha_ = to_.alpha;
    damping_ = to_.damping;
    velocity_limit_ = to_.velocity_limit;
    acceleration_limit_ = to_.acceleration_limit;
    deadband_ = to_.deadband;
    wall_width_ = to_.wall_width;
    wall_stiffness_ = to_.wall_stiffness;
    lock_ = to_.lock;
    return;
  }
  const double a = 1.0 - progress;
  const double b = progress;
  // A linear blend of two valid settings is valid: alpha stays >= 0.5, limits stay > 0.
  alpha_ = a * from_.alpha + b * to_.alpha;
  damping_ = a * from_.damping + b * to_.damping;
  velocity_limit_ = a * from_.velocity_limit + b * to_.velocity_limit;
  acceleration_limit_ = a * from_.acceleration_limit + b * to_.acceleration_limit;
  deadband_ = a * from_.deadband + b * to_.deadband;
  wall_width_ = a * from_.wall_width + b * to_.wall_width;
  wall_stiffness_ = a * from_.wall_stiffness + b * to_.wall_stiffness;
  lock_ = a * from_.lock + b * to_.lock;
}

void AdmittanceController::reset(const VectorX& q_rad, const VectorX& qd_rad_s) {
  if (q_rad.size() != n_ || qd_rad_s.size() != n_) {
    throw std::invalid_argument("AdmittanceController::reset: q and qd need " + std::to_string(n_) +
                                " entries");
  }
  if (!q_rad.allFinite() || !qd_rad_s.allFinite()) {
    throw std::invalid_argument("AdmittanceController::reset: q and qd must be finite");
  }
  ramp_progress_ = 1.0;
  blend(1.0);
  from_ = to_;
  for (int i = 0; i < n_; ++i) {
    // The measured state may lie a little outside the limits (sensor noise, a joint pushed
    // there while off); the reference starts inside them, moving away from the limit only.
    q_ref_[i] = std::clamp(q_rad[i], position_min_[i], position_max_[i]);
    double v = std::clamp(qd_rad_s[i], -velocity_limit_[i], velocity_limit_[i]);
    if (lock_[i] >= 1.0) v = 0.0;
    if (q_ref_[i] <= position_min_[i]) v = std::max(v, 0.0);
    if (q_ref_[i] >= position_max_[i]) v = std::min(v, 0.0);
    qd_ref_[i] = v;
  }
  qdd_ref_.setZero(n_);
  tau_constraint_.setZero(n_);
  grip_.reset(n_);
  damping_used_ = damping_;
}

void AdmittanceController::change_settings(const AdmittanceSettings& s) {
  validate(s, n_);
  Parameters next = to_parameters(s);
  // Ramp from what is in effect now (which may itself be mid-ramp).
  from_.alpha = alpha_;
  from_.damping = damping_;
  from_.velocity_limit = velocity_limit_;
  from_.acceleration_limit = acceleration_limit_;
  from_.deadband = deadband_;
  from_.wall_width = wall_width_;
  from_.wall_stiffness = wall_stiffness_;
  from_.lock = lock_;
  to_ = std::move(next);
  damp_measured_ = s.damp_measured_velocity;  // not ramped: a switch
  grip_.change_settings(s.grip_damping);
  ramp_time_s_ = s.ramp_time_s;
  ramp_progress_ = 0.0;
  if (ramp_time_s_ <= 0.0) {
    ramp_progress_ = 1.0;
    blend(1.0);
  }
}

bool AdmittanceController::is_locked(int joint) const {
  return lock_[joint] >= 1.0;
}

// Implements seed 000 eq. (5) (docs/equations.md).
void AdmittanceController::step(const MatrixX& inertia, const VectorX& tau_ext_hat_nm, double dt_s,
                                const VectorX* measured_qd_rad_s) {
  if (damp_measured_ && (measured_qd_rad_s == nullptr || measured_qd_rad_s->size() != n_ ||
                         !measured_qd_rad_s->allFinite())) {
    throw std::invalid_argument(
        "AdmittanceController::step: damp_measured_velocity needs the n measured velocities, "
        "finite");
  }
  // Checks first: a bad call changes nothing.
  if (inertia.rows() != n_ || inertia.cols() != n_ || tau_ext_hat_nm.size() != n_) {
    throw std::invalid_argument(
        "AdmittanceController::step: inertia must be n x n and tau_ext_hat n long (n = " +
        std::to_string(n_) + ")");
  }
  if (!std::isfinite(dt_s) || dt_s <= 0.0) {
    throw std::invalid_argument("AdmittanceController::step: dt_s must be finite and > 0");
  }
  if (!inertia.allFinite() || !tau_ext_hat_nm.allFinite()) {
    throw std::invalid_argument(
        "AdmittanceController::step: inertia and tau_ext_hat must be finite");
  }
  if ((inertia.diagonal().array() <= 0.0).any()) {
    throw std::invalid_argument(
        "AdmittanceController::step: the inertia matrix is not positive definite (a diagonal entry "
        "<= 0)");
  }

  // Parameters in effect this cycle (the ramp advances by dt; the blend uses fixed-capacity
  // members, so the scratch state is restored below if the inertia turns out to be bad).
  const double progress =
      ramp_time_s_ > 0.0 ? std::min(1.0, ramp_progress_ + dt_s / ramp_time_s_) : 1.0;
  const double previous_progress = ramp_progress_;
  blend(progress);
  const GripDamping grip_before = grip_;  // fixed capacity: no allocation
  damping_used_ = grip_.update(tau_ext_hat_nm, dt_s) * damping_;

  // Virtual walls: a spring inside wall_width_ of each finite limit, pushing back. wall_gain_
  // keeps each joint's spring rate (0 outside the walls) for the implicit step below.
  for (int i = 0; i < n_; ++i) {
    double tau = 0.0;
    double rate = 0.0;
    if (wall_width_ > 0.0 && wall_stiffness_ > 0.0) {
      const double into_lower = position_min_[i] + wall_width_ - q_ref_[i];
      const double into_upper = q_ref_[i] - (position_max_[i] - wall_width_);
      if (std::isfinite(position_min_[i]) && into_lower > 0.0) {
        tau += wall_stiffness_ * into_lower;
        rate = wall_stiffness_;
      }
      if (std::isfinite(position_max_[i]) && into_upper > 0.0) {
        tau -= wall_stiffness_ * into_upper;
        rate = wall_stiffness_;
      }
    }
    tau_constraint_[i] = tau;
    wall_rate_[i] = rate;
  }

  // Mtilde qdd = tau_ext_hat - Dtilde qd_ref + tau_constraint, stepped implicitly in the damping
  // and the wall springs (backward Euler in velocity): with qd' = qd + dt qdd and the walls'
  // torque at q + dt qd',
  //   (Mtilde + dt Dtilde + dt^2 K_wall) qdd = tau_ext_hat - Dtilde qd_ref + tau_constraint.
  // Why: a wrist joint's inertia is tiny (YuMi joint 7: M_77 about 1e-4 kg m^2), so
  // dt Dtilde / Mtilde is 20 at 1 kHz and 200 at 100 Hz with 2 Nm s/rad of damping. An explicit
  // step is unstable there; the acceleration limit then caught the runaway joint and, scaling
  // qdd as a whole, throttled every other joint's braking too: after the hand let go the arm
  // coasted on at 0.5 rad/s into its position limit (seen in the daemon's VM test and in a
  // 100 Hz ltp-sim run). The implicit step decays a released joint for any dt and any Mtilde.
  // A fully locked joint is held: its row and column replaced by the identity and its
  // right-hand side by 0, so qdd_l = 0 and the free joints see exactly the free sub-block.
  inertia_tilde_.noalias() = alpha_ * inertia;
  inertia_tilde_.diagonal() += dt_s * damping_used_ + (dt_s * dt_s) * wall_rate_;
  // The deadband: an estimate within +-deadband of zero drives nothing, a larger one drives
  // by its excess (continuous, so crossing the band does not jolt the reference).
  for (int i = 0; i < n_; ++i) {
    const double t = tau_ext_hat_nm[i];
    tau_driving_[i] =
        t > deadband_[i] ? t - deadband_[i] : (t < -deadband_[i] ? t + deadband_[i] : 0.0);
  }
  rhs_ = tau_driving_ - damping_used_.cwiseProduct(damp_measured_ ? *measured_qd_rad_s : qd_ref_) +
         tau_constraint_;
  for (int i = 0; i < n_; ++i) {
    if (lock_[i] >= 1.0) {
      inertia_tilde_.row(i).setZero();
      inertia_tilde_.col(i).setZero();
      inertia_tilde_(i, i) = 1.0;
      rhs_[i] = 0.0;
    }
  }
  llt_.compute(inertia_tilde_);
  if (llt_.info() != Eigen::Success) {
    blend(previous_progress);
    grip_ = grip_before;
    damping_used_ = grip_.factor() * damping_;
    throw std::invalid_argument(
        "AdmittanceController::step: the inertia matrix is not positive definite");
  }
  ramp_progress_ = progress;
  qdd_ref_ = rhs_;
  llt_.solveInPlace(qdd_ref_);

  // Acceleration limit: scale the whole qdd_ref so the most limited joint is at its limit.
  double scale = 1.0;
  for (int i = 0; i < n_; ++i) {
    const double a = std::abs(qdd_ref_[i]);
    if (a > acceleration_limit_[i]) scale = std::min(scale, acceleration_limit_[i] / a);
  }
  qdd_ref_ *= scale;

  // Position with the new velocity (semi-implicit Euler), per-joint velocity limits (scaled
  // down while a joint is being locked) and hard stops at the position limits.
  for (int i = 0; i < n_; ++i) {
    if (lock_[i] >= 1.0) {
      qdd_ref_[i] = 0.0;
      qd_ref_[i] = 0.0;
      continue;
    }
    const double limit = velocity_limit_[i] * (1.0 - lock_[i]);
    double v = std::clamp(qd_ref_[i] + qdd_ref_[i] * dt_s, -limit, limit);
    double q = q_ref_[i] + v * dt_s;
    if (q <= position_min_[i]) {
      q = position_min_[i];
      v = std::max(v, 0.0);
    } else if (q >= position_max_[i]) {
      q = position_max_[i];
      v = std::min(v, 0.0);
    }
    qd_ref_[i] = v;
    q_ref_[i] = q;
  }
}

}  // namespace ltp::host
