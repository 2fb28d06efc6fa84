// Rigid-body dynamics of a loaded Model, for
//
//   M(q) qdd + C(q, qd) qd + G(q) + tau_fric = tau_motor + tau_ext
//
// M includes each actuated joint's armature N^2 J_rotor (ActuatorConfig::armature_kgm2) on its
// diagonal: the rotor spinning N times faster than the joint, as Pinocchio's and MuJoCo's
// `armature`. The rotors' gyroscopic coupling (their spin seen from a moving link, of order
// N J_rotor qd_parent qd) is left out, so C and G are the links' alone; for a 100:1 drive with a
// 2e-7 kg m^2 rotor that is N J_rotor = 2e-5 Nm per (rad/s)^2, against 0.002 kg m^2 of armature.
//
// All algorithms write into a preallocated Data and allocate nothing: every vector and matrix
// has the fixed capacity kMaxCoordinates (a test runs the per-cycle bundle under Eigen's
// malloc guard). Each algorithm states what it needs to have run before it on the same state.
#pragma once

#include <array>

#include <Eigen/Core>

#include "ltp/host/model.hpp"

namespace ltp::host {

using VectorX = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxCoordinates, 1>;
using MatrixX =
    Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxCoordinates, kMaxCoordinates>;
// Geometric Jacobian: rows vx, vy, vz, wx, wy, wz (linear first), one column per coordinate.
using Jacobian = Eigen::Matrix<double, 6, Eigen::Dynamic, 0, 6, kMaxCoordinates>;

inline constexpr int kMaxBaseCoordinates = 6;
inline constexpr int kMaxArmJoints = kMaxCoordinates;
using BaseMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxBaseCoordinates,
                                 kMaxBaseCoordinates>;

// Per-joint terms the host sends each cycle (the host-to-joint contract, see docs/host.md).
struct JointCycleTerms {
  double gravity_torque_nm = 0.0;     // G_i(q)
  double inertia_kgm2 = 0.0;          // M_ii(q) (H_g,ii for a floating base)
  double coupled_momentum_nms = 0.0;  // sum_{j != i} M_ij qd_j
  double model_torque_nm = 0.0;       // the observer's model term, see cycle_terms()
};

struct Data {
  explicit Data(const Model& model);

  // Kinematics, world frame (one entry per coordinate).
  std::array<Matrix3, kMaxCoordinates> rotation;    // joint frame orientation
  std::array<Vector3, kMaxCoordinates> position_m;  // joint frame origin
  std::array<Twist, kMaxCoordinates> axis;          // S_i: unit motion of coordinate i
  std::array<Inertia, kMaxCoordinates> body_inertia;
  VectorX qd;                                    // as last passed to velocities()
  std::array<Twist, kMaxCoordinates> velocity;   // twist of body i
  std::array<Wrench, kMaxCoordinates> momentum;  // I_i v_i
  // Subtree sums (backward passes).
  std::array<Inertia, kMaxCoordinates> composite_inertia;
  std::array<Wrench, kMaxCoordinates> subtree_momentum;

  MatrixX M;      // M(q), full symmetric
  VectorX CT_qd;  // C(q, qd)^T qd
  VectorX C_qd;   // C(q, qd) qd
  VectorX G;      // G(q)
  MatrixX C;      // Coriolis matrix with Mdot = C + C^T
  Jacobian J;     // of the frame asked for last

  // Floating base (seed 001): b = base coordinates, m = arm joints.
  MatrixX Hg;   // H_m - H_bm^T H_b^-1 H_bm
  VectorX cg;   // c_m - H_bm^T H_b^-1 c_b (velocity terms only, no gravity)
  Jacobian Jg;  // J_m - J_b H_b^-1 H_bm

  std::array<JointCycleTerms, kMaxArmJoints> cycle;  // one per actuated joint

  // Scratch of floating_base_terms.
  BaseMatrix base_inertia;
  MatrixX base_solve;  // H_b^-1 H_bm
  VectorX base_bias_solve;
};

// Joint frames, axes and body inertias in the world frame.
void forward_kinematics(const Model& model, Data& data, const VectorX& q);
// Body twists and momenta. Needs forward_kinematics.
void velocities(const Model& model, Data& data, const VectorX& qd);
// M(q) by composite rigid bodies, plus the armatures on the actuated joints' diagonal. Needs
// forward_kinematics.
void mass_matrix(const Model& model, Data& data);
// G(q). Needs mass_matrix (for the composite inertias).
void gravity(const Model& model, Data& data);
// C^T qd = dT/dq (the gradient of the kinetic energy) by one backward pass, without forming C:
// (C^T qd)_i = -(S_i x v_parent(i)) . (momentum of the subtree of i). Needs velocities.
void coriolis_transpose_times_velocity(const Model& model, Data& data);
// C qd by the recursive Newton-Euler algorithm with qdd = 0 and no gravity. Needs velocities.
void coriolis_times_velocity(const Model& model, Data& data);
// The full Coriolis matrix, with Mdot = C + C^T and C qd the Coriolis/centrifugal torque.
// Needs velocities and mass_matrix.
void coriolis_matrix(const Model& model, Data& data);
// Geometric Jacobian of a frame, in the world frame at the frame's origin, linear rows first,
// into data.J. Needs forward_kinematics.
void frame_jacobian(const Model& model, Data& data, int frame);
// Floating-base blocks Hg, cg and (for the frame last passed to frame_jacobian) Jg. Needs
// mass_matrix, coriolis_times_velocity and frame_jacobian. No-op for a fixed base.
void floating_base_terms(const Model& model, Data& data);

// World pose of a frame. Needs forward_kinematics.
Vector3 frame_position_m(const Model& model, const Data& data, int frame);
Matrix3 frame_rotation(const Model& model, const Data& data, int frame);

// Kinetic and potential energy [J]. Need velocities / forward_kinematics. The kinetic energy
// includes the armatures' 1/2 N^2 J_rotor qd^2, so that it stays 1/2 qd^T M qd.
double kinetic_energy_j(const Model& model, const Data& data);
double potential_energy_j(const Model& model, const Data& data);
// Total momentum of all bodies about the world origin (the links' alone: the rotors' spin is
// an internal momentum that the base reacts to through the gears). Needs velocities.
Wrench total_momentum(const Model& model, const Data& data);

// The per-cycle bundle: everything the host needs each cycle at state (q, qd): M, C^T qd, G,
// the end effector's J (and C qd, Hg, cg, Jg where the observers or the base need them), and
// data.cycle[i] for every actuated joint i:
//   model_torque_nm = (C^T qd)_i - G_i  (Kalman observer, seed 000 eq. 15)
//                   = -(C qd)_i - G_i   (reaction force observer, fixed base)
//                   = -(c_g)_i - G_i    (reaction force observer, floating base, seed 001)
void cycle_terms(const Model& model, Data& data, const VectorX& q, const VectorX& qd);

// qdd of free motion under generalized forces tau (forward dynamics through M's Cholesky
// factor), for simulations and tests. Needs mass_matrix, coriolis_times_velocity and gravity.
VectorX forward_dynamics(const Model& model, const Data& data, const VectorX& tau);

}  // namespace ltp::host
