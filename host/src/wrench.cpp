#include "ltp/host/wrench.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace ltp::host {

WrenchEstimator::WrenchEstimator(const Model& model, const WrenchSettings& settings)
    : floating_(model.base_coordinates > 0), joints_(model.actuated_joints()), settings_(settings) {
  if (!std::isfinite(settings.singular_value_threshold) ||
      settings.singular_value_threshold < 0.0) {
    throw std::invalid_argument("WrenchSettings.singular_value_threshold must be finite and >= 0");
  }
  if (!std::isfinite(settings.max_damping) || settings.max_damping < 0.0) {
    throw std::invalid_argument("WrenchSettings.max_damping must be finite and >= 0");
  }
  gramn_.setZero(joints_, joints_);
  solved_.setZero(joints_);
  // Size the decompositions' storage once, here, not in the cycle.
  eigen6_.compute(Matrix6::Identity(), Eigen::EigenvaluesOnly);
  ldlt6_.compute(Matrix6::Identity());
  const MatrixX identity = MatrixX::Identity(joints_, joints_);
  eigenn_.compute(identity, Eigen::EigenvaluesOnly);
  ldltn_.compute(identity);
}

// Implements seed 001 eq. (6) (docs/equations.md).
const Vector6& WrenchEstimator::estimate(const Data& data, const VectorX& tau_ext_hat_nm) {
  if (floating_) return estimate_from(data.Jg, tau_ext_hat_nm);
  return estimate_from(data.J, tau_ext_hat_nm);
}

const Vector6& WrenchEstimator::estimate_from(const Jacobian& jacobian,
                                              const VectorX& tau_ext_hat_nm) {
  const int n = joints_;
  if (jacobian.cols() != n || tau_ext_hat_nm.size() != n) {
    throw std::invalid_argument("WrenchEstimator: the Jacobian needs " + std::to_string(n) +
                                " columns and tau_ext_hat " + std::to_string(n) + " entries");
  }
  if (!tau_ext_hat_nm.allFinite() || !jacobian.allFinite()) {
    throw std::invalid_argument("WrenchEstimator: tau_ext_hat and the Jacobian must be finite");
  }
  const double threshold = settings_.singular_value_threshold;
  auto damping_squared = [&](double smallest_eigenvalue) {
    const double s = std::sqrt(std::max(0.0, smallest_eigenvalue));
    smallest_singular_value_ = s;
    if (s >= threshold || threshold <= 0.0) return 0.0;
    const double r = s / threshold;
    return settings_.max_damping * settings_.max_damping * (1.0 - r * r);
  };
  if (n >= 6) {
    // F = (J J^T + lambda^2 I)^-1 J tau
    gram6_.noalias() = jacobian * jacobian.transpose();
    eigen6_.compute(gram6_, Eigen::EigenvaluesOnly);
    const double l2 = damping_squared(eigen6_.eigenvalues()[0]);
    damping_ = std::sqrt(l2);
    gram6_.diagonal().array() += l2;
    ldlt6_.compute(gram6_);
    wrench_.noalias() = jacobian * tau_ext_hat_nm;
    ldlt6_.solveInPlace(wrench_);
  } else {
    // F = J (J^T J + lambda^2 I)^-1 tau
    gramn_.noalias() = jacobian.transpose() * jacobian;
    eigenn_.compute(gramn_, Eigen::EigenvaluesOnly);
    const double l2 = damping_squared(eigenn_.eigenvalues()[0]);
    damping_ = std::sqrt(l2);
    gramn_.diagonal().array() += l2;
    ldltn_.compute(gramn_);
    solved_ = tau_ext_hat_nm;
    ldltn_.solveInPlace(solved_);
    wrench_.noalias() = jacobian * solved_;
  }
  return wrench_;
}

}  // namespace ltp::host
