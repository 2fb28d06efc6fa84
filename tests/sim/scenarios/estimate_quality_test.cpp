// The estimate-quality figures the scenarios report: known signals give known ratios,
// correlations and slopes; the 5 % threshold leaves unloaded samples out.
#include "ltp/sim/app/estimate_quality.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <vector>

#include <gtest/gtest.h>

namespace ltp::sim::app {
namespace {

std::vector<double> sine(std::size_t n, double amplitude, double phase = 0.0) {
  std::vector<double> v(n);
  for (std::size_t k = 0; k < n; ++k) {
    v[k] = amplitude * std::sin(2.0 * std::numbers::pi * static_cast<double>(k) / 1000.0 + phase);
  }
  return v;
}

TEST(EstimateQuality, APerfectEstimateHasNoErrorAndCorrelationOne) {
  const auto t = sine(4000, 0.5);
  const JointEstimateQuality q = estimate_quality(t, t);
  EXPECT_DOUBLE_EQ(q.error_ratio, 0.0);
  EXPECT_NEAR(q.correlation, 1.0, 1e-12);
  EXPECT_NEAR(q.slope, 1.0, 1e-12);
}

TEST(EstimateQuality, AGainErrorShowsAsSlopeAndRatioWithFullCorrelation) {
  const auto t = sine(4000, 0.5);
  std::vector<double> h(t.size());
  for (std::size_t k = 0; k < t.size(); ++k) h[k] = 0.7 * t[k];
  const JointEstimateQuality q = estimate_quality(t, h);
  EXPECT_NEAR(q.error_ratio, 0.3, 1e-12);
  EXPECT_NEAR(q.correlation, 1.0, 1e-12);
  EXPECT_NEAR(q.slope, 0.7, 1e-12);
}

TEST(EstimateQuality, AQuarterPeriodLagIsUncorrelated) {
  const auto t = sine(4000, 0.5);
  const auto h = sine(4000, 0.5, -std::numbers::pi / 2.0);
  const JointEstimateQuality q = estimate_quality(t, h, 0.0);
  // (the few samples where the true torque is exactly 0 are left out even at threshold 0)
  EXPECT_NEAR(q.correlation, 0.0, 1e-3);
  EXPECT_NEAR(q.error_ratio, std::sqrt(2.0), 1e-3);  // |e^{-i pi/2} - 1| = sqrt(2)
}

TEST(EstimateQuality, SamplesBelowTheThresholdAreLeftOut) {
  // Half the samples at 1 Nm, half at 0.01 Nm (1 % of the peak) with a wildly wrong estimate:
  // only the loaded half counts.
  std::vector<double> t, h;
  for (int k = 0; k < 100; ++k) {
    t.push_back(k % 2 ? 1.0 : -1.0);
    h.push_back(k % 2 ? 1.0 : -1.0);
    t.push_back(0.01);
    h.push_back(5.0);
  }
  const JointEstimateQuality q = estimate_quality(t, h);
  EXPECT_EQ(q.samples, 100u);
  EXPECT_DOUBLE_EQ(q.error_ratio, 0.0);
  EXPECT_DOUBLE_EQ(q.true_rms_nm, 1.0);
}

TEST(EstimateQuality, NoLoadGivesNaNNotAPerfectScore) {
  const std::vector<double> zero(100, 0.0), hat(100, 0.3);
  const JointEstimateQuality q = estimate_quality(zero, hat);
  EXPECT_EQ(q.samples, 0u);
  EXPECT_TRUE(std::isnan(q.error_ratio));
  EXPECT_TRUE(std::isnan(q.correlation));
}

TEST(EstimateQuality, DifferentLengthsAreRefused) {
  EXPECT_THROW(estimate_quality({1.0, 2.0}, {1.0}), std::invalid_argument);
}

}  // namespace
}  // namespace ltp::sim::app
