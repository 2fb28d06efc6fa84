// Motors (limit, current loop, torque) and the joint board's sensors (current ADC, encoder).
#include <cmath>
#include <numbers>
#include <vector>

#include <gtest/gtest.h>

#include "ltp/sim/plant/motor.hpp"
#include "ltp/sim/plant/noise.hpp"
#include "ltp/sim/plant/sensors.hpp"

namespace ltp::sim {
namespace {

MotorParameters motor_parameters(double time_constant_s) {
  return MotorParameters{0.05, 100.0, 2.0, time_constant_s, 1.0e-5};
}

TEST(Motor, JointTorqueIsGearTimesTorqueConstantTimesCurrent) {
  Motor motor(motor_parameters(0.0));
  motor.command_current_a(1.5);
  motor.advance(1e-4);
  EXPECT_DOUBLE_EQ(motor.joint_torque_nm(), 100.0 * 0.05 * 1.5);
  EXPECT_DOUBLE_EQ(motor.reflected_inertia_kgm2(), 100.0 * 100.0 * 1.0e-5);
}

TEST(Motor, ClampsTheCommandToTheCurrentLimit) {
  Motor motor(motor_parameters(0.0));
  motor.command_current_a(7.0);
  motor.advance(1e-4);
  EXPECT_DOUBLE_EQ(motor.current_a(), 2.0);
  motor.command_current_a(-7.0);
  motor.advance(1e-4);
  EXPECT_DOUBLE_EQ(motor.current_a(), -2.0);
}

TEST(Motor, CurrentLoopRisesAsAFirstOrderLag) {
  const double tau_s = 5e-4;
  Motor motor(motor_parameters(tau_s));
  motor.command_current_a(1.0);
  for (int i = 0; i < 5; ++i) motor.advance(1e-4);  // one time constant
  EXPECT_NEAR(motor.current_a(), 1.0 - std::exp(-1.0), 1e-12);
  for (int i = 0; i < 95; ++i) motor.advance(1e-4);  // 20 time constants
  EXPECT_NEAR(motor.current_a(), 1.0, 1e-8);
}

TEST(Motor, RejectsANonFiniteCommandAndKeepsThePreviousOne) {
  Motor motor(motor_parameters(0.0));
  motor.command_current_a(0.5);
  EXPECT_THROW(motor.command_current_a(std::nan("")), std::invalid_argument);
  EXPECT_THROW(motor.command_current_a(INFINITY), std::invalid_argument);
  EXPECT_DOUBLE_EQ(motor.commanded_current_a(), 0.5);
  MotorParameters bad = motor_parameters(0.0);
  bad.gear_ratio = -1.0;
  EXPECT_THROW(Motor{bad}, std::invalid_argument);
}

TEST(CurrentSensor, QuantisesToTheNearestCountAndClipsAtFullScale) {
  CurrentSensor sensor(CurrentSensorParameters{0.01, 0.0, 100}, 1, 0);
  EXPECT_EQ(sensor.sample_counts(0.0), 0);
  EXPECT_EQ(sensor.sample_counts(0.014), 1);
  EXPECT_EQ(sensor.sample_counts(0.016), 2);
  EXPECT_EQ(sensor.sample_counts(-0.016), -2);
  EXPECT_EQ(sensor.sample_counts(5.0), 100);
  EXPECT_EQ(sensor.sample_counts(-5.0), -100);
  EXPECT_DOUBLE_EQ(sensor.counts_to_current_a(-2), -0.02);
}

TEST(CurrentSensor, NoiseHasTheConfiguredSpreadAndDependsOnlyOnTheSeed) {
  const CurrentSensorParameters parameters{1e-3, 0.02, 8191};
  CurrentSensor a(parameters, 42, 3);
  CurrentSensor b(parameters, 42, 3);
  CurrentSensor other_seed(parameters, 43, 3);
  const int n = 20000;
  double sum = 0.0, sum_sq = 0.0;
  int differing = 0;
  for (int i = 0; i < n; ++i) {
    const int32_t ca = a.sample_counts(0.5);
    EXPECT_EQ(ca, b.sample_counts(0.5));
    if (ca != other_seed.sample_counts(0.5)) ++differing;
    const double error_a = a.counts_to_current_a(ca) - 0.5;
    sum += error_a;
    sum_sq += error_a * error_a;
  }
  const double mean = sum / n;
  const double stddev = std::sqrt(sum_sq / n - mean * mean);
  // Quantisation adds lsb^2 / 12 to the variance: negligible against 20 mA.
  EXPECT_NEAR(stddev, 0.02, 0.02 * 0.03);
  EXPECT_NEAR(mean, 0.0, 4.0 * 0.02 / std::sqrt(n));
  EXPECT_GT(differing, n * 9 / 10);
}

TEST(NoiseSource, GaussianHasUnitVarianceAndNoNaN) {
  NoiseSource noise(7, 0);
  double sum_sq = 0.0;
  int beyond_3_sigma = 0;
  const int n = 100000;
  for (int i = 0; i < n; ++i) {
    const double x = noise.gaussian();
    ASSERT_TRUE(std::isfinite(x));
    sum_sq += x * x;
    if (std::abs(x) > 3.0) ++beyond_3_sigma;
  }
  EXPECT_NEAR(sum_sq / n, 1.0, 0.02);
  // 0.27 % of a normal distribution lies beyond 3 sigma.
  EXPECT_NEAR(beyond_3_sigma, 0.0027 * n, 60);
}

TEST(Encoder, CountsTurnsAndTheCountWithinTheTurn) {
  const Encoder encoder(EncoderParameters{4096});
  const double turn = 2.0 * std::numbers::pi;
  EncoderReading r = encoder.read(2.5 * turn);
  EXPECT_EQ(r.total_counts, 10240);
  EXPECT_EQ(r.turns, 2);
  EXPECT_EQ(r.count_in_turn, 2048);
  // Floor, like a counter: just below zero is count -1, in the previous turn.
  r = encoder.read(-1e-9);
  EXPECT_EQ(r.total_counts, -1);
  EXPECT_EQ(r.turns, -1);
  EXPECT_EQ(r.count_in_turn, 4095);
  r = encoder.read(-1.25 * turn);
  EXPECT_EQ(r.total_counts, -5120);
  EXPECT_EQ(r.turns, -2);
  EXPECT_EQ(r.count_in_turn, 3072);
  // One count is 2 pi / 4096: the quantisation step.
  EXPECT_EQ(encoder.read(turn / 4096.0 * 0.999).total_counts, 0);
  EXPECT_EQ(encoder.read(turn / 4096.0 * 1.001).total_counts, 1);
  EXPECT_NEAR(encoder.counts_to_angle_rad(10240), 2.5 * turn, 1e-12);
}

TEST(Encoder, RejectsAnglesItCannotCount) {
  const Encoder encoder(EncoderParameters{int64_t{1} << 40});
  EXPECT_THROW(encoder.read(std::nan("")), std::invalid_argument);
  EXPECT_THROW(encoder.read(1e12), std::invalid_argument);
  EXPECT_NO_THROW(encoder.read(1e5));
  EXPECT_THROW(Encoder{EncoderParameters{0}}, std::invalid_argument);
}

}  // namespace
}  // namespace ltp::sim
