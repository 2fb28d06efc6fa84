// How good the operator-torque estimate is, per joint, where the operator feels it: over the
// samples where the true hand torque on that joint, J^T F, is above a fraction (5 %) of its own
// peak magnitude, the RMS of the error tau_hat - tau_true over the RMS of tau_true, the
// correlation of tau_hat with tau_true, and the least-squares slope of tau_hat on tau_true (a
// gain error shows as a slope below 1 with a high correlation, a bias or lag as a low
// correlation). Samples where the hand barely loads the joint are left out so that a joint the
// operator does not push does not count as perfectly estimated, nor as infinitely wrong.
#pragma once

#include <cstddef>
#include <vector>

namespace ltp::sim::app {

struct JointEstimateQuality {
  std::size_t samples = 0;    // samples above the threshold
  double true_rms_nm = 0.0;   // RMS of tau_true over those samples
  double error_rms_nm = 0.0;  // RMS of tau_hat - tau_true over those samples
  double error_ratio = 0.0;   // error_rms / true_rms (NaN with no samples)
  double correlation = 0.0;   // Pearson correlation of tau_hat with tau_true (NaN if undefined)
  double slope = 0.0;         // least-squares slope of tau_hat on tau_true (NaN if undefined)
};

inline constexpr double kEstimateThresholdFraction = 0.05;

// tau_true and tau_hat: one joint's samples, the same length (throws std::invalid_argument
// otherwise).
JointEstimateQuality estimate_quality(const std::vector<double>& tau_true_nm,
                                      const std::vector<double>& tau_hat_nm,
                                      double threshold_fraction = kEstimateThresholdFraction);

}  // namespace ltp::sim::app
