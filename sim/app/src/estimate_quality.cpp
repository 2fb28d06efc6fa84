#include "ltp/sim/app/estimate_quality.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace ltp::sim::app {

JointEstimateQuality estimate_quality(const std::vector<double>& tau_true_nm,
                                      const std::vector<double>& tau_hat_nm,
                                      double threshold_fraction) {
  if (tau_true_nm.size() != tau_hat_nm.size()) {
    throw std::invalid_argument("estimate_quality: tau_true and tau_hat have different lengths");
  }
  constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  JointEstimateQuality q;
  q.error_ratio = q.correlation = q.slope = kNaN;
  double peak = 0.0;
  for (double t : tau_true_nm) peak = std::max(peak, std::abs(t));
  if (!(peak > 0.0)) return q;
  const double threshold = threshold_fraction * peak;
  // Sums for the RMS values, then the centred moments for correlation and slope.
  double sum_t = 0.0, sum_h = 0.0, sum_tt = 0.0, sum_ee = 0.0;
  std::size_t n = 0;
  for (std::size_t k = 0; k < tau_true_nm.size(); ++k) {
    const double t = tau_true_nm[k];
    if (std::abs(t) <= threshold) continue;
    const double e = tau_hat_nm[k] - t;
    sum_t += t;
    sum_h += tau_hat_nm[k];
    sum_tt += t * t;
    sum_ee += e * e;
    ++n;
  }
  q.samples = n;
  if (n == 0) return q;
  const double count = static_cast<double>(n);
  q.true_rms_nm = std::sqrt(sum_tt / count);
  q.error_rms_nm = std::sqrt(sum_ee / count);
  q.error_ratio = q.error_rms_nm / q.true_rms_nm;
  const double mean_t = sum_t / count, mean_h = sum_h / count;
  double ctt = 0.0, chh = 0.0, cth = 0.0;
  for (std::size_t k = 0; k < tau_true_nm.size(); ++k) {
    const double t = tau_true_nm[k];
    if (std::abs(t) <= threshold) continue;
    const double dt = t - mean_t, dh = tau_hat_nm[k] - mean_h;
    ctt += dt * dt;
    chh += dh * dh;
    cth += dt * dh;
  }
  if (ctt > 0.0) q.slope = cth / ctt;
  if (ctt > 0.0 && chh > 0.0) q.correlation = cth / std::sqrt(ctt * chh);
  return q;
}

}  // namespace ltp::sim::app
