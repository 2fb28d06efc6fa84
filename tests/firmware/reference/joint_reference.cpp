#include "joint_reference.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace ltp::joint::reference {

namespace {

template <int F>
double d(fx::Q<F> v) {
  return v.to_double();
}

double sigmoid(double x) {
  return 1.0 / (1.0 + std::exp(-x));
}

bool needs_host(Mode m) {
  return m != Mode::kOff && m != Mode::kSafeStop;
}
bool has_pd(Mode m) {
  return m == Mode::kActiveLeadThrough || m == Mode::kPositionHold || m == Mode::kTrajectoryReplay;
}
bool has_dither(Mode m) {
  return m == Mode::kPassiveLeadThrough || m == Mode::kActiveLeadThrough;
}

}  // namespace

Command to_reference(const HostCommand& c) {
  return {d(c.position_ref_rad), d(c.velocity_ref_rad_s),   d(c.gravity_torque_nm),
          d(c.inertia_kgm2),     d(c.coupled_momentum_nms), d(c.model_torque_nm)};
}

Friction friction(const JointParameters& p, double v) {
  switch (p.friction_model) {
    case FrictionModel::kTwoSigmoid: {
      const double lo = d(p.sigmoid_coulomb_min_nm), hi = d(p.sigmoid_coulomb_max_nm);
      const double a = d(p.sigmoid_slope_s_rad), b = d(p.sigmoid_width_rad_s),
                   c = d(p.sigmoid_viscous_nms_rad);
      const double upper = lo + (hi - lo) * sigmoid(a * (v + b)) + c * v;
      const double lower = lo + (hi - lo) * sigmoid(a * (v - b)) + c * v;
      return {(upper + lower) / 2, (upper - lower) / 2};
    }
    case FrictionModel::kCoulombViscous: {
      const double tc = d(p.coulomb_nm), zone = d(p.coulomb_linear_zone_rad_s);
      return {std::clamp(tc * v / zone, -tc, tc) + d(p.viscous_nms_rad) * v, 0.0};
    }
    case FrictionModel::kNone:
      break;
  }
  return {0.0, 0.0};
}

JointReference::JointReference(const JointParameters& p)
    : p_(p), f_(p.tick_rate_hz), rad_per_count_(2 * std::numbers::pi / p.encoder_counts_per_rev) {}

void JointReference::accept_host_command(const Command& c, uint32_t arrival_tick) {
  // In safe stop a new gravity term is taken only from a reference within 0.05 rad of the
  // position the joint measures (joint_module.hpp: kSafeStopGravityAgreementRad); otherwise the
  // last one that agreed stays.
  const double held_gravity = command_.gravity_torque_nm;
  command_ = c;
  if (mode_ == Mode::kSafeStop && std::abs(c.position_ref_rad - position_) > 0.05) {
    command_.gravity_torque_nm = held_gravity;
  }
  have_command_ = true;
  command_tick_ = arrival_tick;
}

bool JointReference::host_fresh() const {
  if (!have_command_) return false;
  if (!started_) return true;
  const double age_s = static_cast<int32_t>(last_tick_count_ - command_tick_) / f_;
  return age_s <= p_.watchdog_timeout_us * 1e-6 + 1e-12;
}

void JointReference::request_mode(Mode m) {
  if (m == Mode::kSafeStop) {
    enter_safe_stop();
    return;
  }
  if (mode_ == Mode::kSafeStop) return;
  if (m == Mode::kOff) {
    mode_ = m;
    return;
  }
  const bool inside =
      !started_ || (position_ >= d(p_.position_min_rad) && position_ <= d(p_.position_max_rad));
  if (host_fresh() && inside) mode_ = m;
}

void JointReference::rearm() {
  const bool limit_exceeded = std::fabs(motor_current_) > d(p_.current_fault_a) ||
                              std::fabs(velocity_) > d(p_.velocity_limit_rad_s);
  if ((mode_ == Mode::kSafeStop || mode_ == Mode::kOff) && host_fresh() && !limit_exceeded) {
    faults_ = 0;
    mode_ = Mode::kOff;
  }
}

void JointReference::begin_tick(int32_t encoder_counts, double motor_current_a,
                                uint32_t tick_count) {
  uint16_t new_faults = 0;
  if (started_) {
    if (tick_count != last_tick_count_ + 1u) new_faults |= fault::kTimeBase;
    int64_t step = static_cast<int64_t>(encoder_counts) - last_encoder_counts_;
    if (step > INT32_MAX) step -= int64_t{1} << 32;
    if (step < INT32_MIN) step += int64_t{1} << 32;
    encoder_counts_ += step;
    step_counts_ = step;
    // A step beyond twice the velocity limit over one tick (+2 counts) is an encoder jump.
    const double limit_counts =
        std::ceil(2.0 * d(p_.velocity_limit_rad_s) / (rad_per_count_ * f_)) + 2.0;
    if (std::fabs(static_cast<double>(step)) > limit_counts) {
      new_faults |= fault::kEncoderJump;  // left out: not a motion
      encoder_counts_ -= step;
      step_counts_ = 0;
    }
  } else {
    started_ = true;
    encoder_counts_ = encoder_counts;
    step_counts_ = 0;
  }
  last_tick_count_ = tick_count;
  last_encoder_counts_ = encoder_counts;
  ++ticks_since_load_;

  position_ = static_cast<double>(encoder_counts_ - p_.encoder_zero_counts) * rad_per_count_;
  // Tracking loop in rad and rad/tick.
  const double w = d(p_.velocity_bandwidth_rad_s) / f_;
  if (!pll_started_) {
    pll_started_ = true;
    pll_position_ = position_;
    pll_velocity_ = 0;
  }
  pll_position_ += pll_velocity_;
  const double e = position_ - pll_position_;
  pll_position_ += 2 * w * e;
  pll_velocity_ += w * w * e;
  velocity_ = pll_velocity_ * f_;
  motor_current_ = motor_current_a;

  if (std::fabs(motor_current_a) > d(p_.current_fault_a)) new_faults |= fault::kOvercurrent;
  if (std::fabs(velocity_) > d(p_.velocity_limit_rad_s)) new_faults |= fault::kOverspeed;
  if (needs_host(mode_) &&
      (position_ < d(p_.position_min_rad) || position_ > d(p_.position_max_rad))) {
    new_faults |= fault::kPositionLimit;
  }
  if (needs_host(mode_) && !host_fresh()) new_faults |= fault::kWatchdog;
  faults_ |= new_faults;
  if ((new_faults & fault::kStopMask) != 0) enter_safe_stop();

  const double speed = std::fabs(velocity_);
  decisions_.moving = decisions_.moving ? speed > d(p_.motion_off_velocity_rad_s)
                                        : speed > d(p_.motion_on_velocity_rad_s);
  decisions_.high_speed = speed > d(p_.kalman_switch_velocity_rad_s);
}

Output JointReference::finish_tick() {
  Output out;
  Friction fr = friction(p_, velocity_);
  out.friction_mean_nm = fr.mean_nm;
  out.friction_uncertainty_nm = fr.uncertainty_nm;
  // Dither: edge n on the tick nearest n / (2 f_dither); level flips at each edge. Exact
  // integers in double: floor((2 f k + f) / f_tick), f in mHz.
  const double f_dither_mhz = p_.dither_frequency_mhz;
  const double k = static_cast<double>(ticks_since_load_);
  const double edges = std::floor((2 * f_dither_mhz * k + f_dither_mhz) / (1000.0 * f_));
  out.dither_positive = std::fmod(edges, 2.0) == 0.0;

  const double motor_torque = motor_current_ * d(p_.torque_constant_nm_a) * d(p_.gear_ratio);
  const double momentum = command_.inertia_kgm2 * velocity_ + command_.coupled_momentum_nms;
  // Presliding (docs/firmware.md): df/dx = sigma0 (g_s - f) / (h + e_0) over the tick's encoder
  // step, the exponential approach linearised and stopped at the target. It replaces the static
  // model for the feedforward and the observer alike (no uncertainty).
  if (p_.friction_dynamics == FrictionDynamics::kPresliding) {
    const bool sigmoid = p_.friction_model == FrictionModel::kTwoSigmoid;
    const double half = sigmoid ? (d(p_.sigmoid_coulomb_max_nm) - d(p_.sigmoid_coulomb_min_nm)) / 2
                                : d(p_.coulomb_nm);
    const double centre =
        sigmoid ? (d(p_.sigmoid_coulomb_max_nm) + d(p_.sigmoid_coulomb_min_nm)) / 2 : 0.0;
    const double excess =
        std::max(0.0, d(p_.stiction_excess_nm) *
                          (1 - std::fabs(velocity_) / (2 * d(p_.stribeck_velocity_rad_s))));
    const double s = step_counts_ >= 0 ? 1.0 : -1.0;
    const double target = centre + s * (half + excess);
    const double travel = d(p_.presliding_stiffness_nm_rad) *
                          std::fabs(static_cast<double>(step_counts_)) * rad_per_count_;
    bristle_nm_ +=
        std::min(1.0, travel / (half + d(p_.stiction_excess_nm))) * (target - bristle_nm_);
    fr = Friction{
        bristle_nm_ + (sigmoid ? d(p_.sigmoid_viscous_nms_rad) : d(p_.viscous_nms_rad)) * velocity_,
        0.0};
    out.friction_mean_nm = fr.mean_nm;
    out.friction_uncertainty_nm = 0.0;
  }
  const double input = motor_torque + command_.model_torque_nm - fr.mean_nm;
  if (p_.observer == ObserverKind::kKalman) {
    if (!kalman_started_) {
      kalman_started_ = true;
      kalman_p_ = momentum;
      kalman_tau_ = 0;
    }
    const double k1 =
        decisions_.high_speed ? d(p_.kalman_k1_high_speed_per_s) : d(p_.kalman_k1_low_speed_per_s);
    const double k2 = decisions_.high_speed ? d(p_.kalman_k2_high_speed_per_s2)
                                            : d(p_.kalman_k2_low_speed_per_s2);
    const double e = momentum - kalman_p_;
    kalman_p_ += (input + kalman_tau_) / f_ + k1 / f_ * e;
    kalman_tau_ += k2 / f_ * e;
    out.external_torque_nm = kalman_tau_;
  } else {
    const double g = d(p_.rfob_cutoff_rad_s);
    const double x = g * momentum + input;
    if (!rfob_started_) {
      rfob_started_ = true;
      rfob_z_ = g * momentum;
    }
    rfob_z_ += g / (f_ + g) * (x - rfob_z_);
    out.external_torque_nm = g * momentum - rfob_z_;
  }

  double torque = 0;
  double limit = d(p_.torque_limit_nm);
  if (mode_ == Mode::kSafeStop) {
    torque = command_.gravity_torque_nm - d(p_.safe_stop_damping_nms_rad) * velocity_;
    limit = d(p_.safe_stop_torque_limit_nm);
  } else if (mode_ != Mode::kOff) {
    torque = command_.gravity_torque_nm;
    const double amplitude =
        d(p_.dither_fraction) *
        (p_.friction_model == FrictionModel::kTwoSigmoid
             ? (d(p_.sigmoid_coulomb_max_nm) - d(p_.sigmoid_coulomb_min_nm)) / 2
         : p_.friction_model == FrictionModel::kCoulombViscous ? d(p_.coulomb_nm)
                                                               : 0.0);
    if (decisions_.moving) torque += d(p_.friction_feedforward_fraction) * fr.mean_nm;
    if (!decisions_.moving && has_dither(mode_))
      torque += out.dither_positive ? amplitude : -amplitude;
    if (has_pd(mode_)) {
      torque += d(p_.kp_nm_rad) * (command_.position_ref_rad - position_) +
                d(p_.kd_nms_rad) * (command_.velocity_ref_rad_s - velocity_);
    }
  }
  out.torque_command_nm = std::clamp(torque, -limit, limit);
  const double current_limit = d(p_.current_limit_a);
  out.current_command_a =
      std::clamp(out.torque_command_nm / (d(p_.torque_constant_nm_a) * d(p_.gear_ratio)),
                 -current_limit, current_limit);
  out.velocity_rad_s = velocity_;
  out.mode = mode_;
  out.fault_flags = faults_;
  return out;
}

}  // namespace ltp::joint::reference
