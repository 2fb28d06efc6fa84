// The plant's RigidBodyModel on the host's dynamics library: any robot the host loads (URDF +
// config, fixed or floating base) becomes a simulated arm. Link k is the body carried by
// coordinate k (for a floating base, the base body sits on its last virtual coordinate, so
// link base_coordinates - 1 is the base), points are given in that joint's frame.
//
// The links only: the model's armatures (the host's rotor inertias) are dropped here, because
// the plant's motors carry the true rotors (Motor::reflected_inertia_kgm2, added to M by the
// plant); the host's model keeps its own, identified, value.
//
// The host's Data is the scratch (mutable: the plant calls const methods); nothing is
// allocated per call. Not thread-safe, like the plant that owns it.
#pragma once

#include <memory>

#include "ltp/host/dynamics.hpp"
#include "ltp/host/model.hpp"
#include "ltp/sim/plant/rigid_body_model.hpp"

namespace ltp::sim {

class HostRigidBodyModel final : public RigidBodyModel {
 public:
  // model: any loaded robot; its rotor inertias are set to zero (see above).
  explicit HostRigidBodyModel(host::Model model);

  int coordinate_count() const override { return model_.coordinates(); }
  int link_count() const override { return model_.coordinates(); }
  void mass_matrix(const Eigen::VectorXd& q, Eigen::MatrixXd& mass) const override;
  void bias_torque_nm(const Eigen::VectorXd& q, const Eigen::VectorXd& qd,
                      Eigen::VectorXd& bias) const override;
  Eigen::Vector3d point_position_m(int link, const Eigen::Vector3d& point_in_link_m,
                                   const Eigen::VectorXd& q) const override;
  void point_jacobian(int link, const Eigen::Vector3d& point_in_link_m, const Eigen::VectorXd& q,
                      PointJacobian& jacobian) const override;

  const host::Model& model() const { return model_; }  // without rotor inertias
  // Energy of a state (for the integration's energy-error report).
  double kinetic_energy_j(const Eigen::VectorXd& q, const Eigen::VectorXd& qd) const;
  double potential_energy_j(const Eigen::VectorXd& q) const;

 private:
  void kinematics(const Eigen::VectorXd& q) const;
  void composite_inertias(const Eigen::VectorXd& q) const;
  host::Model model_;
  mutable host::Data data_;
  mutable host::VectorX q_, qd_;
  mutable bool have_kinematics_ = false;
  mutable bool have_mass_ = false;
};

}  // namespace ltp::sim
