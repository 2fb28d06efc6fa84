// End-effector wrench from the estimated joint torques.
//
// With F the wrench the environment (the operator's hand) applies at the end effector, stacked
// force first then moment (the order of the Jacobian's rows), in the base frame at the end
// effector frame's origin, the joints feel
//
//   fixed base:         tau_ext = J^T F                            (J = data.J)
//   free-floating base: tau_ext = J_g^T F,  J_g = J_m - J_b H_b^-1 H_bm   (seed 001 eq. 6)
//
// (seed 001 writes tau_ext = -J_g^T F_e with F_e the force the robot exerts; F here is the one
// applied to the robot, F = -F_e). The estimate inverts J^T (or J_g^T) by damped least squares
//
//   F = J (J^T J + lambda^2 I)^-1 tau  =  (J J^T + lambda^2 I)^-1 J tau
//
// which is the pseudo-inverse solution (exact for a wrench in the range of J, i.e. whenever
// the joints can feel it) for lambda = 0. The damping grows only near a singularity
// (Nakamura / Maciejewski): with s the smallest of the min(6, n) singular values of J,
//
//   lambda^2 = 0                                    for s >= threshold
//            = max_damping^2 (1 - (s / threshold)^2) for s <  threshold
//
// so away from singularities the estimate is exact, and at one the wrench component that the
// joints cannot feel stays bounded (|F| <= |J tau| / lambda^2 instead of growing like 1 / s).
// J's linear rows are in m per rad and its angular rows in rad per rad: s and the threshold
// are in the same mixed units (for arms of about 1 m the two are comparable).
//
// The Gram matrix is the smaller of J J^T (6 x 6) and J^T J (n x n): a planar arm (n < 6)
// has only n wrench directions it can feel and gets the minimum-norm wrench in them.
//
// estimate() allocates nothing.
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

#include "ltp/host/dynamics.hpp"
#include "ltp/host/model.hpp"

namespace ltp::host {

struct WrenchSettings {
  double singular_value_threshold = 0.04;  // s below which damping starts (J's units)
  double max_damping = 0.04;               // lambda at s = 0 (J's units)
};

class WrenchEstimator {
 public:
  // Throws std::invalid_argument naming the field for a non-finite or negative setting, or a
  // zero threshold with a non-zero damping.
  explicit WrenchEstimator(const Model& model, const WrenchSettings& settings = {});

  // The wrench at the end effector from the estimated torques of the actuated joints.
  // data: after cycle_terms() (or frame_jacobian of the end effector and, for a floating base,
  // floating_base_terms()). Throws std::invalid_argument on a size mismatch or non-finite tau.
  const Vector6& estimate(const Data& data, const VectorX& tau_ext_hat_nm);

  // The same from any 6 x n Jacobian (J or J_g) and torques.
  const Vector6& estimate_from(const Jacobian& jacobian, const VectorX& tau_ext_hat_nm);

  const Vector6& wrench() const { return wrench_; }  // force [N], moment [Nm]
  double damping() const { return damping_; }        // lambda of the last estimate
  double smallest_singular_value() const { return smallest_singular_value_; }

 private:
  bool floating_ = false;
  int joints_ = 0;
  WrenchSettings settings_;
  Vector6 wrench_ = Vector6::Zero();
  double damping_ = 0.0;
  double smallest_singular_value_ = 0.0;
  // Scratch of fixed capacity.
  Matrix6 gram6_;
  MatrixX gramn_;
  VectorX solved_;
  Eigen::SelfAdjointEigenSolver<Matrix6> eigen6_;
  Eigen::SelfAdjointEigenSolver<MatrixX> eigenn_;
  Eigen::LDLT<Matrix6> ldlt6_;
  Eigen::LDLT<MatrixX> ldltn_;
};

}  // namespace ltp::host
