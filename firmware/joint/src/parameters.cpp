#include "ltp/joint/parameters.hpp"

namespace ltp::joint {

namespace {

// Raw 32-bit images of the field kinds, for the byte form.
constexpr uint32_t raw_bits(uint32_t v) {
  return v;
}
constexpr uint32_t raw_bits(int32_t v) {
  return static_cast<uint32_t>(v);
}
constexpr uint32_t raw_bits(int8_t v) {
  return static_cast<uint32_t>(int32_t{v});
}
template <int F>
constexpr uint32_t raw_bits(Q<F> v) {
  return static_cast<uint32_t>(v.raw());
}
constexpr uint32_t raw_bits(FrictionModel v) {
  return static_cast<uint32_t>(v);
}
constexpr uint32_t raw_bits(ObserverKind v) {
  return static_cast<uint32_t>(v);
}
constexpr uint32_t raw_bits(FrictionDynamics v) {
  return static_cast<uint32_t>(v);
}

constexpr void from_bits(uint32_t bits, uint32_t& v) {
  v = bits;
}
constexpr void from_bits(uint32_t bits, int32_t& v) {
  v = static_cast<int32_t>(bits);
}
// A 4-byte field outside int8 becomes INT8_MIN, which every int8 field's range excludes.
constexpr void from_bits(uint32_t bits, int8_t& v) {
  const auto wide = static_cast<int32_t>(bits);
  v = wide >= INT8_MIN + 1 && wide <= INT8_MAX ? static_cast<int8_t>(wide) : int8_t{INT8_MIN};
}
template <int F>
constexpr void from_bits(uint32_t bits, Q<F>& v) {
  v = Q<F>::from_raw(static_cast<int32_t>(bits));
}
constexpr void from_bits(uint32_t bits, FrictionModel& v) {
  v = static_cast<FrictionModel>(bits);
}
constexpr void from_bits(uint32_t bits, ObserverKind& v) {
  v = static_cast<ObserverKind>(bits);
}
constexpr void from_bits(uint32_t bits, FrictionDynamics& v) {
  v = static_cast<FrictionDynamics>(bits);
}

void put_u32(uint8_t* out, uint32_t v) {
  out[0] = static_cast<uint8_t>(v);
  out[1] = static_cast<uint8_t>(v >> 8);
  out[2] = static_cast<uint8_t>(v >> 16);
  out[3] = static_cast<uint8_t>(v >> 24);
}

uint32_t get_u32(const uint8_t* in) {
  return uint32_t{in[0]} | (uint32_t{in[1]} << 8) | (uint32_t{in[2]} << 16) |
         (uint32_t{in[3]} << 24);
}

// Compile-time bounds, so the checks compare raw integers only.
template <int F>
consteval Q<F> c(double v) {
  return Q<F>::from_real(v);
}

// The per-tick gain k / f_tick of a gain k in Q<F>, compared with a bound without division:
// k / f <= bound  <=>  k_raw <= bound * f * 2^F.
template <int F>
constexpr bool per_tick_at_most(Q<F> k, uint32_t tick_rate_hz, int64_t bound_num,
                                int64_t bound_den) {
  return int64_t{k.raw()} * bound_den <= bound_num * int64_t{tick_rate_hz} * (int64_t{1} << F);
}

}  // namespace

const char* parameter_error_name(ParameterError error) {
  switch (error) {
    case ParameterError::kOk:
      return "ok";
#define LTP_JOINT_PARAMETER_NAME(name) \
  case ParameterError::k_##name:       \
    return #name;
      LTP_JOINT_PARAMETER_FIELDS(LTP_JOINT_PARAMETER_NAME)
#undef LTP_JOINT_PARAMETER_NAME
    case ParameterError::kWrongVersion:
      return "wrong parameter format version";
    case ParameterError::kWrongLength:
      return "wrong parameter block length";
    case ParameterError::kJointActive:
      return "joint active: parameters load only in off or safe stop";
    case ParameterError::kNotRepresentable:
      return "a derived constant does not fit its format";
  }
  return "unknown parameter error";
}

ParameterError validate(const JointParameters& p) {
  using E = ParameterError;
  const uint32_t f = p.tick_rate_hz;
  if (f < 1000 || f > 20000) return E::k_tick_rate_hz;
  // At least 16 counts per turn; at most 2^26, so radians per count keep full precision.
  if (p.encoder_counts_per_rev < 16 || p.encoder_counts_per_rev > (1u << 26))
    return E::k_encoder_counts_per_rev;
  // Any zero offset is valid.
  if (!(p.torque_constant_nm_a > Q24::zero() && p.torque_constant_nm_a <= c<24>(10.0)))
    return E::k_torque_constant_nm_a;
  if (!(p.gear_ratio >= c<16>(0.01) && p.gear_ratio <= c<16>(1000.0))) return E::k_gear_ratio;
  if (!(p.torque_limit_nm > Q16::zero() && p.torque_limit_nm <= c<16>(1000.0)))
    return E::k_torque_limit_nm;
  if (!(p.current_limit_a > Q16::zero() && p.current_limit_a <= c<16>(200.0)))
    return E::k_current_limit_a;
  if (!(p.current_fault_a >= p.current_limit_a && p.current_fault_a <= c<16>(400.0)))
    return E::k_current_fault_a;
  if (!(p.velocity_limit_rad_s > Q20::zero() && p.velocity_limit_rad_s <= c<20>(100.0)))
    return E::k_velocity_limit_rad_s;
  // Soft limits within +-100 rad (the position format holds +-128).
  if (!(p.position_min_rad >= c<24>(-100.0) && p.position_min_rad < c<24>(100.0)))
    return E::k_position_min_rad;
  if (!(p.position_max_rad > p.position_min_rad && p.position_max_rad <= c<24>(100.0)))
    return E::k_position_max_rad;
  // Velocity estimator: bandwidth w with w / f_tick <= 1/2 (the discrete loop is stable for
  // w / f < 1; half keeps it well damped), and at least 1 rad/s.
  if (!(p.velocity_bandwidth_rad_s >= c<16>(1.0) &&
        per_tick_at_most(p.velocity_bandwidth_rad_s, f, 1, 2))) {
    return E::k_velocity_bandwidth_rad_s;
  }
  if (p.friction_model != FrictionModel::kNone && p.friction_model != FrictionModel::kTwoSigmoid &&
      p.friction_model != FrictionModel::kCoulombViscous) {
    return E::k_friction_model;
  }
  // Friction values are checked whichever model is selected, so a block is valid or not as a
  // whole and switching the model alone cannot make it invalid.
  const Q16 tl = p.torque_limit_nm;
  if (!(p.sigmoid_coulomb_min_nm >= fx::neg(tl) && p.sigmoid_coulomb_min_nm <= tl))
    return E::k_sigmoid_coulomb_min_nm;
  if (!(p.sigmoid_coulomb_max_nm >= p.sigmoid_coulomb_min_nm && p.sigmoid_coulomb_max_nm <= tl)) {
    return E::k_sigmoid_coulomb_max_nm;
  }
  if (!(p.sigmoid_slope_s_rad > Q16::zero() && p.sigmoid_slope_s_rad <= c<16>(10000.0)))
    return E::k_sigmoid_slope_s_rad;
  if (!(p.sigmoid_width_rad_s >= Q20::zero() && p.sigmoid_width_rad_s <= c<20>(10.0)))
    return E::k_sigmoid_width_rad_s;
  if (!(p.sigmoid_viscous_nms_rad >= Q24::zero() && p.sigmoid_viscous_nms_rad <= c<24>(100.0))) {
    return E::k_sigmoid_viscous_nms_rad;
  }
  if (!(p.coulomb_nm >= Q16::zero() && p.coulomb_nm <= tl)) return E::k_coulomb_nm;
  if (!(p.coulomb_linear_zone_rad_s >= c<20>(1e-4) && p.coulomb_linear_zone_rad_s <= c<20>(10.0))) {
    return E::k_coulomb_linear_zone_rad_s;
  }
  if (!(p.viscous_nms_rad >= Q24::zero() && p.viscous_nms_rad <= c<24>(100.0)))
    return E::k_viscous_nms_rad;
  // The presliding extension needs a static model with a sliding band to saturate at.
  if (p.friction_dynamics != FrictionDynamics::kStatic &&
      p.friction_dynamics != FrictionDynamics::kPresliding) {
    return E::k_friction_dynamics;
  }
  if (p.friction_dynamics == FrictionDynamics::kPresliding) {
    const bool band =
        (p.friction_model == FrictionModel::kTwoSigmoid &&
         p.sigmoid_coulomb_max_nm > p.sigmoid_coulomb_min_nm) ||
        (p.friction_model == FrictionModel::kCoulombViscous && p.coulomb_nm > Q16::zero());
    if (!band) return E::k_friction_dynamics;
  }
  // Stiffness from 1 Nm/rad; at most 1000 Nm of bristle torque per encoder count (2 pi < 7:
  // sigma0 2 pi / cpr <= 1000 holds when sigma0_raw * 7 <= 1000 * 2^8 * cpr).
  if (!(p.presliding_stiffness_nm_rad >= c<8>(1.0) &&
        int64_t{p.presliding_stiffness_nm_rad.raw()} * 7 <=
            int64_t{1000} * 256 * int64_t{p.encoder_counts_per_rev})) {
    return E::k_presliding_stiffness_nm_rad;
  }
  // At most the torque limit: the presliding band's edge stays within 2 torque limits.
  if (!(p.stiction_excess_nm >= Q16::zero() && p.stiction_excess_nm <= tl))
    return E::k_stiction_excess_nm;
  if (!(p.stribeck_velocity_rad_s >= c<20>(1e-4) && p.stribeck_velocity_rad_s <= c<20>(10.0))) {
    return E::k_stribeck_velocity_rad_s;
  }
  if (!(p.friction_feedforward_fraction >= Q30::zero() &&
        p.friction_feedforward_fraction <= c<30>(1.0))) {
    return E::k_friction_feedforward_fraction;
  }
  if (!(p.motion_on_velocity_rad_s > Q20::zero() &&
        p.motion_on_velocity_rad_s <= p.velocity_limit_rad_s)) {
    return E::k_motion_on_velocity_rad_s;
  }
  if (!(p.motion_off_velocity_rad_s >= Q20::zero() &&
        p.motion_off_velocity_rad_s <= p.motion_on_velocity_rad_s)) {
    return E::k_motion_off_velocity_rad_s;
  }
  // A square wave needs at least 4 ticks per period: f_dither <= f_tick / 4.
  if (!(p.dither_frequency_mhz >= 1 &&
        uint64_t{p.dither_frequency_mhz} * 4 <= uint64_t{f} * 1000)) {
    return E::k_dither_frequency_mhz;
  }
  if (!(p.dither_fraction >= Q30::zero() && p.dither_fraction <= c<30>(1.0)))
    return E::k_dither_fraction;
  if (p.observer != ObserverKind::kKalman && p.observer != ObserverKind::kReactionForce)
    return E::k_observer;
  // Kalman gains (forward-Euler discretization, docs/firmware.md): stable iff
  // k2 / f^2 < k1 / f < 2 + k2 / (2 f^2); required: k1 > 0, k1 / f <= 1, k2 > 0, k2 / f < k1.
  auto k1_ok = [f](Q12 k1) { return k1 > Q12::zero() && per_tick_at_most(k1, f, 1, 1); };
  auto k2_ok = [f](Q12 k1, Q12 k2) {
    return k2 > Q12::zero() && int64_t{k2.raw()} < int64_t{k1.raw()} * int64_t{f};
  };
  if (!k1_ok(p.kalman_k1_low_speed_per_s)) return E::k_kalman_k1_low_speed_per_s;
  if (!k2_ok(p.kalman_k1_low_speed_per_s, p.kalman_k2_low_speed_per_s2))
    return E::k_kalman_k2_low_speed_per_s2;
  if (!k1_ok(p.kalman_k1_high_speed_per_s)) return E::k_kalman_k1_high_speed_per_s;
  if (!k2_ok(p.kalman_k1_high_speed_per_s, p.kalman_k2_high_speed_per_s2))
    return E::k_kalman_k2_high_speed_per_s2;
  if (!(p.kalman_switch_velocity_rad_s >= Q20::zero() &&
        p.kalman_switch_velocity_rad_s <= p.velocity_limit_rad_s)) {
    return E::k_kalman_switch_velocity_rad_s;
  }
  // Reaction force observer cutoff: 0 < g <= f_tick (backward Euler, stable for any g).
  if (!(p.rfob_cutoff_rad_s > Q16::zero() && per_tick_at_most(p.rfob_cutoff_rad_s, f, 1, 1))) {
    return E::k_rfob_cutoff_rad_s;
  }
  if (!(p.kp_nm_rad >= Q16::zero() && p.kp_nm_rad <= c<16>(20000.0))) return E::k_kp_nm_rad;
  if (!(p.kd_nms_rad >= Q16::zero() && p.kd_nms_rad <= c<16>(2000.0))) return E::k_kd_nms_rad;
  // From one tick to 1 s.
  if (!(uint64_t{p.watchdog_timeout_us} * f >= 1000000u && p.watchdog_timeout_us <= 1000000u)) {
    return E::k_watchdog_timeout_us;
  }
  if (!(p.safe_stop_damping_nms_rad >= Q16::zero() &&
        p.safe_stop_damping_nms_rad <= c<16>(2000.0))) {
    return E::k_safe_stop_damping_nms_rad;
  }
  if (!(p.safe_stop_torque_limit_nm > Q16::zero() && p.safe_stop_torque_limit_nm <= tl)) {
    return E::k_safe_stop_torque_limit_nm;
  }
  // The wire scales' ranges follow from the formats the node converts into (torque Q16,
  // momentum Q24, inertia Q26; protocol::WireScales, checked equal in joint_node.cpp).
  if (!(p.wire_torque_lsb_exponent >= kWireTorqueLsbExponentMin &&
        p.wire_torque_lsb_exponent <= kWireTorqueLsbExponentMax)) {
    return E::k_wire_torque_lsb_exponent;
  }
  if (!(p.wire_momentum_lsb_exponent >= kWireMomentumLsbExponentMin &&
        p.wire_momentum_lsb_exponent <= kWireMomentumLsbExponentMax)) {
    return E::k_wire_momentum_lsb_exponent;
  }
  if (!(p.wire_inertia_min_exponent >= kWireInertiaMinExponentMin &&
        p.wire_inertia_min_exponent <= kWireInertiaMinExponentMax)) {
    return E::k_wire_inertia_min_exponent;
  }
  return E::kOk;
}

size_t serialize(const JointParameters& p, uint8_t* out, size_t capacity) {
  if (out == nullptr || capacity < kParameterBlockBytes) return 0;
  out[0] = kParameterFormatVersion;
  out[1] = static_cast<uint8_t>(kParameterFieldCount);
  out[2] = 0;
  out[3] = 0;
  size_t offset = 4;
#define LTP_JOINT_PARAMETER_PUT(name)      \
  put_u32(out + offset, raw_bits(p.name)); \
  offset += 4;
  LTP_JOINT_PARAMETER_FIELDS(LTP_JOINT_PARAMETER_PUT)
#undef LTP_JOINT_PARAMETER_PUT
  return offset;
}

ParameterError deserialize(const uint8_t* bytes, size_t length, JointParameters* out) {
  if (bytes == nullptr || length < 4) return ParameterError::kWrongLength;
  if (bytes[0] != kParameterFormatVersion) return ParameterError::kWrongVersion;
  // The reserved bytes are for later versions: nonzero means a format this code does not know.
  if (bytes[2] != 0 || bytes[3] != 0) return ParameterError::kWrongVersion;
  if (bytes[1] != kParameterFieldCount || length != kParameterBlockBytes)
    return ParameterError::kWrongLength;
  JointParameters parsed;
  size_t offset = 4;
#define LTP_JOINT_PARAMETER_GET(name)              \
  from_bits(get_u32(bytes + offset), parsed.name); \
  offset += 4;
  LTP_JOINT_PARAMETER_FIELDS(LTP_JOINT_PARAMETER_GET)
#undef LTP_JOINT_PARAMETER_GET
  const ParameterError error = validate(parsed);
  if (error == ParameterError::kOk && out != nullptr) *out = parsed;
  return error;
}

}  // namespace ltp::joint
