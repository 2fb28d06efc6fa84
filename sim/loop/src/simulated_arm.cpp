#include "ltp/sim/loop/simulated_arm.hpp"

#include "ltp/coordinator/parameter_download.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace ltp::sim {
namespace {

uint64_t period_ns(double period_s, const char* what) {
  const double ns = period_s * 1e9;
  const double rounded = std::round(ns);
  if (!(rounded >= 1.0) || std::abs(ns - rounded) > 1e-6 * ns) {
    throw std::invalid_argument(std::string(what) + ": period " + std::to_string(period_s) +
                                " s is not a whole number of nanoseconds");
  }
  return static_cast<uint64_t>(rounded);
}

// Drives the host's download against one board until it is verified; throws
// BoardParameterError with the download's reason (naming the joint and the field) otherwise.
void download_over_can(node::JointNode& board, uint8_t can_id, const joint::JointParameters& block,
                       protocol::Profile profile, const std::string& where) {
  coordinator::ParameterDownload download(can_id, block, profile);
  for (uint32_t tick = 0; !download.finished(); ++tick) {
    const std::optional<protocol::CanFrame> request = download.next_request();
    if (!request) break;
    board.receive(*request, tick);
    bool answered = false;
    protocol::CanFrame frame;
    while (board.next_transmit(frame)) {
      protocol::ParameterResponse response;
      if (protocol::decode(frame, response) != protocol::DecodeStatus::ok) continue;
      download.on_response(response);
      answered = true;
    }
    if (!answered) download.on_timeout();
  }
  if (download.state() != coordinator::ParameterDownload::State::verified) {
    throw BoardParameterError(where + ": parameter download: " + download.error());
  }
}

}  // namespace

SimulatedArm::SimulatedArm(const host::Model& model, const PlantParameters& plant,
                           const Eigen::VectorXd& initial_position,
                           const SimulatedArmSettings& settings)
    : rigid_body_(std::make_shared<HostRigidBodyModel>(model)) {
  const int n = model.actuated_joints();
  if (plant.free_coordinates != model.base_coordinates) {
    throw std::invalid_argument(
        "plant free_coordinates = " + std::to_string(plant.free_coordinates) + " but robot '" +
        model.name + "' has " + std::to_string(model.base_coordinates) + " base coordinates");
  }
  if (static_cast<int>(plant.joints.size()) != n) {
    throw std::invalid_argument("plant has " + std::to_string(plant.joints.size()) +
                                " joints but robot '" + model.name + "' has " + std::to_string(n) +
                                " actuated joints");
  }
  // Plant joints are matched to the robot's by position; a named one must be the same joint
  // (a plant file written for another robot, or with its joints in another order).
  for (int i = 0; i < n; ++i) {
    const std::string& plant_name = plant.joints[static_cast<std::size_t>(i)].name;
    if (!plant_name.empty() && plant_name != model.actuated(i).name) {
      throw std::invalid_argument(
          "plant joint " + std::to_string(i + 1) + " is named '" + plant_name + "' but robot '" +
          model.name + "' has '" + model.actuated(i).name +
          "' there (plant joints are matched by position, in the robot's actuated order)");
    }
  }
  if (!settings.board_overrides.empty() && static_cast<int>(settings.board_overrides.size()) != n) {
    throw std::invalid_argument(
        "board_overrides: " + std::to_string(settings.board_overrides.size()) + " blocks for " +
        std::to_string(n) + " joints");
  }
  plant_ = std::make_unique<Plant>(rigid_body_, plant, initial_position);
  step_ns_ = period_ns(plant.step_s, "plant step_s");
  if (settings.board.tick_rate_hz == 0 || 1'000'000'000u % settings.board.tick_rate_hz != 0) {
    throw std::invalid_argument("tick_rate_hz " + std::to_string(settings.board.tick_rate_hz) +
                                " does not give a whole number of nanoseconds per tick");
  }
  tick_ns_ = 1'000'000'000u / settings.board.tick_rate_hz;

  Eigen::MatrixXd mass(model.coordinates(), model.coordinates());
  rigid_body_->mass_matrix(initial_position, mass);
  for (int i = 0; i < n; ++i) {
    const int c = model.base_coordinates + i;
    joint::JointParameters p =
        settings.board_overrides.empty()
            ? host::board_parameters(model, i,
                                     drive_hardware(plant.joints[static_cast<std::size_t>(i)]),
                                     mass(c, c), settings.board)
            : settings.board_overrides[static_cast<std::size_t>(i)];
    // Where the robot config states the drive hardware, it must be the plant's (the hardware).
    const host::ActuatorConfig& actuator = model.actuated(i).actuator;
    const PlantJoint& plant_joint = plant.joints[static_cast<std::size_t>(i)];
    if (actuator.current_limit_a &&
        *actuator.current_limit_a != plant_joint.motor.current_limit_a) {
      throw std::invalid_argument("joint " + std::to_string(i) + " (" + model.actuated(i).name +
                                  "): the robot config's current_limit_a " +
                                  std::to_string(*actuator.current_limit_a) +
                                  " A is not the plant motor's " +
                                  std::to_string(plant_joint.motor.current_limit_a) + " A");
    }
    if (actuator.encoder_counts_per_rev &&
        *actuator.encoder_counts_per_rev != plant_joint.encoder.counts_per_turn) {
      throw std::invalid_argument("joint " + std::to_string(i) + " (" + model.actuated(i).name +
                                  "): the robot config's encoder_counts_per_rev " +
                                  std::to_string(*actuator.encoder_counts_per_rev) +
                                  " is not the plant encoder's " +
                                  std::to_string(plant_joint.encoder.counts_per_turn));
    }
    const int id = model.actuated(i).actuator.can_node_id;
    if (id < 1 || id > protocol::kMaxJoints) {
      throw std::invalid_argument("joint " + std::to_string(i) + ": can_node_id " +
                                  std::to_string(id) + " is outside 1.." +
                                  std::to_string(protocol::kMaxJoints));
    }
    auto node = std::make_unique<node::JointNode>(static_cast<uint8_t>(id), settings.profile);
    // The block reaches the board as on a robot: the host's parameter download over the CAN
    // codec to the board's ParameterServer, verified by read-back (no side door into the
    // module). The exchange is direct, before the bus starts: no bus timing is simulated for it.
    download_over_can(*node, static_cast<uint8_t>(id), p, settings.profile,
                      "joint " + std::to_string(i) + " (" + model.actuated(i).name + ")");
    nodes_.push_back(std::move(node));
    parameters_.push_back(p);
  }
  commanded_current_a_.assign(static_cast<std::size_t>(n), 0.0);
  for (const SimulatedArmSettings::SensorFault& f : settings.sensor_faults) {
    if (f.joint >= static_cast<std::size_t>(n))
      throw std::invalid_argument("sensor_faults: no joint " + std::to_string(f.joint));
  }
  sensor_faults_ = settings.sensor_faults;
  stuck_current_counts_.assign(static_cast<std::size_t>(n), std::nullopt);
  pending_.assign(static_cast<std::size_t>(n), PendingCommand{});
}

void SimulatedArm::deliver(const protocol::CanFrame& frame) {
  for (auto& node : nodes_) node->receive(frame, board_tick_);
}

void SimulatedArm::deliver_to(std::size_t joint, const protocol::CanFrame& frame) {
  nodes_.at(joint)->receive(frame, board_tick_);
}

void SimulatedArm::run_tick(uint64_t time_ns, uint64_t apply_at_ns) {
  joint::BoardInputs in;
  in.tick_count = board_tick_;
  for (std::size_t j = 0; j < nodes_.size(); ++j) {
    // The board's counter is 32 bits and wraps; the module unwraps it.
    int64_t encoder = plant_->read_encoder(j).total_counts;
    int32_t counts = plant_->sample_current_counts(j);
    for (const SimulatedArmSettings::SensorFault& f : sensor_faults_) {
      if (f.joint != j || static_cast<double>(time_ns) * 1e-9 < f.start_s) continue;
      encoder += f.encoder_jump_counts;
      if (f.current_stuck) {
        if (!stuck_current_counts_[j]) stuck_current_counts_[j] = counts;
        counts = *stuck_current_counts_[j];
      }
    }
    in.encoder_counts = static_cast<int32_t>(static_cast<uint32_t>(encoder));
    in.motor_current_a = fx::Q16::from_double_saturating(
        static_cast<double>(counts) * plant_->parameters().joints[j].current_sensor.lsb_a);
    const double current_a = nodes_[j]->tick(in).to_double();
    commanded_current_a_[j] = current_a;
    pending_[j] = PendingCommand{true, current_a, apply_at_ns};
    protocol::CanFrame f;
    while (nodes_[j]->next_transmit(f)) {
      if (outbox_count_ == kOutboxFrames) {
        ++outbox_overflows_;
        continue;
      }
      TimedFrame& slot = outbox_[(outbox_head_ + outbox_count_) % kOutboxFrames];
      slot.frame = f;
      slot.time_ns = time_ns;
      slot.joint = static_cast<int>(j);
      ++outbox_count_;
    }
  }
  ++board_tick_;
}

void SimulatedArm::advance_to(uint64_t t_ns) {
  if (t_ns < now_ns_) {
    throw std::invalid_argument("advance_to(" + std::to_string(t_ns) + " ns) is before now (" +
                                std::to_string(now_ns_) + " ns)");
  }
  for (;;) {
    const uint64_t tick_at = tick_index_ * tick_ns_;
    const uint64_t step_at = step_index_ * step_ns_;  // the plant is at this time now
    const uint64_t step_end = step_at + step_ns_;
    if (tick_at < t_ns && tick_at < step_end) {
      // The sensors hold the state at step_at <= tick_at; the command acts from the next step
      // boundary at or after the tick.
      run_tick(tick_at, tick_at == step_at ? step_at : step_end);
      ++tick_index_;
    } else if (step_at < t_ns && step_end <= tick_at) {
      for (std::size_t j = 0; j < nodes_.size(); ++j) {
        if (pending_[j].valid && pending_[j].apply_at_ns <= step_at) {
          plant_->command_current_a(j, pending_[j].current_a);
          pending_[j].valid = false;
        }
      }
      plant_->step();
      ++step_index_;
    } else {
      break;
    }
  }
  now_ns_ = t_ns;
}

bool SimulatedArm::next_transmit(TimedFrame& out) {
  if (outbox_count_ == 0) return false;
  out = outbox_[outbox_head_];
  outbox_head_ = (outbox_head_ + 1) % kOutboxFrames;
  --outbox_count_;
  return true;
}

}  // namespace ltp::sim
