// host/identify: the experiment's plan, the fits and the config writer, on synthetic data whose
// friction is known
// (the firmware-in-the-loop run against the plant is SimScenarios.IdentifyFindsTheWristsFriction).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "ltp/identify/config_update.hpp"
#include "ltp/identify/friction_identification.hpp"

namespace ltp::identify {
namespace {

// LuGre's steady-state friction (what the plant has): the Stribeck curve plus viscous.
double lugre(double v, double fc, double fs, double vs, double b) {
  const double x = v / vs;
  return std::copysign(fc + (fs - fc) * std::exp(-x * x), v) + b * v;
}

ExperimentSettings range(double lo, double hi) {
  ExperimentSettings s;
  s.range_min_rad = lo;
  s.range_max_rad = hi;
  return s;
}

TEST(FrictionPlan, StaysInsideTheRangeAtRestAtBothEndsAndCoversBothDirectionsAtEverySpeed) {
  const ExperimentSettings s = range(-0.3, 0.3);
  const JointPlan plan = plan_joint(2, 0.1, 3.0, 10.0, s);
  ASSERT_FALSE(plan.moves.empty());
  EXPECT_EQ(plan.joint, 2);
  int positive = 0, negative = 0;
  double slowest = 1e9, fastest = 0.0;
  for (const Move& m : plan.moves) {
    if (!m.measured) continue;
    (m.velocity_rad_s > 0 ? positive : negative)++;
    slowest = std::min(slowest, std::abs(m.velocity_rad_s));
    fastest = std::max(fastest, std::abs(m.velocity_rad_s));
    EXPECT_GE(m.steady_end_s - m.steady_start_s, s.min_steady_duration_s - 1e-9);
  }
  EXPECT_EQ(positive, s.speeds);
  EXPECT_EQ(negative, s.speeds);
  EXPECT_NEAR(slowest, s.min_speed_rad_s, 1e-12);
  EXPECT_NEAR(fastest, s.max_speed_rad_s, 1e-12);
  double max_speed = 0.0;
  for (double t = -0.5; t < plan.duration_s + 0.5; t += 0.001) {
    const PlanPoint p = sample_plan(plan, t);
    EXPECT_GE(p.q_rad, s.range_min_rad - 1e-9) << t;
    EXPECT_LE(p.q_rad, s.range_max_rad + 1e-9) << t;
    max_speed = std::max(max_speed, std::abs(p.qd_rad_s));
  }
  EXPECT_LE(max_speed, s.max_speed_rad_s + 1e-9);
  EXPECT_NEAR(sample_plan(plan, 0.0).q_rad, 0.1, 1e-12);
  EXPECT_NEAR(sample_plan(plan, plan.duration_s).q_rad, 0.1, 1e-9);
  EXPECT_EQ(sample_plan(plan, plan.duration_s).qd_rad_s, 0.0);
  // The waypoints are the plan, sampled.
  ASSERT_EQ(plan.waypoint_times_s.size(), plan.waypoint_positions_rad.size());
  for (std::size_t k = 0; k < plan.waypoint_times_s.size(); k += 37) {
    EXPECT_DOUBLE_EQ(plan.waypoint_positions_rad[k],
                     sample_plan(plan, plan.waypoint_times_s[k]).q_rad);
  }
}

TEST(FrictionPlan, TheJointsLimitsCapTheSpeedAndBadRangesAreNamed) {
  ExperimentSettings s = range(-1.0, 1.0);
  const JointPlan plan = plan_joint(0, 0.0, 0.4, 10.0, s);  // half of 0.4 rad/s at most
  for (const Move& m : plan.moves) EXPECT_LE(std::abs(m.velocity_rad_s), 0.2 + 1e-12);
  EXPECT_THROW(plan_joint(0, 2.0, 1.0, 10.0, s), IdentificationError);  // start outside
  EXPECT_THROW(plan_joint(0, 0.0, 1.0, 10.0, range(0.5, -0.5)), IdentificationError);
  EXPECT_THROW(plan_joint(0, 0.0, 1.0, 10.0, range(-1e-4, 1e-4)),
               IdentificationError);  // too short
  s.speeds = 1;
  EXPECT_THROW(plan_joint(0, 0.0, 1.0, 10.0, s), IdentificationError);
  try {
    plan_joint(4, 2.0, 1.0, 10.0, range(-1.0, 1.0));
  } catch (const IdentificationError& e) {
    EXPECT_NE(std::string(e.what()).find("joint 5"), std::string::npos) << e.what();
  }
}

// Points on LuGre's steady curve with a little noise, at the plan's speeds.
std::vector<FrictionPoint> lugre_points(double fc, double fs, double vs, double b, double noise_nm,
                                        bool symmetric = true) {
  std::mt19937 rng(7);
  std::normal_distribution<double> n(0.0, noise_nm);
  std::vector<FrictionPoint> pts;
  for (int k = 0; k < 10; ++k) {
    const double v = 0.005 * std::pow(100.0, k / 9.0);
    for (double sign : {1.0, -1.0}) {
      FrictionPoint p;
      p.velocity_rad_s = sign * v;
      p.friction_nm = lugre(sign * v, symmetric || sign > 0 ? fc : 0.8 * fc, fs, vs, b) + n(rng);
      pts.push_back(p);
    }
  }
  return pts;
}

TEST(FrictionFit, TheStribeckFitRecoversLuGresSteadyCurve) {
  const JointFrictionFit f = fit_joint(lugre_points(1.2, 1.68, 0.015, 0.8, 0.002));
  EXPECT_NEAR(f.coulomb_nm, 1.2, 0.01);
  EXPECT_NEAR(f.breakaway_nm, 1.68, 0.02);
  EXPECT_NEAR(f.viscous_nms_rad, 0.8, 0.01);
  EXPECT_NEAR(f.stribeck_velocity_rad_s, 0.015, 0.0015);
  EXPECT_LT(f.positive.stribeck.residual_rms_nm, 0.003);
  // Seed 001's Coulomb-viscous model above the Stribeck zone: the same sliding level.
  EXPECT_NEAR(f.positive.coulomb_viscous.coulomb_nm, 1.2, 0.02);
  EXPECT_NEAR(f.positive.coulomb_viscous.viscous_nms_rad, 0.8, 0.03);
  // The two-sigmoid band from the sliding levels.
  EXPECT_NEAR(f.coulomb_max_nm, 1.2, 0.01);
  EXPECT_NEAR(f.coulomb_min_nm, -1.2, 0.01);
  // Its curve through the points.
  for (double v : {-0.3, -0.01, 0.002, 0.05})
    EXPECT_NEAR(stribeck_torque_nm(f, v), lugre(v, 1.2, 1.68, 0.015, 0.8), 0.02) << v;
}

TEST(FrictionFit, AnAsymmetricJointGetsItsOwnLevelPerDirection) {
  const JointFrictionFit f = fit_joint(lugre_points(0.5, 0.7, 0.02, 0.1, 0.001, false));
  EXPECT_NEAR(f.coulomb_max_nm, 0.5, 0.01);
  EXPECT_NEAR(f.coulomb_min_nm, -0.4, 0.01);
}

TEST(FrictionFit, WithoutAStribeckExcessTheFitFindsNone) {
  const JointFrictionFit f = fit_joint(lugre_points(0.3, 0.3, 0.01, 0.2, 0.0005));
  EXPECT_NEAR(f.breakaway_nm, 0.3, 0.005);
  EXPECT_NEAR(f.coulomb_nm, 0.3, 0.005);
}

TEST(FrictionFit, TooFewPointsAreRefusedWithTheDirectionNamed) {
  std::vector<FrictionPoint> pts = lugre_points(1.0, 1.2, 0.01, 0.1, 0.0);
  pts.erase(std::remove_if(pts.begin(), pts.end(),
                           [](const FrictionPoint& p) { return p.velocity_rad_s < 0.0; }),
            pts.end());
  try {
    fit_joint(pts);
    FAIL() << "fitted a direction with no points";
  } catch (const IdentificationError& e) {
    EXPECT_NE(std::string(e.what()).find("negative"), std::string::npos) << e.what();
  }
}

// Samples of a plan run on an ideal joint whose friction is LuGre's steady curve, with the PD
// building up the static friction at the start of a move: the torque ramps at kp x v from
// rest until it reaches fs, then the joint slides.
std::vector<Sample> ideal_run(const JointPlan& plan, double kp, double fc, double fs, double vs,
                              double b, double noise_nm) {
  std::mt19937 rng(3);
  std::normal_distribution<double> n(0.0, noise_nm);
  std::vector<Sample> out;
  for (const Move& m : plan.moves) {
    const double end = m.steady_end_s + m.ramp_s;
    double torque_at_rest = 0.0;
    bool sliding = false;
    for (double t = m.start_time_s; t < end; t += 0.001) {
      const PlanPoint p = sample_plan(plan, t);
      Sample s;
      s.time_s = t;
      const double sign = m.velocity_rad_s > 0 ? 1.0 : -1.0;
      if (!sliding) {
        torque_at_rest += kp * std::abs(p.qd_rad_s) * 0.001;
        if (torque_at_rest >= fs) sliding = true;
        s.velocity_rad_s = 0.0;
        s.friction_nm = sign * std::min(torque_at_rest, fs) + n(rng);
      } else {
        s.velocity_rad_s = p.qd_rad_s;
        s.friction_nm = lugre(p.qd_rad_s == 0.0 ? sign * 1e-9 : p.qd_rad_s, fc, fs, vs, b) + n(rng);
      }
      out.push_back(s);
    }
  }
  return out;
}

TEST(FrictionPoints, AnIdealJointGivesItsCurveAndItsBreakaway) {
  const ExperimentSettings s = range(-0.3, 0.3);
  const JointPlan plan = plan_joint(0, 0.0, 3.0, 10.0, s);
  const std::vector<Sample> samples = ideal_run(plan, 2000.0, 1.2, 1.68, 0.015, 0.8, 0.01);
  int stuck = -1;
  const std::vector<FrictionPoint> pts = friction_points(plan, samples, s, &stuck);
  EXPECT_EQ(stuck, 0);
  EXPECT_EQ(static_cast<int>(pts.size()), 2 * s.speeds);
  const JointFrictionFit f = fit_joint(pts);
  EXPECT_NEAR(f.coulomb_nm, 1.2, 0.012);
  EXPECT_NEAR(f.viscous_nms_rad, 0.8, 0.04);
  const Breakaway b = breakaway_from_rest(plan, samples);
  EXPECT_EQ(b.positive_moves, 1);
  EXPECT_EQ(b.negative_moves, 1);
  EXPECT_NEAR(b.positive_nm, 1.68, 0.05);
  EXPECT_NEAR(b.negative_nm, 1.68, 0.05);
  EXPECT_NEAR(b.positive_speed_rad_s, s.min_speed_rad_s, 1e-12);
}

TEST(FrictionPoints, AMoveThatSticksAndSlipsGivesNoPoint) {
  const ExperimentSettings s = range(-0.3, 0.3);
  const JointPlan plan = plan_joint(0, 0.0, 3.0, 10.0, s);
  // A soft PD: at the slowest speeds it does not build the static friction up within the move.
  const std::vector<Sample> samples = ideal_run(plan, 20.0, 0.35, 0.49, 0.015, 0.15, 0.002);
  int stuck = 0;
  const std::vector<FrictionPoint> pts = friction_points(plan, samples, s, &stuck);
  EXPECT_GT(stuck, 0);
  EXPECT_EQ(static_cast<int>(pts.size()) + stuck, 2 * s.speeds);
  // The breakaway then comes from the slowest speed at which it did break away.
  const Breakaway b = breakaway_from_rest(plan, samples);
  EXPECT_GT(b.positive_speed_rad_s, s.min_speed_rad_s);
  EXPECT_NEAR(b.positive_nm, 0.49, 0.02);
}

// ltpd's way (the boards on their designed block): the friction is the board's steady model
// less its estimate of tau_ext. The steady model of a presliding two-sigmoid board: the band's
// edge in the direction of motion, the breakaway excess fading linearly to 0 at 2 v_s.
TEST(FrictionSample, TheDesignedBlocksModelLessTheEstimateIsTheFriction) {
  host::FrictionModel m;
  m.kind = host::FrictionModel::Kind::two_sigmoid;
  m.coulomb_min_nm = -0.3;
  m.coulomb_max_nm = 0.4;
  m.viscous_nm_s_rad = 0.1;
  m.presliding = host::FrictionModel::Presliding{3000.0, 0.5, 0.01};
  // centre 0.05, half band 0.35, excess 0.15 at rest.
  EXPECT_NEAR(m.steady_torque_nm(0.005), 0.05 + 0.35 + 0.15 * 0.75 + 0.0005, 1e-12);
  EXPECT_NEAR(m.steady_torque_nm(-0.005), 0.05 - 0.35 - 0.15 * 0.75 - 0.0005, 1e-12);
  EXPECT_NEAR(m.steady_torque_nm(0.5), 0.05 + 0.35 + 0.05, 1e-12);
  m.presliding.reset();
  EXPECT_DOUBLE_EQ(m.steady_torque_nm(0.5), m.torque_nm(0.5));

  const JointPlan plan = plan_joint(0, 0.0, 3.0, 10.0, range(-0.3, 0.3));
  const Move& first = plan.moves.front();
  const double t = 0.5 * (first.steady_start_s + first.steady_end_s);
  // Identification block (no model on the board): minus the estimate.
  EXPECT_DOUBLE_EQ(friction_sample(plan, nullptr, t, first.velocity_rad_s, -0.42).friction_nm,
                   0.42);
  // Designed block: the model at the measured velocity less the estimate.
  EXPECT_NEAR(friction_sample(plan, &m, t, 0.2, 0.03).friction_nm, m.steady_torque_nm(0.2) - 0.03,
              1e-12);
  // Stuck while the plan moves: the model taken in the plan's direction.
  EXPECT_NEAR(friction_sample(plan, &m, t, 0.0, 0.03).friction_nm,
              m.steady_torque_nm(std::copysign(1e-3, first.velocity_rad_s)) - 0.03, 1e-12);
  // At rest before the plan: no model term.
  EXPECT_DOUBLE_EQ(friction_sample(plan, &m, -1.0, 0.0, 0.03).friction_nm, -0.03);
}

TEST(Uncertainty, QpIsTwiceTheVarianceTimesTheCorrelationTime) {
  // Residuals as a first-order autoregression with a 20 ms correlation time, sampled at 1 ms.
  const ExperimentSettings s = range(-0.3, 0.3);
  const JointPlan plan = plan_joint(0, 0.0, 3.0, 10.0, s);
  std::vector<FrictionPoint> pts = lugre_points(1.0, 1.3, 0.015, 0.5, 0.0);
  const JointFrictionFit f = fit_joint(pts);
  std::mt19937 rng(11);
  std::normal_distribution<double> n(0.0, 1.0);
  const double tau_c = 0.02, dt = 0.001, sigma = 0.05, a = std::exp(-dt / tau_c);
  std::vector<Sample> samples;
  double x = 0.0;
  for (double t = 0.0; t < plan.duration_s; t += dt) {
    x = a * x + sigma * std::sqrt(1.0 - a * a) * n(rng);
    const PlanPoint p = sample_plan(plan, t);
    samples.push_back(
        {t, p.qd_rad_s, stribeck_torque_nm(f, p.qd_rad_s == 0.0 ? 1e-9 : p.qd_rad_s) + x});
  }
  const UncertaintyLevels u = uncertainty_levels(plan, samples, f, s, 0.02, dt);
  EXPECT_NEAR(u.moving.sigma_nm, sigma, 0.2 * sigma);
  EXPECT_NEAR(u.moving.correlation_time_s, tau_c, 0.3 * tau_c);
  EXPECT_NEAR(u.moving.process_noise_nm2_s, 2.0 * sigma * sigma * tau_c,
              0.5 * 2.0 * sigma * sigma * tau_c);
  EXPECT_GT(u.still.samples, 0);
  EXPECT_THROW(uncertainty_levels(plan, samples, f, s, 0.02, 0.0), IdentificationError);
}

}  // namespace
}  // namespace ltp::identify

// ---- writing the identified values into a config (config_update.hpp) ------------------------

namespace ltp::identify {
namespace {

const char* kConfig =
    "# a robot config\n"
    "joints:\n"
    "  shoulder:\n"
    "    gear_ratio: 100   # harmonic drive\n"
    "    friction: {model: two_sigmoid, coulomb_min_nm: -1.2, coulomb_max_nm: 1.2, "
    "sigmoid_slope_s_rad: 60.0, "
    "viscous_nm_s_rad: 0.8, presliding: {stiffness_nm_rad: 1.0e4, breakaway_nm: 1.68, "
    "stribeck_velocity_rad_s: 0.015}}\n"
    "  wrist:\n"
    "    # the wrist\n"
    "    friction: {model: coulomb_viscous, coulomb_nm: 0.2, linear_zone_rad_s: 0.01, "
    "viscous_nm_s_rad: 0.08}\n"
    "  elbow:\n"
    "    friction:\n"
    "      model: coulomb_viscous\n";

TEST(ConfigUpdate, OnlyTheJointsFrictionNumbersChangeCommentsStay) {
  FrictionUpdate u;
  u.coulomb_min_nm = -1.1;
  u.coulomb_max_nm = 1.15;
  u.viscous_nm_s_rad = 0.8123456;
  u.breakaway_nm = 1.6;
  std::vector<ChangedLine> changes;
  const std::string out = update_friction(kConfig, "shoulder", u, &changes);
  ASSERT_EQ(changes.size(), 1u);
  EXPECT_EQ(changes[0].line, 5);
  EXPECT_NE(out.find("coulomb_min_nm: -1.1,"), std::string::npos) << out;
  EXPECT_NE(out.find("coulomb_max_nm: 1.15,"), std::string::npos);
  EXPECT_NE(out.find("viscous_nm_s_rad: 0.8123,"), std::string::npos);  // four significant digits
  EXPECT_NE(out.find("breakaway_nm: 1.6,"), std::string::npos);
  EXPECT_NE(out.find("stribeck_velocity_rad_s: 0.015}"),
            std::string::npos);  // not identified: kept
  EXPECT_NE(out.find("# harmonic drive"), std::string::npos);
  EXPECT_NE(out.find("# the wrist"), std::string::npos);
  EXPECT_NE(out.find("coulomb_nm: 0.2,"), std::string::npos);  // the other joint untouched
  // Every other line is byte for byte the same.
  std::string a = kConfig, b = out;
  const std::string before = changes[0].before + "\n", after = changes[0].after + "\n";
  a.replace(a.find(before), before.size(), after);
  EXPECT_EQ(a, b);
  EXPECT_NE(describe_changes("robot.yaml", changes).find("robot.yaml:5\n-"), std::string::npos);
}

TEST(ConfigUpdate, WhatCannotBeWrittenIsRefusedWithTheJointNamed) {
  FrictionUpdate u;
  u.coulomb_nm = 0.3;
  EXPECT_NO_THROW(update_friction(kConfig, "wrist", u));
  auto refused = [&](const char* joint, const FrictionUpdate& update, const char* why) {
    try {
      update_friction(kConfig, joint, update);
      ADD_FAILURE() << joint << ": written";
    } catch (const ConfigUpdateError& e) {
      EXPECT_NE(std::string(e.what()).find(joint), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(why), std::string::npos) << e.what();
    }
  };
  refused("elbow", u, "one-line flow map");
  refused("knee", u, "not found");
  FrictionUpdate b;
  b.breakaway_nm = 0.3;
  refused("wrist", b, "no 'breakaway_nm'");
}

}  // namespace
}  // namespace ltp::identify
