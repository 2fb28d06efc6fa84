// The joint module's parameter block: defaults valid, every field's range enforced with its
// own error code, the previous block kept on rejection, and the byte form round-tripping.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cstring>
#include <functional>
#include <string>
#include <vector>

#include "ltp/joint/joint_module.hpp"

namespace {

using namespace ltp::joint;
using ltp::fx::Q16;
using ltp::fx::Q24;
using ltp::fx::Q30;

TEST(JointParameters, DefaultsAreValidAndFitTheProtocolBlock) {
  EXPECT_EQ(validate(JointParameters{}), ParameterError::kOk);
  EXPECT_LE(kParameterBlockBytes, 256u);
  DerivedConstants k{};
  EXPECT_TRUE(derive_constants(JointParameters{}, &k));
}

struct BadCase {
  std::string what;
  std::function<void(JointParameters&)> spoil;
  ParameterError expected;
};

std::vector<BadCase> bad_cases() {
  using E = ParameterError;
  return {
      {"tick rate below 1 kHz", [](JointParameters& p) { p.tick_rate_hz = 999; },
       E::k_tick_rate_hz},
      {"tick rate above 20 kHz", [](JointParameters& p) { p.tick_rate_hz = 20001; },
       E::k_tick_rate_hz},
      {"too few counts", [](JointParameters& p) { p.encoder_counts_per_rev = 15; },
       E::k_encoder_counts_per_rev},
      {"too many counts", [](JointParameters& p) { p.encoder_counts_per_rev = (1u << 26) + 1; },
       E::k_encoder_counts_per_rev},
      {"zero torque constant", [](JointParameters& p) { p.torque_constant_nm_a = Q24::zero(); },
       E::k_torque_constant_nm_a},
      {"negative gear", [](JointParameters& p) { p.gear_ratio = Q16::from_real(-19); },
       E::k_gear_ratio},
      {"zero torque limit", [](JointParameters& p) { p.torque_limit_nm = Q16::zero(); },
       E::k_torque_limit_nm},
      {"negative current limit", [](JointParameters& p) { p.current_limit_a = Q16::from_real(-1); },
       E::k_current_limit_a},
      {"fault below limit", [](JointParameters& p) { p.current_fault_a = Q16::from_real(0.5); },
       E::k_current_fault_a},
      {"zero velocity limit", [](JointParameters& p) { p.velocity_limit_rad_s = Q20::zero(); },
       E::k_velocity_limit_rad_s},
      {"min beyond range", [](JointParameters& p) { p.position_min_rad = Q24::from_real(-101); },
       E::k_position_min_rad},
      {"max below min", [](JointParameters& p) { p.position_max_rad = Q24::from_real(-3); },
       E::k_position_max_rad},
      {"bandwidth too high for the rate",
       [](JointParameters& p) { p.velocity_bandwidth_rad_s = Q16::from_real(2001); },
       E::k_velocity_bandwidth_rad_s},
      {"unknown friction model",
       [](JointParameters& p) { p.friction_model = static_cast<FrictionModel>(7); },
       E::k_friction_model},
      {"coulomb min below -limit",
       [](JointParameters& p) { p.sigmoid_coulomb_min_nm = Q16::from_real(-5); },
       E::k_sigmoid_coulomb_min_nm},
      {"coulomb max below min",
       [](JointParameters& p) { p.sigmoid_coulomb_max_nm = Q16::from_real(-0.5); },
       E::k_sigmoid_coulomb_max_nm},
      {"zero slope", [](JointParameters& p) { p.sigmoid_slope_s_rad = Q16::zero(); },
       E::k_sigmoid_slope_s_rad},
      {"negative width", [](JointParameters& p) { p.sigmoid_width_rad_s = Q20::from_real(-0.1); },
       E::k_sigmoid_width_rad_s},
      {"negative viscous c",
       [](JointParameters& p) { p.sigmoid_viscous_nms_rad = Q24::from_real(-0.1); },
       E::k_sigmoid_viscous_nms_rad},
      {"coulomb above limit", [](JointParameters& p) { p.coulomb_nm = Q16::from_real(4.5); },
       E::k_coulomb_nm},
      {"zero linear zone", [](JointParameters& p) { p.coulomb_linear_zone_rad_s = Q20::zero(); },
       E::k_coulomb_linear_zone_rad_s},
      {"negative viscous D", [](JointParameters& p) { p.viscous_nms_rad = Q24::from_real(-1e-3); },
       E::k_viscous_nms_rad},
      {"unknown friction dynamics",
       [](JointParameters& p) { p.friction_dynamics = static_cast<FrictionDynamics>(2); },
       E::k_friction_dynamics},
      {"presliding without a static model",
       [](JointParameters& p) {
         p.friction_dynamics = FrictionDynamics::kPresliding;
         p.friction_model = FrictionModel::kNone;
       },
       E::k_friction_dynamics},
      {"presliding on a zero Coulomb band",
       [](JointParameters& p) {
         p.friction_dynamics = FrictionDynamics::kPresliding;
         p.friction_model = FrictionModel::kCoulombViscous;
         p.coulomb_nm = Q16::zero();
       },
       E::k_friction_dynamics},
      {"stiffness below 1 Nm/rad",
       [](JointParameters& p) { p.presliding_stiffness_nm_rad = Q8::from_real(0.5); },
       E::k_presliding_stiffness_nm_rad},
      {"over 1000 Nm per encoder count",
       [](JointParameters& p) {
         p.encoder_counts_per_rev = 16;
         p.presliding_stiffness_nm_rad = Q8::from_real(3000.0);  // 1178 Nm per count
       },
       E::k_presliding_stiffness_nm_rad},
      {"negative stiction excess",
       [](JointParameters& p) { p.stiction_excess_nm = Q16::from_real(-0.1); },
       E::k_stiction_excess_nm},
      {"stiction excess above the limit",
       [](JointParameters& p) { p.stiction_excess_nm = Q16::from_real(4.5); },
       E::k_stiction_excess_nm},
      {"zero Stribeck velocity",
       [](JointParameters& p) { p.stribeck_velocity_rad_s = Q20::zero(); },
       E::k_stribeck_velocity_rad_s},
      {"epsilon above 1",
       [](JointParameters& p) { p.friction_feedforward_fraction = Q30::from_real(1.01); },
       E::k_friction_feedforward_fraction},
      {"motion on above limit",
       [](JointParameters& p) { p.motion_on_velocity_rad_s = Q20::from_real(7); },
       E::k_motion_on_velocity_rad_s},
      {"motion off above on",
       [](JointParameters& p) { p.motion_off_velocity_rad_s = Q20::from_real(0.03); },
       E::k_motion_off_velocity_rad_s},
      {"dither above f/4", [](JointParameters& p) { p.dither_frequency_mhz = 1000001; },
       E::k_dither_frequency_mhz},
      {"dither at 0 Hz", [](JointParameters& p) { p.dither_frequency_mhz = 0; },
       E::k_dither_frequency_mhz},
      {"negative dither fraction",
       [](JointParameters& p) { p.dither_fraction = Q30::from_real(-0.1); }, E::k_dither_fraction},
      {"unknown observer", [](JointParameters& p) { p.observer = static_cast<ObserverKind>(2); },
       E::k_observer},
      {"k1 above f", [](JointParameters& p) { p.kalman_k1_low_speed_per_s = Q12::from_real(4001); },
       E::k_kalman_k1_low_speed_per_s},
      {"k2 unstable",
       [](JointParameters& p) { p.kalman_k2_low_speed_per_s2 = Q12::from_real(54.772 * 4000 + 1); },
       E::k_kalman_k2_low_speed_per_s2},
      {"k1 high zero", [](JointParameters& p) { p.kalman_k1_high_speed_per_s = Q12::zero(); },
       E::k_kalman_k1_high_speed_per_s},
      {"k2 high zero", [](JointParameters& p) { p.kalman_k2_high_speed_per_s2 = Q12::zero(); },
       E::k_kalman_k2_high_speed_per_s2},
      {"switch velocity negative",
       [](JointParameters& p) { p.kalman_switch_velocity_rad_s = Q20::from_real(-1); },
       E::k_kalman_switch_velocity_rad_s},
      {"rfob cutoff above f",
       [](JointParameters& p) { p.rfob_cutoff_rad_s = Q16::from_real(4001); },
       E::k_rfob_cutoff_rad_s},
      {"negative kp", [](JointParameters& p) { p.kp_nm_rad = Q16::from_real(-1); }, E::k_kp_nm_rad},
      {"negative kd", [](JointParameters& p) { p.kd_nms_rad = Q16::from_real(-1); },
       E::k_kd_nms_rad},
      {"watchdog below a tick", [](JointParameters& p) { p.watchdog_timeout_us = 249; },
       E::k_watchdog_timeout_us},
      {"watchdog above 1 s", [](JointParameters& p) { p.watchdog_timeout_us = 1000001; },
       E::k_watchdog_timeout_us},
      {"negative stop damping",
       [](JointParameters& p) { p.safe_stop_damping_nms_rad = Q16::from_real(-1); },
       E::k_safe_stop_damping_nms_rad},
      {"stop limit above limit",
       [](JointParameters& p) { p.safe_stop_torque_limit_nm = Q16::from_real(5); },
       E::k_safe_stop_torque_limit_nm},
      {"torque wire step below Q16", [](JointParameters& p) { p.wire_torque_lsb_exponent = -17; },
       E::k_wire_torque_lsb_exponent},
      {"torque wire step above 1 Nm", [](JointParameters& p) { p.wire_torque_lsb_exponent = 1; },
       E::k_wire_torque_lsb_exponent},
      {"momentum wire step below Q24",
       [](JointParameters& p) { p.wire_momentum_lsb_exponent = -25; },
       E::k_wire_momentum_lsb_exponent},
      {"momentum wire range beyond Q24",
       [](JointParameters& p) { p.wire_momentum_lsb_exponent = -6; },
       E::k_wire_momentum_lsb_exponent},
      {"inertia minifloat below Q26", [](JointParameters& p) { p.wire_inertia_min_exponent = -18; },
       E::k_wire_inertia_min_exponent},
      {"inertia minifloat beyond Q26", [](JointParameters& p) { p.wire_inertia_min_exponent = -2; },
       E::k_wire_inertia_min_exponent},
  };
}

TEST(JointParameters, EveryBadFieldIsNamedByItsOwnErrorAndThePreviousBlockStays) {
  JointModule joint;
  JointParameters active;
  active.kp_nm_rad = Q16::from_real(12.5);  // something other than the default, to see it stay
  ASSERT_EQ(joint.load_parameters(active), ParameterError::kOk);
  std::array<bool, 64> covered{};
  for (const BadCase& bad : bad_cases()) {
    JointParameters p;
    bad.spoil(p);
    EXPECT_EQ(validate(p), bad.expected)
        << bad.what << ": got " << parameter_error_name(validate(p));
    EXPECT_EQ(joint.load_parameters(p), bad.expected) << bad.what;
    EXPECT_EQ(joint.parameters().kp_nm_rad, active.kp_nm_rad)
        << bad.what << " replaced the active block";
    covered[static_cast<size_t>(bad.expected)] = true;
    // The error's name is a field's name (a lower-case identifier), not a generic message.
    const std::string name = parameter_error_name(bad.expected);
    EXPECT_TRUE(!name.empty() && name.find_first_not_of("abcdefghijklmnopqrstuvwxyz0123456789_") ==
                                     std::string::npos)
        << bad.what << ": " << name;
  }
  // Every field with a range has a case (encoder_zero_counts accepts any value).
  for (size_t e = 1; e <= kParameterFieldCount; ++e) {
    const auto error = static_cast<ParameterError>(e);
    if (error == ParameterError::k_encoder_zero_counts) continue;
    EXPECT_TRUE(covered[e]) << "no bad case for " << parameter_error_name(error);
  }
}

TEST(JointParameters, LoadsOnlyWhileOffOrInSafeStop) {
  JointModule joint;
  HostCommand c;
  c.inertia_kgm2 = ltp::fx::Q<26>::from_real(0.01);
  ASSERT_EQ(joint.accept_host_command(c, 0), CommandError::kOk);
  joint.tick({0, Q16::zero(), 0});
  ASSERT_EQ(joint.request_mode(Mode::kPositionHold), ModeError::kOk);
  JointParameters p;
  p.kp_nm_rad = Q16::from_real(3);
  EXPECT_EQ(joint.load_parameters(p), ParameterError::kJointActive);
  EXPECT_NE(joint.parameters().kp_nm_rad, p.kp_nm_rad);
  ASSERT_EQ(joint.request_mode(Mode::kSafeStop), ModeError::kOk);
  EXPECT_EQ(joint.load_parameters(p), ParameterError::kOk);
  EXPECT_EQ(joint.parameters().kp_nm_rad, p.kp_nm_rad);
}

TEST(JointParameters, ByteFormRoundTripsAndRejectsDamage) {
  JointParameters p;
  p.tick_rate_hz = 8000;
  p.encoder_zero_counts = -123456;
  p.friction_model = FrictionModel::kCoulombViscous;
  p.observer = ObserverKind::kReactionForce;
  p.kd_nms_rad = Q16::from_real(1.25);
  std::array<uint8_t, 256> bytes{};
  const size_t n = serialize(p, bytes.data(), bytes.size());
  ASSERT_EQ(n, kParameterBlockBytes);
  EXPECT_EQ(bytes[0], kParameterFormatVersion);
  // Little-endian: tick rate 8000 = 0x1F40 is the first field.
  EXPECT_EQ(bytes[4], 0x40);
  EXPECT_EQ(bytes[5], 0x1F);
  JointParameters back;
  ASSERT_EQ(deserialize(bytes.data(), n, &back), ParameterError::kOk);
  std::array<uint8_t, 256> again{};
  ASSERT_EQ(serialize(back, again.data(), again.size()), n);
  EXPECT_EQ(std::memcmp(bytes.data(), again.data(), n), 0);
  EXPECT_EQ(back.encoder_zero_counts, -123456);
  EXPECT_EQ(back.observer, ObserverKind::kReactionForce);

  JointParameters untouched;
  untouched.kp_nm_rad = Q16::from_real(7);
  const JointParameters before = untouched;
  auto expect_rejected = [&](const uint8_t* b, size_t len, ParameterError e) {
    EXPECT_EQ(deserialize(b, len, &untouched), e);
    EXPECT_EQ(untouched.kp_nm_rad, before.kp_nm_rad);
  };
  expect_rejected(bytes.data(), n - 1, ParameterError::kWrongLength);
  expect_rejected(bytes.data(), n + 1, ParameterError::kWrongLength);
  expect_rejected(nullptr, n, ParameterError::kWrongLength);
  auto damaged = bytes;
  damaged[0] =
      kParameterFormatVersion - 1;  // a block of the previous version (an old flash record)
  expect_rejected(damaged.data(), n, ParameterError::kWrongVersion);
  damaged[0] = kParameterFormatVersion + 1;
  expect_rejected(damaged.data(), n, ParameterError::kWrongVersion);
  damaged = bytes;
  damaged[2] = 1;
  expect_rejected(damaged.data(), n, ParameterError::kWrongVersion);
  // A field out of range inside a well-formed block: its own error.
  damaged = bytes;
  damaged[4] = 0xFF;
  damaged[5] = 0xFF;
  damaged[6] = 0xFF;
  damaged[7] = 0xFF;
  expect_rejected(damaged.data(), n, ParameterError::k_tick_rate_hz);
  EXPECT_EQ(serialize(p, bytes.data(), n - 1), 0u);
}

TEST(JointParameters, ExtremeValidBlocksDeriveEveryConstant) {
  // Corners of the valid ranges: every derived factor must still be representable.
  for (uint32_t f : {1000u, 20000u}) {
    for (uint32_t counts : {16u, 1u << 26}) {
      // Presliding stiffness at both ends: 1 Nm/rad, and the most validate() allows for the
      // encoder (1000 Nm per count) or the format.
      const int64_t stiffest_raw =
          std::min<int64_t>(int64_t{1000} * 256 * counts / 7, ltp::fx::kRawMax);
      for (int64_t stiffness_raw : {int64_t{256}, stiffest_raw}) {
        JointParameters p;
        p.presliding_stiffness_nm_rad = Q8::from_raw(static_cast<int32_t>(stiffness_raw));
        p.stiction_excess_nm = p.torque_limit_nm;
        p.stribeck_velocity_rad_s = Q20::from_real(1e-4);
        p.tick_rate_hz = f;
        p.encoder_counts_per_rev = counts;
        p.gear_ratio = Q16::from_real(0.01);
        p.torque_constant_nm_a = Q24::from_raw(1);
        p.velocity_bandwidth_rad_s = Q16::from_raw(static_cast<int32_t>(f / 2 * 65536));
        p.coulomb_linear_zone_rad_s = Q20::from_real(1e-4);
        p.rfob_cutoff_rad_s = Q16::from_raw(static_cast<int32_t>(f * 65536));
        p.dither_frequency_mhz = f * 250;
        p.watchdog_timeout_us = 1000000;
        ASSERT_EQ(validate(p), ParameterError::kOk) << parameter_error_name(validate(p));
        DerivedConstants k{};
        EXPECT_TRUE(derive_constants(p, &k))
            << f << " Hz, " << counts << " counts, stiffness raw " << stiffness_raw;
      }
    }
  }
}

}  // namespace
