// The grip damping (host/grip_damping.hpp): Dtilde is raised while the estimate rings in the
// grip mode's band, not for an operator's slow push or for sensor noise on an unloaded joint,
// and falls back once the ringing stops; its settings are validated field by field.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

#include "ltp/host/admittance.hpp"
#include "ltp/host/grip_damping.hpp"
#include "test_support.hpp"

namespace ltp::host {
namespace {

constexpr double kDt = 1e-3;  // the host's 1 kHz cycle

GripDampingSettings on() {
  GripDampingSettings s;
  s.max_factor = kDefaultGripDampingMaxFactor;
  return s;
}

// Feeds every joint offset + amplitude sin(2 pi f t) for duration_s; returns the last factor.
double drive(GripDamping& g, int joints, double offset_nm, double amplitude_nm, double frequency_hz,
             double duration_s, double t0_s = 0.0) {
  VectorX tau(joints);
  double factor = 1.0;
  for (double t = t0_s; t < t0_s + duration_s; t += kDt) {
    tau.setConstant(offset_nm + amplitude_nm * std::sin(2.0 * std::numbers::pi * frequency_hz * t));
    factor = g.update(tau, kDt);
  }
  return factor;
}

TEST(GripDamping, ARingingEstimateRaisesTheDampingToItsLimit) {
  GripDamping g(on());
  g.reset(6);
  // A pure sinusoid well inside the band: r -> 1, the factor at its limit.
  EXPECT_NEAR(drive(g, 6, 0.0, 1.0, 4.0, 3.0), kDefaultGripDampingMaxFactor, 0.05);
  EXPECT_GT(g.ringing_ratio(), 0.95);
  // The demo's 1000 N/m grip rang at 2.3 Hz (docs/results.md), where the band's second-order
  // high-pass at 1.5 Hz passes 92 % of the amplitude: r about 0.9, the factor about 2.
  g.reset(6);
  const double factor = drive(g, 6, 0.0, 1.0, 2.3, 3.0);
  EXPECT_GT(g.ringing_ratio(), 0.87);
  EXPECT_LT(g.ringing_ratio(), 0.93);
  EXPECT_GT(factor, 1.8);
}

TEST(GripDamping, ASlowPushDoesNotRaiseIt) {
  GripDamping g(on());
  g.reset(6);
  // The operator's intent: a 0.3 Hz push of the same size, and a steady one.
  EXPECT_EQ(drive(g, 6, 0.0, 1.0, 0.3, 5.0), 1.0);
  EXPECT_LT(g.ringing_ratio(), 0.5);
  EXPECT_EQ(drive(g, 6, 2.0, 0.0, 0.0, 3.0, 5.0), 1.0);
}

TEST(GripDamping, RingingOnTopOfAPushCountsByItsShare) {
  GripDamping g(on());
  g.reset(3);
  // 0.3 Nm of ringing on a 2 Nm push: 15 % of the torque, well below the thresholds.
  VectorX tau(3);
  for (double t = 0; t < 4.0; t += kDt) {
    tau.setConstant(2.0 + 0.3 * std::sin(2.0 * std::numbers::pi * 2.3 * t));
    g.update(tau, kDt);
  }
  EXPECT_EQ(g.factor(), 1.0);
  EXPECT_LT(g.ringing_ratio(), 0.3);
}

TEST(GripDamping, JointsBelowTheFloorDoNotCount) {
  GripDampingSettings s = on();
  s.floor_nm = 0.05;
  GripDamping g(s);
  g.reset(4);
  // 0.02 Nm of 3 Hz "noise" on every joint: below the floor, no joint counted.
  EXPECT_EQ(drive(g, 4, 0.0, 0.02, 3.0, 3.0), 1.0);
  EXPECT_EQ(g.ringing_ratio(), 0.0);
}

TEST(GripDamping, TheDampingFallsBackOnceTheRingingStops) {
  GripDamping g(on());
  g.reset(2);
  drive(g, 2, 0.0, 1.0, 4.0, 3.0);
  ASSERT_GT(g.factor(), 2.9);
  // A slow push after the ring: the factor decays with release_s (3 s), not at once.
  const double after_1s = drive(g, 2, 1.0, 0.5, 0.2, 1.0, 3.0);
  EXPECT_GT(after_1s, 1.5);
  const double after_12s = drive(g, 2, 1.0, 0.5, 0.2, 11.0, 4.0);
  EXPECT_LT(after_12s, 1.05);
}

TEST(GripDamping, OffMeansOne) {
  GripDamping g;  // max_factor 1
  g.reset(3);
  EXPECT_EQ(drive(g, 3, 0.0, 1.0, 2.3, 2.0), 1.0);
}

TEST(GripDamping, BadSettingsAndInputsAreRefusedByName) {
  const auto message = [](GripDampingSettings s) {
    try {
      validate(s);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  GripDampingSettings s = on();
  s.max_factor = 0.5;
  EXPECT_NE(message(s).find("max_factor"), std::string::npos);
  s = on();
  s.band_high_hz = 1.0;  // below band_low_hz
  EXPECT_NE(message(s).find("band_high_hz"), std::string::npos);
  s = on();
  s.ratio_full = 0.5;  // below ratio_start
  EXPECT_NE(message(s).find("ratio_full"), std::string::npos);
  s = on();
  s.window_s = std::nan("");
  EXPECT_NE(message(s).find("window_s"), std::string::npos);
  EXPECT_EQ(message(on()), "");

  GripDamping g(on());
  g.reset(3);
  VectorX tau = VectorX::Zero(3);
  tau[1] = std::nan("");
  EXPECT_THROW(g.update(tau, kDt), std::invalid_argument);
  EXPECT_THROW(g.update(VectorX::Zero(2), kDt), std::invalid_argument);
  EXPECT_THROW(g.update(VectorX::Zero(3), 0.0), std::invalid_argument);
  EXPECT_EQ(g.factor(), 1.0);
}

// In the admittance: the damping in effect is the setting times the factor, and a ringing
// estimate makes the reference move less than with the damping fixed.
TEST(GripDamping, TheAdmittanceDampsWithTheFactor) {
  const Model model = test::load("yumi_arm/yumi_arm.yaml");
  const int n = model.actuated_joints();
  AdmittanceSettings fixed = AdmittanceSettings::defaults_for(model);
  EXPECT_EQ(fixed.grip_damping.max_factor, kDefaultGripDampingMaxFactor);  // ltpd's default
  fixed.grip_damping.max_factor = 1.0;
  fixed.wall_width_rad = 0.0;
  AdmittanceSettings adaptive = fixed;
  adaptive.grip_damping.max_factor = kDefaultGripDampingMaxFactor;
  AdmittanceController a_fixed(model, fixed), a_adaptive(model, adaptive);
  VectorX q = VectorX::Zero(n);
  a_fixed.reset(q, VectorX::Zero(n));
  a_adaptive.reset(q, VectorX::Zero(n));
  const MatrixX inertia = MatrixX::Identity(n, n) * 0.05;
  VectorX tau(n);
  double travel_fixed = 0.0, travel_adaptive = 0.0;
  for (double t = 0; t < 4.0; t += kDt) {
    tau.setConstant(0.5 * std::sin(2.0 * std::numbers::pi * 4.0 * t));
    a_fixed.step(inertia, tau, kDt);
    a_adaptive.step(inertia, tau, kDt);
    if (t > 2.0) {
      travel_fixed += std::abs(a_fixed.velocity_ref_rad_s()[0]) * kDt;
      travel_adaptive += std::abs(a_adaptive.velocity_ref_rad_s()[0]) * kDt;
    }
  }
  EXPECT_NEAR(a_adaptive.grip_damping_factor(), kDefaultGripDampingMaxFactor, 0.05);
  EXPECT_NEAR(a_adaptive.effective_damping_nms_per_rad()[0],
              kDefaultGripDampingMaxFactor * fixed.damping_nms_per_rad[0], 0.1);
  EXPECT_EQ(a_fixed.effective_damping_nms_per_rad()[0], fixed.damping_nms_per_rad[0]);
  EXPECT_LT(travel_adaptive, 0.8 * travel_fixed);
}

}  // namespace
}  // namespace ltp::host
