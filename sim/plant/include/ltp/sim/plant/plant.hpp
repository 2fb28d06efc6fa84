// The simulated arm: rigid-body dynamics, joint friction, motors, sensors, the operator's hand
// and wall contacts, advanced in fixed steps (10 kHz by default).
//
// Coordinates: the model's n coordinates are [free base coordinates (unactuated, no friction,
// no motor) | one per joint]. Equation of motion, in the stack's sign convention:
//
//   (M(q) + diag(N^2 J_rotor)) qdd + h(q, qd) + tau_fric = tau_motor + tau_ext,
//   tau_ext = J_hand^T F_hand + sum J_wall^T F_wall.
//
// One step of length h (linearly implicit Euler; see docs/simulation.md):
//   1. the current loops advance; tau_motor is held over the step;
//   2. M, h and the point Jacobians are evaluated once at (q0, qd0);
//   3. friction, hand and wall forces are written affine in the end velocity v1 (their stiff
//      parts implicit) and
//        (M + h D_fric + h sum J^T G J) v1 = M qd0 + h (tau_motor - h - f0 + sum J^T F0)
//      is solved (LDLT); a wall contact that would pull is dropped and the step solved again;
//   4. q1 = q0 + h v1 (semi-implicit Euler in free motion: first order; with M depending on q
//      not symplectic, so its energy error drifts; `ltp-sim run energy` reports it).
// The forces reported (hand, wall, friction, motor) are those applied during the last step:
// the ground truth for the observers.
//
// The plant allocates only in its constructor. Every method that takes input checks it and
// throws std::invalid_argument (or std::out_of_range for an index) leaving the state unchanged.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include "ltp/sim/plant/lugre_friction.hpp"
#include "ltp/sim/plant/motor.hpp"
#include "ltp/sim/plant/operator_hand.hpp"
#include "ltp/sim/plant/rigid_body_model.hpp"
#include "ltp/sim/plant/sensors.hpp"
#include "ltp/sim/plant/wall_contact.hpp"

namespace ltp::sim {

// One joint of the true arm: its friction, motor and sensors as the plant simulates them (what
// the boards estimate and model is theirs: joint::JointParameters, host::Joint).
struct PlantJoint {
  std::string name;
  std::optional<LuGreParameters> friction;  // none: a frictionless joint
  MotorParameters motor;
  CurrentSensorParameters current_sensor;
  EncoderParameters encoder;
};

struct PlantParameters {
  double step_s = 1.0e-4;
  uint64_t seed = 1;
  int free_coordinates = 0;
  std::vector<PlantJoint> joints;
  std::optional<OperatorHandParameters> hand;
  std::vector<WallParameters> walls;
};

// Throws std::invalid_argument naming the offending field. With a model, also checks the
// coordinate count (free_coordinates + joints) and the links named by the hand and walls.
void validate(const PlantParameters& parameters);
void validate(const PlantParameters& parameters, const RigidBodyModel& model);

class Plant {
 public:
  // The plant shares ownership of the model, so the model outlives it.
  Plant(std::shared_ptr<const RigidBodyModel> model, const PlantParameters& parameters,
        const Eigen::VectorXd& initial_position);

  void step();
  // The joint board's output: a current command for joint j's motor.
  void command_current_a(std::size_t joint, double current_a);
  // Joint board inputs (sampling the current sensor draws its noise).
  int32_t sample_current_counts(std::size_t joint);
  EncoderReading read_encoder(std::size_t joint) const;

  double time_s() const { return time_s_; }
  std::size_t joint_count() const { return joints_.size(); }
  int coordinate_count() const { return n_; }
  // Coordinate index of joint j in q.
  int joint_coordinate(std::size_t joint) const;
  const PlantParameters& parameters() const { return parameters_; }
  const RigidBodyModel& model() const { return *model_; }

  // State and ground truth of the last step.
  const Eigen::VectorXd& position() const { return q_; }
  const Eigen::VectorXd& velocity() const { return qd_; }
  const Eigen::VectorXd& motor_torque_nm() const { return motor_torque_nm_; }
  const Eigen::VectorXd& friction_torque_nm() const { return friction_torque_nm_; }
  const Eigen::VectorXd& hand_torque_nm() const { return hand_torque_nm_; }
  const Eigen::VectorXd& wall_torque_nm() const { return wall_torque_nm_; }
  const Eigen::Vector3d& hand_force_n() const { return hand_force_n_; }
  const Eigen::Vector3d& wall_force_n(std::size_t wall) const { return walls_.at(wall).force_n; }
  const Motor& motor(std::size_t joint) const { return joints_.at(joint).motor; }
  const LuGreFriction* friction(std::size_t joint) const;
  const OperatorHand* hand() const { return hand_ ? &*hand_ : nullptr; }

 private:
  struct JointState {
    std::optional<LuGreFriction> friction;
    Motor motor;
    CurrentSensor current_sensor;
    Encoder encoder;
    LuGreFriction::StepPrediction prediction{};
  };
  struct WallState {
    WallContact contact;
    PointJacobian jacobian;
    LinearizedPointForce linearized;
    bool active = false;
    Eigen::Vector3d force_n = Eigen::Vector3d::Zero();
  };

  void solve_velocity();
  std::size_t checked_joint(std::size_t joint) const;

  std::shared_ptr<const RigidBodyModel> model_;
  PlantParameters parameters_;
  int n_;
  double time_s_ = 0.0;
  Eigen::VectorXd q_, qd_, v1_;
  Eigen::VectorXd motor_torque_nm_, friction_torque_nm_, hand_torque_nm_, wall_torque_nm_;
  Eigen::VectorXd bias_nm_, rhs_base_, rhs_, friction_damping_;
  Eigen::MatrixXd mass_, system_base_, system_;
  Eigen::LDLT<Eigen::MatrixXd> solver_;
  std::vector<JointState> joints_;
  std::optional<OperatorHand> hand_;
  PointJacobian hand_jacobian_;
  PointJacobian gain_jacobian_;  // scratch: G J of one point force
  LinearizedPointForce hand_linearized_;
  Eigen::Vector3d hand_force_n_ = Eigen::Vector3d::Zero();
  std::vector<WallState> walls_;
};

}  // namespace ltp::sim
