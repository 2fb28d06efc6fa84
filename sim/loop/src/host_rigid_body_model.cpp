#include "ltp/sim/loop/host_rigid_body_model.hpp"

#include <stdexcept>
#include <string>
#include <utility>

#include <Eigen/Geometry>

namespace ltp::sim {
namespace {
std::size_t u(int i) {
  return static_cast<std::size_t>(i);
}
}  // namespace

HostRigidBodyModel::HostRigidBodyModel(host::Model model)
    : model_(host::without_rotor_inertia(std::move(model))), data_(model_) {
  q_ = host::VectorX::Zero(model_.coordinates());
  qd_ = host::VectorX::Zero(model_.coordinates());
}

// The plant asks for M, h and point Jacobians at the same q within a step: the kinematics and
// the composite inertias are computed once per distinct q (an exact comparison: any change of
// q recomputes).
void HostRigidBodyModel::kinematics(const Eigen::VectorXd& q) const {
  if (have_kinematics_ && q.size() == q_.size() && (q.array() == q_.array()).all()) return;
  q_ = q;
  host::forward_kinematics(model_, data_, q_);
  have_kinematics_ = true;
  have_mass_ = false;
}

void HostRigidBodyModel::composite_inertias(const Eigen::VectorXd& q) const {
  kinematics(q);
  if (have_mass_) return;
  host::mass_matrix(model_, data_);
  have_mass_ = true;
}

void HostRigidBodyModel::mass_matrix(const Eigen::VectorXd& q, Eigen::MatrixXd& mass) const {
  composite_inertias(q);
  mass = data_.M;
}

void HostRigidBodyModel::bias_torque_nm(const Eigen::VectorXd& q, const Eigen::VectorXd& qd,
                                        Eigen::VectorXd& bias) const {
  composite_inertias(q);  // gravity() uses the composite inertias
  qd_ = qd;
  host::velocities(model_, data_, qd_);
  host::gravity(model_, data_);
  host::coriolis_times_velocity(model_, data_);
  bias = data_.C_qd + data_.G;
}

Eigen::Vector3d HostRigidBodyModel::point_position_m(int link,
                                                     const Eigen::Vector3d& point_in_link_m,
                                                     const Eigen::VectorXd& q) const {
  if (link < 0 || link >= link_count())
    throw std::out_of_range("link " + std::to_string(link) + " does not exist");
  kinematics(q);
  return data_.rotation[u(link)] * point_in_link_m + data_.position_m[u(link)];
}

void HostRigidBodyModel::point_jacobian(int link, const Eigen::Vector3d& point_in_link_m,
                                        const Eigen::VectorXd& q, PointJacobian& jacobian) const {
  if (link < 0 || link >= link_count())
    throw std::out_of_range("link " + std::to_string(link) + " does not exist");
  kinematics(q);
  const Eigen::Vector3d point =
      data_.rotation[u(link)] * point_in_link_m + data_.position_m[u(link)];
  jacobian.setZero();
  // A twist's linear part is the velocity of the point at the world origin, so the velocity
  // of `point` is linear + angular x point.
  for (int j = link; j >= 0; j = model_.joints[u(j)].parent) {
    const host::Twist& s = data_.axis[u(j)];
    jacobian.col(j) = s.linear + s.angular.cross(point);
  }
}

double HostRigidBodyModel::kinetic_energy_j(const Eigen::VectorXd& q,
                                            const Eigen::VectorXd& qd) const {
  kinematics(q);
  qd_ = qd;
  host::velocities(model_, data_, qd_);
  return host::kinetic_energy_j(model_, data_);
}

double HostRigidBodyModel::potential_energy_j(const Eigen::VectorXd& q) const {
  kinematics(q);
  return host::potential_energy_j(model_, data_);
}

}  // namespace ltp::sim
