#include "ltp/joint/derived_constants.hpp"

namespace ltp::joint {

namespace {

// 2 pi * 2^60, rounded.
constexpr uint64_t kTwoPiQ60 = 7244019458077122842ull;

constexpr uint64_t u(int32_t positive_raw) { return static_cast<uint64_t>(positive_raw); }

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
      d.coulomb_friction_nm = Q16::from_raw(static_cast<int32_t>((int64_t{d.sigmoid_delta_nm.raw()} + 1) >> 1));
      break;
    case FrictionModel::kCoulombViscous: d.coulomb_friction_nm = p.coulomb_nm; break;
    case FrictionModel::kNone: d.coulomb_friction_nm = Q16::zero(); break;
  }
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
  if (out != nullptr) *out = d;
  return all_ok;
}

}  // namespace ltp::joint
