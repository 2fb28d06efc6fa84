// The arm's rigid-body dynamics as the plant needs them, and nothing more.
//
// The plant integrates M(q) qdd + h(q, qd) + tau_fric = tau_motor + tau_ext, with
// h = C(q, qd) qd + G(q), and applies the operator's hand and wall contacts through point
// Jacobians. Any model can be plugged in: the host's dynamics library (any loaded robot), or
// the analytic planar chains of the tests. A model may have leading unactuated coordinates
// (a free-floating base); the plant is told how many (PlantParameters::free_coordinates).
//
// Contract for implementers: every output argument arrives already sized (n x n, n, 3 x n)
// and must be written completely; implementations must not resize it (the plant preallocates
// everything and its step must not allocate).
#pragma once

#include <Eigen/Core>

namespace ltp::sim {

using PointJacobian = Eigen::Matrix<double, 3, Eigen::Dynamic>;

class RigidBodyModel {
 public:
  virtual ~RigidBodyModel() = default;

  // Number of generalized coordinates n (free-floating base coordinates included).
  virtual int coordinate_count() const = 0;
  // Number of links that points can be attached to; links are numbered 0 .. link_count()-1.
  virtual int link_count() const = 0;

  // Joint-space inertia M(q) [kg m^2 for revolute coordinates], symmetric positive definite.
  virtual void mass_matrix(const Eigen::VectorXd& q, Eigen::MatrixXd& mass) const = 0;
  // Bias torque h(q, qd) = C(q, qd) qd + G(q) [Nm for revolute coordinates].
  virtual void bias_torque_nm(const Eigen::VectorXd& q, const Eigen::VectorXd& qd,
                              Eigen::VectorXd& bias) const = 0;
  // World position [m] of a point given in a link's frame.
  virtual Eigen::Vector3d point_position_m(int link, const Eigen::Vector3d& point_in_link_m,
                                           const Eigen::VectorXd& q) const = 0;
  // Linear velocity Jacobian of that point: v_point = J(q) qd.
  virtual void point_jacobian(int link, const Eigen::Vector3d& point_in_link_m,
                              const Eigen::VectorXd& q, PointJacobian& jacobian) const = 0;
};

}  // namespace ltp::sim
