// The simulated arm as the bus sees it: the plant, and on every joint the board's firmware
// (one node::JointNode, i.e. the real joint module and CAN link) ticking at its own rate.
// Frames go in with deliver() and come out of next_transmit() with the time of the tick that
// queued them. This is what ltp-sim puts on its virtual bus and what ltp-joint-sim puts on
// SocketCAN.
//
// Time is integer nanoseconds from the start. advance_to(t) runs, in time order, every board
// tick and plant step that starts before t; at a tick (sample-and-hold, as a board does):
//   1. the encoder and the current sensor are read at the plant's present state,
//   2. JointNode::tick() runs the module and returns the current command,
//   3. the command goes to the plant's motor (held until the next tick) and the node's
//      queued frames go to the outbox;
// a tick and a plant step at the same instant run in that order (the command acts on that
// step). A tick that falls inside a plant step (4 kHz ticks on a 10 kHz plant: every other
// tick) sees the state at the step's start and its command acts from the next step boundary:
// causal, at the price of up to one plant step (100 us) of extra delay on those ticks. The
// plant may lag behind now_ns() by less than a step (it never runs past a tick not yet run). Frames
// delivered at time t reach every node before
// the ticks at t, stamped with the node's tick counter (the arrival tick the module ages host
// data by).
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

#include <Eigen/Core>

#include "ltp/host/model.hpp"
#include "ltp/node/joint_node.hpp"
#include "ltp/protocol/frame.hpp"
#include "ltp/sim/loop/board_parameters.hpp"
#include "ltp/sim/loop/host_rigid_body_model.hpp"
#include "ltp/sim/plant/plant.hpp"

namespace ltp::sim {

struct SimulatedArmSettings {
  protocol::Profile profile = protocol::Profile::fd;
  BoardTuning board;
  // Per-joint board parameters to use instead of board_parameters() (size 0 or n), e.g. the
  // host's designed observer gains.
  std::vector<joint::JointParameters> board_overrides;
  // Fault injection on a board's sensors from start_s on: its encoder reading jumps by
  // encoder_jump_counts (a slipped or glitched encoder, for good), or its current reading
  // sticks at the value it had (a dead current sensor).
  struct SensorFault {
    std::size_t joint = 0;  // model index
    double start_s = 0;
    int64_t encoder_jump_counts = 0;
    bool current_stuck = false;
  };
  std::vector<SensorFault> sensor_faults;
};

struct TimedFrame {
  protocol::CanFrame frame;
  uint64_t time_ns = 0;
  int joint = 0;  // model index of the sender
};

class SimulatedArm {
 public:
  // plant.free_coordinates must equal the model's base coordinates, and plant.joints its
  // actuated joints (BoardParameterError / std::invalid_argument naming what differs).
  // initial_position: all coordinates (base first). CAN joint number: the model's can_node_id.
  SimulatedArm(const host::Model& model, const PlantParameters& plant,
               const Eigen::VectorXd& initial_position, const SimulatedArmSettings& settings);

  // A frame on the bus reaching every joint now.
  void deliver(const protocol::CanFrame& frame);
  // The same for one joint only (a bus with a node per joint; per-receiver faults).
  void deliver_to(std::size_t joint, const protocol::CanFrame& frame);
  // Runs ticks and plant steps that start before t_ns (t_ns >= now_ns()).
  void advance_to(uint64_t t_ns);
  // The oldest frame a joint queued, with its time; false when none.
  bool next_transmit(TimedFrame& out);

  uint64_t now_ns() const { return now_ns_; }
  uint64_t tick_period_ns() const { return tick_ns_; }
  uint64_t step_period_ns() const { return step_ns_; }
  std::size_t joint_count() const { return nodes_.size(); }

  Plant& plant() { return *plant_; }
  const Plant& plant() const { return *plant_; }
  const HostRigidBodyModel& rigid_body_model() const { return *rigid_body_; }
  const node::JointNode& node(std::size_t joint) const { return *nodes_.at(joint); }
  node::JointNode& node(std::size_t joint) { return *nodes_.at(joint); }
  const joint::JointParameters& board_parameters_of(std::size_t joint) const {
    return parameters_.at(joint);
  }
  // Current commanded by joint j's board at its last tick [A].
  double commanded_current_a(std::size_t joint) const { return commanded_current_a_.at(joint); }
  uint64_t ticks() const { return tick_index_; }
  uint64_t outbox_overflows() const { return outbox_overflows_; }

 private:
  struct PendingCommand {
    bool valid = false;
    double current_a = 0.0;
    uint64_t apply_at_ns = 0;
  };
  void run_tick(uint64_t time_ns, uint64_t apply_at_ns);

  std::shared_ptr<HostRigidBodyModel> rigid_body_;
  std::unique_ptr<Plant> plant_;
  std::vector<std::unique_ptr<node::JointNode>> nodes_;
  std::vector<joint::JointParameters> parameters_;
  std::vector<double> commanded_current_a_;
  std::vector<SimulatedArmSettings::SensorFault> sensor_faults_;
  std::vector<std::optional<int32_t>> stuck_current_counts_;  // per joint, once stuck
  std::vector<PendingCommand> pending_;
  uint64_t now_ns_ = 0;
  uint64_t tick_ns_ = 0;
  uint64_t step_ns_ = 0;
  uint64_t tick_index_ = 0;
  uint64_t step_index_ = 0;
  uint32_t board_tick_ = 0;
  // Outbox ring: every joint's frames of a few ticks (a node queues at most 8 per tick).
  static constexpr std::size_t kOutboxFrames = 256;
  std::array<TimedFrame, kOutboxFrames> outbox_{};
  std::size_t outbox_head_ = 0;
  std::size_t outbox_count_ = 0;
  uint64_t outbox_overflows_ = 0;
};

}  // namespace ltp::sim
