#include "ltp/joint/derived_constants.hpp"

namespace ltp::joint {

namespace {

// 2 pi * 2^60 and 2 pi * 2^28, rounded.
constexpr uint64_t kTwoPiQ60 = 7244019458077122842ull;
constexpr uint64_t kTwoPiQ28 = 1686629713ull;

constexpr uint64_t u(int32_t positive_raw) {
  return static_cast<uint64_t>(positive_raw);
}

// a * b, capped at cap (an integer): the product of the mantissas (< 2^62) over 2^(shift sum),
// brought under 2^64 / 2 first when the shifts add beyond 63 (the value is then below 2^-32
// and loses only bits under its rounding).
ScaleFactor product_capped(ScaleFactor a, ScaleFactor b, uint64_t cap) {
  uint64_t product = static_cast<uint64_t>(a.mantissa()) * static_cast<uint64_t>(b.mantissa());
  int shift = a.shift() + b.shift();
  if (shift > 63) {
    product >>= shift - 63;
    shift = 63;
  }
  const uint64_t den = shift == 64 ? 0 : (uint64_t{1} << shift);
  if (product / den >= cap) return ScaleFactor::ratio(cap, 1);
  return ScaleFactor::ratio(product, den);
}

}  // namespace

bool derive_constants(const JointParameters& p, DerivedConstants* out) {
  bool all_ok = true;
  auto ratio = [&all_ok](uint64_t num, uint64_t den) {
    bool ok = true;
    const ScaleFactor s = ScaleFactor::ratio(num, den, &ok);
    all_ok = all_ok && ok;
    return s;
  };
  const uint64_t f = p.tick_rate_hz;
  DerivedConstants d{};
  d.position_q24_per_count = ratio(kTwoPiQ60, uint64_t{p.encoder_counts_per_rev} << 36);
  const uint64_t w = u(p.velocity_bandwidth_rad_s.raw());  // Q16
  d.velocity_kp_per_tick = ratio(2 * w << 10, f << 16);
  d.velocity_ki_per_tick2 = ratio(w * w, (f * f) << 22);

  const uint64_t kt_n = u(p.torque_constant_nm_a.raw()) * u(p.gear_ratio.raw());  // Q40
  d.motor_torque_per_amp = ratio(kt_n, uint64_t{1} << 40);
  d.amps_per_torque = ratio(uint64_t{1} << 40, kt_n);

  d.sigmoid_delta_nm = fx::sub(p.sigmoid_coulomb_max_nm, p.sigmoid_coulomb_min_nm);
  d.sigmoid_slope_width = fx::mul<16>(p.sigmoid_slope_s_rad, p.sigmoid_width_rad_s);
  d.coulomb_slope = ratio(u(p.coulomb_nm.raw()), u(p.coulomb_linear_zone_rad_s.raw()));
  switch (p.friction_model) {
    case FrictionModel::kTwoSigmoid:
      d.coulomb_friction_nm =
          Q16::from_raw(static_cast<int32_t>((int64_t{d.sigmoid_delta_nm.raw()} + 1) >> 1));
      break;
    case FrictionModel::kCoulombViscous:
      d.coulomb_friction_nm = p.coulomb_nm;
      break;
    case FrictionModel::kNone:
      d.coulomb_friction_nm = Q16::zero();
      break;
  }
  // Presliding: the fraction of the way to the target one encoder count moves the bristle,
  // sigma0 2 pi / cpr / (h + e_0), as the product of Q20 Nm per count (sigma0 [Q8] 2 pi [Q28] /
  // cpr) and Q30 per Q20 Nm of 1 / (h + e_0) [Q16], capped at 1 (a count that crosses the whole
  // band); the breakaway excess fading by e_0 / (2 v_s) per rad/s. Derived whatever the
  // friction_dynamics setting, so that a valid block always has valid constants.
  const ScaleFactor q20_nm_per_count = ratio(u(p.presliding_stiffness_nm_rad.raw()) * kTwoPiQ28,
                                             uint64_t{p.encoder_counts_per_rev} << 16);
  const int64_t reach_at_rest =
      int64_t{d.coulomb_friction_nm.raw()} + p.stiction_excess_nm.raw();  // h + e_0, Q16
  const ScaleFactor approach =
      reach_at_rest > 0
          ? product_capped(q20_nm_per_count,
                           ratio(uint64_t{1} << 26, static_cast<uint64_t>(reach_at_rest)),
                           uint64_t{1} << 30)
          : ScaleFactor{};
  d.bristle_approach_q30 = static_cast<uint32_t>(approach.apply_wide(1));
  // e_0 [Q16] / (2 v_s [Q20]) in Q8: e_0_raw 2^12 / (2 v_s_raw); below 2^31 since v_s >= 1e-4
  // rad/s (raw 105) and e_0 <= 1000 Nm (raw 2^26).
  d.stiction_fade_q8 = fx::saturate_i32((int64_t{p.stiction_excess_nm.raw()} << 12) /
                                        (2 * int64_t{p.stribeck_velocity_rad_s.raw()}));
  d.stiction_fade_end_rad_s =
      Q20::from_raw(fx::saturate_i32(2 * int64_t{p.stribeck_velocity_rad_s.raw()}));
  d.sliding_centre_nm =
      p.friction_model == FrictionModel::kTwoSigmoid
          ? Q16::from_raw(static_cast<int32_t>(
                (int64_t{p.sigmoid_coulomb_max_nm.raw()} + p.sigmoid_coulomb_min_nm.raw()) >> 1))
          : Q16::zero();
  d.dither_amplitude_nm = fx::mul<16>(p.dither_fraction, d.coulomb_friction_nm);
  d.dither_phase_step = 2 * p.dither_frequency_mhz;
  d.dither_phase_modulus = 1000 * p.tick_rate_hz;

  d.kalman_period = ratio(uint64_t{1} << 4, f);
  const Q12 k1[2] = {p.kalman_k1_low_speed_per_s, p.kalman_k1_high_speed_per_s};
  const Q12 k2[2] = {p.kalman_k2_low_speed_per_s2, p.kalman_k2_high_speed_per_s2};
  for (int i = 0; i < 2; ++i) {
    d.kalman_l1[i] = ratio(u(k1[i].raw()), f << 12);
    d.kalman_l2[i] = ratio(u(k2[i].raw()), f << 16);
  }
  const uint64_t g = u(p.rfob_cutoff_rad_s.raw());  // Q16
  d.rfob_alpha = ratio(g << 16, (f << 16) + g);
  d.watchdog_ticks = static_cast<uint32_t>(uint64_t{p.watchdog_timeout_us} * f / 1000000u);
  // 2 v_max [Q20 rad/s] x counts per rad / f, rounded up, + 2: counts per rad = cpr / (2 pi).
  {
    const uint64_t v2 = 2 * u(p.velocity_limit_rad_s.raw());       // Q20 rad/s
    const uint64_t num = v2 * uint64_t{p.encoder_counts_per_rev};  // Q20 counts x 2 pi / s
    const uint64_t den = (uint64_t{205887} * f) << 5;  // 2 pi 2^20 f (205887 = 2 pi 2^15)
    d.encoder_step_limit_counts = static_cast<uint32_t>((num + den - 1) / (den == 0 ? 1 : den)) + 2;
  }
  if (out != nullptr) *out = d;
  return all_ok;
}

}  // namespace ltp::joint
