// LuGre friction: the Stribeck curve in steady sliding, breakaway above sliding, the
// presliding spring, and what dither does to the torque needed to start a joint.
#include <algorithm>
#include <cmath>
#include <iostream>
#include <memory>
#include <numbers>

#include <gtest/gtest.h>

#include "ltp/sim/plant/lugre_friction.hpp"
#include "ltp/sim/plant/plant.hpp"
#include "plant_fixtures.hpp"

namespace ltp::sim {
namespace {

using test::harmonic_drive_friction;
using test::PlanarChainModel;

TEST(LuGreFriction, SteadySlidingFollowsTheStribeckCurve) {
  const LuGreParameters p = harmonic_drive_friction();
  for (double v : {-0.5, -0.02, -0.005, 0.001, 0.01, 0.03, 0.2, 1.0}) {
    LuGreFriction friction(p);
    // 2 s at 10 kHz: many bristle time constants even at 1 mrad/s.
    for (int i = 0; i < 20000; ++i) friction.step_at_velocity(v, 1e-4);
    const double expected =
        (v > 0 ? 1.0 : -1.0) * (p.coulomb_nm + (p.stiction_nm - p.coulomb_nm) *
                                                   std::exp(-(v / p.stribeck_velocity_rad_s) *
                                                            (v / p.stribeck_velocity_rad_s))) +
        p.viscous_nms_rad * v;
    EXPECT_NEAR(friction.torque_nm(), expected, 1e-6 * std::abs(expected)) << "v = " << v;
    EXPECT_NEAR(friction.steady_state_torque_nm(v), expected, 1e-12);
  }
}

TEST(LuGreFriction, StaysBoundedForStepsFarBeyondTheExplicitLimit) {
  // Explicit Euler on these bristles diverges above about 2 g / (sigma0 |v|) = 0.2 ms at
  // 1 rad/s; the implicit update must stay within the sliding friction at 10 ms steps.
  LuGreFriction friction(harmonic_drive_friction());
  for (int i = 0; i < 1000; ++i) {
    friction.step_at_velocity(i % 2 == 0 ? 1.0 : -1.0, 1e-2);
    EXPECT_LE(
        std::abs(friction.bristle_deflection_rad()),
        harmonic_drive_friction().stiction_nm / harmonic_drive_friction().bristle_stiffness_nm_rad);
  }
}

TEST(LuGreFriction, RejectsUnphysicalParameters) {
  LuGreParameters stiction_below_coulomb = harmonic_drive_friction();
  stiction_below_coulomb.stiction_nm = 0.5;
  EXPECT_THROW(LuGreFriction{stiction_below_coulomb}, std::invalid_argument);
  LuGreParameters no_stiffness = harmonic_drive_friction();
  no_stiffness.bristle_stiffness_nm_rad = 0.0;
  EXPECT_THROW(LuGreFriction{no_stiffness}, std::invalid_argument);
  LuGreParameters nan_velocity = harmonic_drive_friction();
  nan_velocity.stribeck_velocity_rad_s = std::nan("");
  EXPECT_THROW(LuGreFriction{nan_velocity}, std::invalid_argument);
  try {
    LuGreFriction{stiction_below_coulomb};
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("stiction_nm"), std::string::npos) << e.what();
  }
}

// One horizontal link (no gravity: a joint with a vertical axis), 0.3 m long, 1 kg at the tip.
// The operator pushes at the tip with a force ramp (hand in force-profile mode), so the
// operator's torque is 0.3 m times the force; the motor adds dither if asked.
constexpr double kLever_m = 0.3;

struct StartResult {
  double operator_torque_nm;  // the ramp's torque when the joint had clearly started
  double time_s;
};

StartResult torque_to_start(double ramp_nm_s, double dither_amplitude_nm, double dither_hz) {
  auto model = std::make_shared<PlanarChainModel>(std::vector<double>{kLever_m},
                                                  std::vector<double>{1.0}, 0.0);
  PlantParameters p = test::plant_with_joints(1, harmonic_drive_friction());
  OperatorHandParameters hand;
  hand.grasp = AttachmentPoint{0, model->tip(0)};
  hand.mode = OperatorHandParameters::Mode::force_profile;
  const double end_s = 10.0;
  hand.waypoints = {TimedVector{0.0, Eigen::Vector3d::Zero()},
                    TimedVector{end_s, Eigen::Vector3d(0.0, ramp_nm_s * end_s / kLever_m, 0.0)}};
  p.hand = hand;
  Plant plant(model, p, Eigen::VectorXd::Zero(1));
  const double joint_torque_per_amp = 0.05 * 100.0;
  while (plant.time_s() < end_s) {
    const double phase = plant.time_s() * dither_hz;
    const double square = (phase - std::floor(phase)) < 0.5 ? 1.0 : -1.0;
    plant.command_current_a(0, dither_amplitude_nm * square / joint_torque_per_amp);
    plant.step();
    // Started: moved 5 mrad, far beyond the presliding range (Fs / sigma0 = 0.14 mrad).
    if (std::abs(plant.position()[0]) > 5e-3) {
      return {plant.hand_torque_nm()[0], plant.time_s()};
    }
  }
  return {std::nan(""), end_s};
}

TEST(PlantFriction, BreakawayTorqueExceedsSlidingTorque) {
  const LuGreParameters f = harmonic_drive_friction();
  const StartResult start = torque_to_start(0.5, 0.0, 0.0);
  ASSERT_TRUE(std::isfinite(start.operator_torque_nm));
  std::cout << "breakaway at a 0.5 Nm/s ramp: " << start.operator_torque_nm << " Nm\n";
  EXPECT_GT(start.operator_torque_nm, 0.95 * f.stiction_nm);
  EXPECT_LT(start.operator_torque_nm, 1.1 * f.stiction_nm);

  // Sliding: hold a torque between Fc and Fs on a joint that already moves; it keeps sliding,
  // at the speed where g(v) + sigma2 v equals the torque.
  auto model = std::make_shared<PlanarChainModel>(std::vector<double>{kLever_m},
                                                  std::vector<double>{1.0}, 0.0);
  Plant plant(model, test::plant_with_joints(1, f), Eigen::VectorXd::Zero(1));
  const double hold_nm = 1.2 * f.coulomb_nm;
  for (int i = 0; i < 2000; ++i) {  // a 0.2 s kick past breakaway
    plant.command_current_a(0, 2.0 * f.stiction_nm / 5.0);
    plant.step();
  }
  for (int i = 0; i < 30000; ++i) {
    plant.command_current_a(0, hold_nm / 5.0);
    plant.step();
  }
  const double v = plant.velocity()[0];
  const double sliding_nm = plant.friction_torque_nm()[0];
  std::cout << "sliding at " << v << " rad/s: friction " << sliding_nm << " Nm\n";
  EXPECT_NEAR(sliding_nm, hold_nm, 1e-3);
  EXPECT_NEAR(v, (hold_nm - f.coulomb_nm) / f.viscous_nms_rad, 0.01);
  // Sliding slowly needs little more than Fc; starting needed about Fs.
  EXPECT_GT(start.operator_torque_nm, 1.3 * f.coulomb_nm);
}

TEST(PlantFriction, PresildingBehavesAsABristleSpring) {
  // LuGre's presliding is a spring with a plastic part, not a pure spring: while the bristles
  // load, dz/dq = 1 - sigma0 z sgn(v) / g(v), so the joint moves more than z = tau / sigma0;
  // unloading moves it back by less. For slow (v << vs, g = Fs) monotone loading to tau the
  // joint travels -(Fs / sigma0) ln(1 - tau / Fs), unloading to zero travels
  // (Fs / sigma0) ln(1 + tau / Fs) back, and the difference stays (the model's known drift
  // under sub-breakaway loads, Dupont et al. 2002). The load is ramped so that the joint is
  // quasi-static and no overshoot adds to it.
  const LuGreParameters f = harmonic_drive_friction();
  auto model = std::make_shared<PlanarChainModel>(std::vector<double>{kLever_m},
                                                  std::vector<double>{1.0}, 0.0);
  Plant plant(model, test::plant_with_joints(1, f), Eigen::VectorXd::Zero(1));
  const double push_nm = 0.3 * f.coulomb_nm;
  const double torque_per_a = 5.0;  // the fixture's motor at the joint
  const int ramp_steps = 5000;      // 0.5 s
  for (int i = 0; i < 2 * ramp_steps; ++i) {
    const double ramp = std::min(1.0, static_cast<double>(i + 1) / ramp_steps);
    plant.command_current_a(0, ramp * push_nm / torque_per_a);
    plant.step();
  }
  const double deflection_rad = plant.position()[0];
  const double loaded_rad =
      -(f.stiction_nm / f.bristle_stiffness_nm_rad) * std::log(1.0 - push_nm / f.stiction_nm);
  EXPECT_NEAR(deflection_rad, loaded_rad, 0.03 * loaded_rad);
  // More than the pure spring tau / sigma0 (the plastic part), and at rest on the bristles.
  EXPECT_GT(deflection_rad, 1.05 * push_nm / f.bristle_stiffness_nm_rad);
  EXPECT_LT(std::abs(plant.velocity()[0]), 1e-6);
  for (int i = 0; i < 2 * ramp_steps; ++i) {
    const double ramp = std::max(0.0, 1.0 - static_cast<double>(i + 1) / ramp_steps);
    plant.command_current_a(0, ramp * push_nm / torque_per_a);
    plant.step();
  }
  const double unloaded_rad =
      (f.stiction_nm / f.bristle_stiffness_nm_rad) * std::log(1.0 + push_nm / f.stiction_nm);
  const double residual_rad = plant.position()[0];
  EXPECT_NEAR(residual_rad, loaded_rad - unloaded_rad, 0.1 * (loaded_rad - unloaded_rad));
  // Released, it springs back: most of the deflection was elastic.
  EXPECT_LT(residual_rad, 0.25 * deflection_rad);
  EXPECT_GT(residual_rad, 0.0);
}

TEST(PlantFriction, DitherLowersTheTorqueNeededToStart) {
  // The paper's dither: a 15 Hz square wave of 20 % of the modelled friction while still.
  const LuGreParameters f = harmonic_drive_friction();
  const StartResult plain = torque_to_start(0.5, 0.0, 15.0);
  const StartResult dithered = torque_to_start(0.5, 0.2 * f.stiction_nm, 15.0);
  const StartResult strong = torque_to_start(0.5, 0.5 * f.stiction_nm, 15.0);
  ASSERT_TRUE(std::isfinite(plain.operator_torque_nm));
  ASSERT_TRUE(std::isfinite(dithered.operator_torque_nm));
  ASSERT_TRUE(std::isfinite(strong.operator_torque_nm));
  std::cout << "operator torque to start: no dither " << plain.operator_torque_nm
            << " Nm, dither 20 % of Fs " << dithered.operator_torque_nm << " Nm ("
            << 100.0 * (1.0 - dithered.operator_torque_nm / plain.operator_torque_nm)
            << " % less), dither 50 % of Fs " << strong.operator_torque_nm << " Nm ("
            << 100.0 * (1.0 - strong.operator_torque_nm / plain.operator_torque_nm) << " % less)\n";
  EXPECT_LT(dithered.operator_torque_nm, 0.9 * plain.operator_torque_nm);
  EXPECT_LT(strong.operator_torque_nm, dithered.operator_torque_nm);
}

}  // namespace
}  // namespace ltp::sim
