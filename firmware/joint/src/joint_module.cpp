#include "ltp/joint/joint_module.hpp"

namespace ltp::joint {

namespace {

constexpr int32_t kNoValue = fx::kRawMin;

bool needs_host(Mode m) {
  return m != Mode::kOff && m != Mode::kSafeStop;
}
bool mode_has_pd(Mode m) {
  return m == Mode::kActiveLeadThrough || m == Mode::kPositionHold || m == Mode::kTrajectoryReplay;
}
bool mode_has_dither(Mode m) {
  return m == Mode::kPassiveLeadThrough || m == Mode::kActiveLeadThrough;
}

template <int F>
bool magnitude_above(Q<F> v, Q<F> bound) {
  return v > bound || v < fx::neg(bound);
}

}  // namespace

JointModule::JointModule() {
  // The defaults are valid (tests/firmware check it); deriving cannot fail for them.
  derive_constants(params_, &k_);
  dither_.reset(k_);
}

ParameterError JointModule::load_parameters(const JointParameters& p) {
  if (state_.mode != Mode::kOff && state_.mode != Mode::kSafeStop)
    return ParameterError::kJointActive;
  const ParameterError error = validate(p);
  if (error != ParameterError::kOk) return error;
  DerivedConstants derived{};
  if (!derive_constants(p, &derived)) return ParameterError::kNotRepresentable;
  params_ = p;
  k_ = derived;
  velocity_.reset();
  kalman_.reset();
  presliding_.reset();
  rfob_.reset();
  dither_.reset(k_);
  return ParameterError::kOk;
}

CommandError JointModule::accept_host_command(const HostCommand& c, uint32_t arrival_tick) {
  CommandError error = CommandError::kOk;
  if (c.position_ref_rad.raw() == kNoValue || c.velocity_ref_rad_s.raw() == kNoValue ||
      c.gravity_torque_nm.raw() == kNoValue || c.inertia_kgm2.raw() == kNoValue ||
      c.coupled_momentum_nms.raw() == kNoValue || c.model_torque_nm.raw() == kNoValue) {
    error = CommandError::kMissingValue;
  } else if (c.position_ref_rad < params_.position_min_rad ||
             c.position_ref_rad > params_.position_max_rad) {
    error = CommandError::kPositionOutOfLimits;
  } else if (magnitude_above(c.velocity_ref_rad_s, params_.velocity_limit_rad_s)) {
    error = CommandError::kVelocityOutOfLimits;
  } else if (magnitude_above(c.gravity_torque_nm, params_.torque_limit_nm)) {
    error = CommandError::kGravityOutOfLimits;
  } else if (c.inertia_kgm2 <= Q<26>::zero()) {
    error = CommandError::kInertiaNotPositive;
  }
  if (error != CommandError::kOk) {
    state_.fault_flags |= fault::kBadHostCommand;
    return error;
  }
  const Q16 held_gravity_nm = command_.gravity_torque_nm;
  command_ = c;
  if (state_.mode == Mode::kSafeStop) {
    // A stopped joint follows the host's gravity term only while the host computes it at the
    // position this joint measures (kSafeStopGravityAgreementRad); otherwise the last term
    // that agreed stays (zero before any). A host computing from spoofed or implausible states,
    // or a spoofer on the reference identifier, must not move it; but an unbraked arm that
    // moves in safe stop (it was falling when it stopped, or a person pushes it) needs the term
    // of its new posture, or it falls: on 19 Dec, holding the term of the moment it stopped let
    // the VM test's arm fall from a start-up posture to its limits.
    const int64_t disagreement = int64_t{c.position_ref_rad.raw()} - state_.position_rad.raw();
    const int64_t bound = kSafeStopGravityAgreementRad.raw();
    if (disagreement > bound || disagreement < -bound) command_.gravity_torque_nm = held_gravity_nm;
  }
  have_command_ = true;
  command_tick_ = arrival_tick;
  state_.host_sequence = c.sequence;
  return CommandError::kOk;
}

bool JointModule::host_fresh() const {
  if (!have_command_) return false;
  // Before the first tick there is no time base to age the command against.
  if (!started_) return true;
  // Signed age: a command stamped a little after the last tick (it arrived between ticks) is
  // fresh, not 4e9 ticks old.
  const auto age = static_cast<int32_t>(last_tick_count_ - command_tick_);
  return age <= static_cast<int32_t>(k_.watchdog_ticks);
}

bool JointModule::inside_position_limits(Q24 position) const {
  return position >= params_.position_min_rad && position <= params_.position_max_rad;
}

// Overcurrent and overspeed count in every mode (a joint falling while off is stopped); the
// soft position limits only in the torque modes, so that a joint beyond them can be re-armed to
// off and moved back instead of being held in safe stop for ever.
uint16_t JointModule::limit_faults(Q24 position, Q20 velocity, Q16 current,
                                   bool check_position) const {
  uint16_t faults = 0;
  if (magnitude_above(current, params_.current_fault_a)) faults |= fault::kOvercurrent;
  if (magnitude_above(velocity, params_.velocity_limit_rad_s)) faults |= fault::kOverspeed;
  if (check_position && !inside_position_limits(position)) faults |= fault::kPositionLimit;
  return faults;
}

void JointModule::latch_fault(uint16_t flags) {
  state_.fault_flags = static_cast<uint16_t>(state_.fault_flags | flags);
  if ((flags & fault::kStopMask) != 0) enter_safe_stop();
}

ModeError JointModule::request_mode(Mode mode) {
  if (mode == Mode::kSafeStop) {
    enter_safe_stop();
    return ModeError::kOk;
  }
  if (state_.mode == Mode::kSafeStop) return ModeError::kInSafeStop;
  switch (mode) {
    case Mode::kOff:
      state_.mode = mode;
      return ModeError::kOk;
    case Mode::kPassiveLeadThrough:
    case Mode::kActiveLeadThrough:
    case Mode::kPositionHold:
    case Mode::kTrajectoryReplay:
      if (!host_fresh()) return ModeError::kNoFreshHostCommand;
      if (started_ && !inside_position_limits(state_.position_rad))
        return ModeError::kOutsidePositionLimits;
      state_.mode = mode;
      return ModeError::kOk;
    case Mode::kSafeStop:
      break;
  }
  return ModeError::kUnknownMode;
}

ModeError JointModule::rearm() {
  if (state_.mode != Mode::kSafeStop && state_.mode != Mode::kOff)
    return ModeError::kNotInSafeStopOrOff;
  if (!host_fresh()) return ModeError::kNoFreshHostCommand;
  if (limit_faults(state_.position_rad, state_.velocity_rad_s, last_measured_current_, false) !=
      0) {
    return ModeError::kFaultPersists;
  }
  state_.fault_flags = 0;
  state_.mode = Mode::kOff;
  return ModeError::kOk;
}

Q16 JointModule::tick(const BoardInputs& in) {
  uint16_t new_faults = 0;

  // Time base: exactly one count per tick. A stalled counter would freeze the watchdog.
  int32_t step_counts = 0;
  if (started_) {
    if (in.tick_count - last_tick_count_ != 1u) new_faults |= fault::kTimeBase;
    // Unwrap: the difference of two wrapped counters, modulo 2^32, is the signed step.
    step_counts = static_cast<int32_t>(static_cast<uint32_t>(in.encoder_counts) -
                                       static_cast<uint32_t>(last_encoder_counts_));
    encoder_counts_ += step_counts;
    const uint32_t step_magnitude = step_counts < 0 ? 0u - static_cast<uint32_t>(step_counts)
                                                    : static_cast<uint32_t>(step_counts);
    if (step_magnitude > k_.encoder_step_limit_counts) {
      // Not a motion: the step is left out (the position stays continuous), else the velocity
      // estimate would see it and safe stop's damping would kick the joint against it.
      new_faults |= fault::kEncoderJump;
      encoder_counts_ -= step_counts;
      step_counts = 0;
    }
  } else {
    started_ = true;
    encoder_counts_ = in.encoder_counts;
  }
  last_tick_count_ = in.tick_count;
  last_encoder_counts_ = in.encoder_counts;
  ++state_.joint_counter;

  // Position relative to the zero, clamped to +-2^31 counts (beyond the soft limits anyway).
  const int64_t relative = encoder_counts_ - params_.encoder_zero_counts;
  const int32_t relative_counts = fx::saturate_i32(relative);
  const Q24 position = Q24::from_raw(k_.position_q24_per_count.apply(relative_counts));
  const Q20 velocity = velocity_.update(position, k_, params_.tick_rate_hz);
  // Implements seed 001 eq. (7) (docs/equations.md).
  const Q16 motor_torque = Q16::from_raw(k_.motor_torque_per_amp.apply(in.motor_current_a.raw()));
  last_measured_current_ = in.motor_current_a;

  new_faults |= limit_faults(position, velocity, in.motor_current_a, needs_host(state_.mode));
  if (needs_host(state_.mode) && !host_fresh()) new_faults |= fault::kWatchdog;
  state_.fault_flags |= new_faults;
  if ((new_faults & fault::kStopMask) != 0) enter_safe_stop();
  const Mode mode = state_.mode;

  // Motion detection with hysteresis: dither off and friction feedforward on once it rotates.
  const Q20 speed = fx::abs(velocity);
  const bool was_moving = (state_.status_flags & status::kMoving) != 0;
  const bool moving = was_moving ? speed > params_.motion_off_velocity_rad_s
                                 : speed > params_.motion_on_velocity_rad_s;
  const bool high_speed = speed > params_.kalman_switch_velocity_rad_s;

  // One friction estimate for the feedforward and the observer: the static model, or its
  // presliding extension (which integrates in every mode: the bristle is the joint's mechanical
  // state, not a control term).
  const FrictionEstimate friction =
      params_.friction_dynamics == FrictionDynamics::kPresliding
          ? FrictionEstimate{presliding_.update(step_counts, velocity, params_, k_), Q16::zero()}
          : friction_estimate(params_, k_, velocity);
  const bool dither_positive = dither_.step(k_);

  // Implements seed 000 eq. (8)-(11) (docs/equations.md).
  // Observer input w = tau_motor + model_torque - tau_fric_hat; momentum from the board's own
  // velocity and the host's inertia terms. Both summed exactly in 64 bits, rounded once.
  // Q26 x Q20 = Q46 (|product| < 2^62); the Q24 coupled term shifted to Q46 (< 2^53).
  const int64_t momentum_q46 = fx::mul_wide(command_.inertia_kgm2.raw(), velocity.raw()) +
                               int64_t{command_.coupled_momentum_nms.raw()} * (int64_t{1} << 22);
  const Q24 momentum = Q24::from_raw(fx::saturate_i32((momentum_q46 + (int64_t{1} << 21)) >> 22));
  const Q16 observer_input = Q16::from_raw(fx::saturate_i32(
      int64_t{motor_torque.raw()} + command_.model_torque_nm.raw() - friction.mean_nm.raw()));
  const Q16 external_torque =
      params_.observer == ObserverKind::kKalman
          ? kalman_.update(momentum, observer_input, high_speed, k_)
          : rfob_.update(momentum, observer_input, params_.rfob_cutoff_rad_s, k_);

  // Implements seed 000 eq. (2)-(3) (docs/equations.md).
  // Torque by mode, summed in 64 bits (each term is a Q16: no overflow) and limited once.
  TickTerms& t = terms_;
  t.gravity_nm = Q16::zero();
  t.friction_mean_nm = friction.mean_nm;
  t.friction_uncertainty_nm = friction.uncertainty_nm;
  t.friction_feedforward_nm = Q16::zero();
  t.dither_nm = Q16::zero();
  t.pd_nm = Q16::zero();
  t.dither_positive = dither_positive;
  Q16 limit = params_.torque_limit_nm;
  if (mode == Mode::kSafeStop) {
    t.gravity_nm =
        command_.gravity_torque_nm;  // the last one that agreed with this joint's position
    t.pd_nm = fx::neg(fx::mul<16>(params_.safe_stop_damping_nms_rad, velocity));
    limit = params_.safe_stop_torque_limit_nm;
  } else if (mode != Mode::kOff) {
    t.gravity_nm = command_.gravity_torque_nm;
    if (moving)
      t.friction_feedforward_nm =
          fx::mul<16>(params_.friction_feedforward_fraction, friction.mean_nm);
    if (!moving && mode_has_dither(mode)) {
      t.dither_nm = dither_positive ? k_.dither_amplitude_nm : fx::neg(k_.dither_amplitude_nm);
    }
    if (mode_has_pd(mode)) {
      t.pd_nm = pd_torque(params_, command_.position_ref_rad, position, command_.velocity_ref_rad_s,
                          velocity);
    }
  }
  const int64_t torque = int64_t{t.gravity_nm.raw()} + t.friction_feedforward_nm.raw() +
                         t.dither_nm.raw() + t.pd_nm.raw();
  uint8_t flags = 0;
  if (moving) flags |= status::kMoving;
  if (t.dither_nm != Q16::zero()) flags |= status::kDitherActive;
  if (high_speed) flags |= status::kHighSpeedGains;
  const int32_t limit_raw = limit.raw();
  int32_t torque_raw = limit_raw;
  if (torque > limit_raw) {
    flags |= status::kTorqueLimited;
  } else if (torque < -int64_t{limit_raw}) {
    torque_raw = -limit_raw;
    flags |= status::kTorqueLimited;
  } else {
    torque_raw = static_cast<int32_t>(torque);  // within +-limit: fits
  }
  t.torque_command_nm = Q16::from_raw(torque_raw);
  const Q16 current = Q16::from_raw(k_.amps_per_torque.apply(torque_raw));
  if (magnitude_above(current, params_.current_limit_a)) flags |= status::kCurrentLimited;
  t.current_command_a =
      fx::clamp(current, fx::neg(params_.current_limit_a), params_.current_limit_a);

  state_.position_rad = position;
  state_.velocity_rad_s = velocity;
  state_.motor_torque_nm = motor_torque;
  state_.external_torque_nm = external_torque;
  state_.status_flags = flags;
  return t.current_command_a;
}

}  // namespace ltp::joint
