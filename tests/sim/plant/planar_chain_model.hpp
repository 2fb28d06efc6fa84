// An analytic test model: a planar chain of revolute joints with a point mass at the tip of
// each link (a pendulum for one link, a double pendulum for two), optionally on a
// free-floating planar base (coordinates x, y, theta; the air-floating robot of seed 001).
//
// Link i's heading is phi_i = theta_base + q_1 + ... + q_i; joint i sits at o_i, with
// o_0 = (x, y) and o_{i+1} = o_i + l_i (cos phi_i, sin phi_i). The world is the x-y plane,
// gravity -g along y. For point masses
//   M = sum_k m_k J_k^T J_k (+ base mass and inertia),
//   h = sum_k m_k J_k^T (a_k - g_vec),  a_k = -sum_{i<=k} omega_i^2 (o_{i+1} - o_i),
// with a_k the tip's acceleration at qdd = 0 and omega_i = dphi_i/dt.
#pragma once

#include <cmath>
#include <stdexcept>
#include <utility>
#include <vector>

#include "ltp/sim/plant/rigid_body_model.hpp"

namespace ltp::sim::test {

struct FloatingBase {
  double mass_kg;
  double inertia_kgm2;
};

class PlanarChainModel : public RigidBodyModel {
 public:
  PlanarChainModel(std::vector<double> link_lengths_m, std::vector<double> tip_masses_kg,
                   double gravity_m_s2, bool floating = false, FloatingBase base = {0.0, 0.0})
      : lengths_(std::move(link_lengths_m)),
        masses_(std::move(tip_masses_kg)),
        gravity_m_s2_(gravity_m_s2),
        floating_(floating),
        base_(base) {
    if (lengths_.empty() || lengths_.size() != masses_.size()) {
      throw std::invalid_argument("PlanarChainModel: one length and one mass per link");
    }
    scratch_jacobian_ = PointJacobian::Zero(3, coordinate_count());
  }

  int coordinate_count() const override { return base_coordinates() + link_count(); }
  int link_count() const override { return static_cast<int>(lengths_.size()); }
  int base_coordinates() const { return floating_ ? 3 : 0; }

  void mass_matrix(const Eigen::VectorXd& q, Eigen::MatrixXd& mass) const override {
    mass.setZero();
    PointJacobian& jacobian = scratch_jacobian_;
    for (int k = 0; k < link_count(); ++k) {
      point_jacobian(k, tip(k), q, jacobian);
      mass.noalias() += masses_[static_cast<std::size_t>(k)] * jacobian.transpose() * jacobian;
    }
    if (floating_) {
      mass(0, 0) += base_.mass_kg;
      mass(1, 1) += base_.mass_kg;
      mass(2, 2) += base_.inertia_kgm2;
    }
  }

  void bias_torque_nm(const Eigen::VectorXd& q, const Eigen::VectorXd& qd,
                      Eigen::VectorXd& bias) const override {
    bias.setZero();
    PointJacobian& jacobian = scratch_jacobian_;
    const Eigen::Vector3d gravity(0.0, -gravity_m_s2_, 0.0);
    Eigen::Vector3d acceleration = Eigen::Vector3d::Zero();
    double omega = floating_ ? qd[2] : 0.0;
    for (int k = 0; k < link_count(); ++k) {
      omega += qd[base_coordinates() + k];
      const double phi = heading(q, k);
      const double l = lengths_[static_cast<std::size_t>(k)];
      acceleration -= omega * omega * l * Eigen::Vector3d(std::cos(phi), std::sin(phi), 0.0);
      point_jacobian(k, tip(k), q, jacobian);
      bias.noalias() +=
          masses_[static_cast<std::size_t>(k)] * jacobian.transpose() * (acceleration - gravity);
    }
    if (floating_) bias[1] += base_.mass_kg * gravity_m_s2_;
  }

  Eigen::Vector3d point_position_m(int link, const Eigen::Vector3d& point_in_link_m,
                                   const Eigen::VectorXd& q) const override {
    const double phi = heading(q, link);
    const double c = std::cos(phi), s = std::sin(phi);
    return joint_origin(q, link) +
           Eigen::Vector3d(c * point_in_link_m.x() - s * point_in_link_m.y(),
                           s * point_in_link_m.x() + c * point_in_link_m.y(), point_in_link_m.z());
  }

  void point_jacobian(int link, const Eigen::Vector3d& point_in_link_m, const Eigen::VectorXd& q,
                      PointJacobian& jacobian) const override {
    jacobian.setZero();
    const Eigen::Vector3d p = point_position_m(link, point_in_link_m, q);
    auto revolute_column = [&](int column, const Eigen::Vector3d& axis_point) {
      const Eigen::Vector3d r = p - axis_point;
      jacobian(0, column) = -r.y();
      jacobian(1, column) = r.x();
    };
    if (floating_) {
      jacobian(0, 0) = 1.0;
      jacobian(1, 1) = 1.0;
      revolute_column(2, joint_origin(q, 0));
    }
    for (int i = 0; i <= link; ++i) revolute_column(base_coordinates() + i, joint_origin(q, i));
  }

  double potential_energy_j(const Eigen::VectorXd& q) const {
    double energy = 0.0;
    for (int k = 0; k < link_count(); ++k) {
      energy +=
          masses_[static_cast<std::size_t>(k)] * gravity_m_s2_ * point_position_m(k, tip(k), q).y();
    }
    if (floating_) energy += base_.mass_kg * gravity_m_s2_ * q[1];
    return energy;
  }

  double kinetic_energy_j(const Eigen::VectorXd& q, const Eigen::VectorXd& qd) const {
    Eigen::MatrixXd mass(coordinate_count(), coordinate_count());
    mass_matrix(q, mass);
    return 0.5 * qd.dot(mass * qd);
  }

  Eigen::Vector3d tip(int link) const {
    return {lengths_[static_cast<std::size_t>(link)], 0.0, 0.0};
  }

 private:
  double heading(const Eigen::VectorXd& q, int link) const {
    double phi = floating_ ? q[2] : 0.0;
    for (int i = 0; i <= link; ++i) phi += q[base_coordinates() + i];
    return phi;
  }
  Eigen::Vector3d joint_origin(const Eigen::VectorXd& q, int link) const {
    Eigen::Vector3d o = floating_ ? Eigen::Vector3d(q[0], q[1], 0.0) : Eigen::Vector3d::Zero();
    for (int i = 0; i < link; ++i) {
      const double phi = heading(q, i);
      o += lengths_[static_cast<std::size_t>(i)] *
           Eigen::Vector3d(std::cos(phi), std::sin(phi), 0.0);
    }
    return o;
  }

  std::vector<double> lengths_;
  std::vector<double> masses_;
  double gravity_m_s2_;
  bool floating_;
  FloatingBase base_;
  // Preallocated so that the model's calls do not allocate (the benchmark times them); this
  // makes one model object unsafe to share between threads, which no test does.
  mutable PointJacobian scratch_jacobian_;
};

}  // namespace ltp::sim::test
