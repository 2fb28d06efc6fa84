#include "ltp/sim/plant/plant.hpp"

#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>

namespace ltp::sim {

namespace {
// Sensor noise streams: one per joint sensor, numbered so that adding joints keeps the
// existing joints' noise.
constexpr uint64_t kCurrentSensorStreamBase = 0x100;

std::string joint_label(const PlantParameters& p, std::size_t j) {
  const std::string& name = p.joints[j].name;
  return "joint " + std::to_string(j) + (name.empty() ? "" : " (" + name + ")");
}
}  // namespace

void validate(const PlantParameters& p) {
  // 1 MHz and 100 Hz bracket every rate the stack runs at; outside them a typo is likelier.
  if (!(std::isfinite(p.step_s) && p.step_s >= 1e-6 && p.step_s <= 1e-2)) {
    throw std::invalid_argument("step_s = " + std::to_string(p.step_s) +
                                ": must be between 1e-6 and 1e-2 s");
  }
  if (p.free_coordinates < 0) {
    throw std::invalid_argument("free_coordinates must be >= 0");
  }
  if (p.joints.empty()) {
    throw std::invalid_argument("joints: at least one joint is needed");
  }
  for (std::size_t j = 0; j < p.joints.size(); ++j) {
    try {
      if (p.joints[j].friction) validate(*p.joints[j].friction);
      validate(p.joints[j].motor);
      validate(p.joints[j].current_sensor);
      validate(p.joints[j].encoder);
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(joint_label(p, j) + ": " + e.what());
    }
  }
  if (p.hand) validate(*p.hand);
  for (const WallParameters& wall : p.walls) validate(wall);
}

void validate(const PlantParameters& p, const RigidBodyModel& model) {
  validate(p);
  const auto expected = static_cast<std::size_t>(p.free_coordinates) + p.joints.size();
  if (static_cast<std::size_t>(model.coordinate_count()) != expected) {
    throw std::invalid_argument("the robot model has " + std::to_string(model.coordinate_count()) +
                                " coordinates but the plant has " +
                                std::to_string(p.free_coordinates) + " free coordinates and " +
                                std::to_string(p.joints.size()) + " joints");
  }
  auto check_link = [&](int link, const std::string& what) {
    if (link >= model.link_count()) {
      throw std::invalid_argument(what + " link " + std::to_string(link) +
                                  " does not exist: the model has " +
                                  std::to_string(model.link_count()) + " links");
    }
  };
  if (p.hand) check_link(p.hand->grasp.link, "hand:");
  for (const WallParameters& wall : p.walls) check_link(wall.contact.link, "wall:");
}

Plant::Plant(std::shared_ptr<const RigidBodyModel> model, const PlantParameters& parameters,
             const Eigen::VectorXd& initial_position)
    : model_(std::move(model)), parameters_(parameters), n_(0) {
  if (!model_) throw std::invalid_argument("plant: no robot model");
  validate(parameters_, *model_);
  n_ = model_->coordinate_count();
  if (initial_position.size() != n_ || !initial_position.allFinite()) {
    throw std::invalid_argument("plant: the initial position needs " + std::to_string(n_) +
                                " finite coordinates");
  }
  q_ = initial_position;
  qd_ = Eigen::VectorXd::Zero(n_);
  v1_ = Eigen::VectorXd::Zero(n_);
  motor_torque_nm_ = friction_torque_nm_ = hand_torque_nm_ = wall_torque_nm_ =
      Eigen::VectorXd::Zero(n_);
  bias_nm_ = rhs_base_ = rhs_ = friction_damping_ = Eigen::VectorXd::Zero(n_);
  mass_ = system_base_ = system_ = Eigen::MatrixXd::Zero(n_, n_);
  // Sized by a first factorisation, not by LDLT(n): Eigen 3.4's sized constructor leaves its
  // ComputationInfo uninitialised, and assigning that object reads it (UBSan: invalid enum load).
  solver_.compute(Eigen::MatrixXd::Identity(n_, n_));
  gain_jacobian_ = PointJacobian::Zero(3, n_);

  joints_.reserve(parameters_.joints.size());
  for (std::size_t j = 0; j < parameters_.joints.size(); ++j) {
    const PlantJoint& jp = parameters_.joints[j];
    joints_.push_back(JointState{
        jp.friction ? std::optional<LuGreFriction>(LuGreFriction(*jp.friction)) : std::nullopt,
        Motor(jp.motor),
        CurrentSensor(jp.current_sensor, parameters_.seed, kCurrentSensorStreamBase + j),
        Encoder(jp.encoder), LuGreFriction::StepPrediction{}});
  }
  if (parameters_.hand) {
    const AttachmentPoint& grasp = parameters_.hand->grasp;
    hand_.emplace(*parameters_.hand,
                  model_->point_position_m(grasp.link, grasp.point_in_link_m, q_));
    hand_jacobian_ = PointJacobian::Zero(3, n_);
  }
  walls_.reserve(parameters_.walls.size());
  for (const WallParameters& wall : parameters_.walls) {
    walls_.push_back(WallState{WallContact(wall), PointJacobian::Zero(3, n_),
                               LinearizedPointForce{}, false, Eigen::Vector3d::Zero()});
  }
}

std::size_t Plant::checked_joint(std::size_t joint) const {
  if (joint >= joints_.size()) {
    throw std::out_of_range("plant: joint " + std::to_string(joint) + " does not exist (" +
                            std::to_string(joints_.size()) + " joints)");
  }
  return joint;
}

int Plant::joint_coordinate(std::size_t joint) const {
  return parameters_.free_coordinates + static_cast<int>(checked_joint(joint));
}

void Plant::command_current_a(std::size_t joint, double current_a) {
  joints_[checked_joint(joint)].motor.command_current_a(current_a);
}

int32_t Plant::sample_current_counts(std::size_t joint) {
  JointState& state = joints_[checked_joint(joint)];
  return state.current_sensor.sample_counts(state.motor.current_a());
}

EncoderReading Plant::read_encoder(std::size_t joint) const {
  return joints_[checked_joint(joint)].encoder.read(q_[joint_coordinate(joint)]);
}

const LuGreFriction* Plant::friction(std::size_t joint) const {
  const JointState& state = joints_[checked_joint(joint)];
  return state.friction ? &*state.friction : nullptr;
}

void Plant::step() {
  const double h = parameters_.step_s;
  model_->mass_matrix(q_, mass_);
  model_->bias_torque_nm(q_, qd_, bias_nm_);

  motor_torque_nm_.setZero();
  friction_damping_.setZero();
  rhs_base_.setZero();  // collects the torques that do not depend on v1
  for (std::size_t j = 0; j < joints_.size(); ++j) {
    JointState& state = joints_[j];
    const int c = parameters_.free_coordinates + static_cast<int>(j);
    state.motor.advance(h);
    motor_torque_nm_[c] = state.motor.joint_torque_nm();
    mass_(c, c) += state.motor.reflected_inertia_kgm2();
    if (state.friction) {
      state.prediction = state.friction->predict(qd_[c], h);
      friction_damping_[c] = state.prediction.damping_nms_rad;
      rhs_base_[c] -= state.prediction.offset_nm;
    }
  }
  rhs_base_ += motor_torque_nm_ - bias_nm_;

  system_base_ = mass_;
  system_base_.diagonal() += h * friction_damping_;
  if (hand_) {
    const AttachmentPoint& grasp = parameters_.hand->grasp;
    const Eigen::Vector3d p = model_->point_position_m(grasp.link, grasp.point_in_link_m, q_);
    model_->point_jacobian(grasp.link, grasp.point_in_link_m, q_, hand_jacobian_);
    hand_linearized_ = hand_->linearize(time_s_, h, p);
    rhs_base_.noalias() += hand_jacobian_.transpose() * hand_linearized_.offset_n;
    gain_jacobian_.noalias() = hand_linearized_.velocity_gain_ns_m * hand_jacobian_;
    system_base_.noalias() += h * hand_jacobian_.transpose() * gain_jacobian_;
  }
  for (WallState& wall : walls_) {
    const AttachmentPoint& point = wall.contact.parameters().contact;
    const Eigen::Vector3d p = model_->point_position_m(point.link, point.point_in_link_m, q_);
    const std::optional<LinearizedPointForce> linearized = wall.contact.linearize(h, p);
    wall.active = linearized.has_value();
    if (wall.active) {
      wall.linearized = *linearized;
      model_->point_jacobian(point.link, point.point_in_link_m, q_, wall.jacobian);
    }
  }

  solve_velocity();

  hand_torque_nm_.setZero();
  hand_force_n_.setZero();
  if (hand_) {
    hand_force_n_ =
        hand_linearized_.offset_n - hand_linearized_.velocity_gain_ns_m * (hand_jacobian_ * v1_);
    hand_torque_nm_.noalias() = hand_jacobian_.transpose() * hand_force_n_;
  }
  wall_torque_nm_.setZero();
  for (WallState& wall : walls_) {
    wall.force_n.setZero();
    if (!wall.active) continue;
    wall.force_n =
        wall.linearized.offset_n - wall.linearized.velocity_gain_ns_m * (wall.jacobian * v1_);
    wall_torque_nm_.noalias() += wall.jacobian.transpose() * wall.force_n;
  }
  friction_torque_nm_.setZero();
  for (std::size_t j = 0; j < joints_.size(); ++j) {
    JointState& state = joints_[j];
    if (!state.friction) continue;
    const int c = parameters_.free_coordinates + static_cast<int>(j);
    state.friction->finish(state.prediction, v1_[c]);
    friction_torque_nm_[c] = state.friction->torque_nm();
  }

  q_ += h * v1_;
  qd_ = v1_;
  time_s_ += h;
}

void Plant::solve_velocity() {
  const double h = parameters_.step_s;
  // Each pass either accepts the solution or deactivates at least one wall, so it ends.
  for (;;) {
    system_ = system_base_;
    rhs_.noalias() = mass_ * qd_;
    rhs_ += h * rhs_base_;
    for (WallState& wall : walls_) {
      if (!wall.active) continue;
      rhs_.noalias() += h * (wall.jacobian.transpose() * wall.linearized.offset_n);
      gain_jacobian_.noalias() = wall.linearized.velocity_gain_ns_m * wall.jacobian;
      system_.noalias() += h * wall.jacobian.transpose() * gain_jacobian_;
    }
    solver_.compute(system_);
    v1_ = solver_.solve(rhs_);

    bool dropped = false;
    for (WallState& wall : walls_) {
      if (!wall.active) continue;
      const Eigen::Vector3d force =
          wall.linearized.offset_n - wall.linearized.velocity_gain_ns_m * (wall.jacobian * v1_);
      if (force.dot(wall.contact.parameters().normal) < 0.0) {
        wall.active = false;  // a wall pushes, never pulls
        dropped = true;
      }
    }
    if (!dropped) return;
  }
}

}  // namespace ltp::sim
