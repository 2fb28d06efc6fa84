// JointNode: the one glue between the CAN codec (firmware/protocol) and the joint module
// (firmware/joint). The simulator, the STM32 board's main loop and the SocketCAN joint
// simulator each run one JointNode per joint; nothing else converts between wire values and
// the module's formats.
//
// Use, from the board's point of view:
//   node.receive(frame, board_tick);   // every received frame, with the tick it arrived at
//   current_a = node.tick(inputs);     // once per control tick
//   while (node.next_transmit(frame)) send(frame);
//
// What it does with a frame (JointLink decodes, counts rejects and never changes state on a bad
// frame; frames for other joints are ignored):
//   Sync              opens a host cycle: the next tick() queues one state frame (the state
//                     after that tick). On FD buses a reference part of a sequence not yet
//                     answered opens the cycle too, so a host may leave the Sync out there
//                     (a Sync and a part of the same sequence give one state frame, not two).
//   references        converted (below) and handed to JointModule::accept_host_command with the
//                     arrival tick; a rejected command latches kBadHostCommand, reported in a
//                     FaultReport whose detail_code is the joint::CommandError
//   ModeCommand       set_mode -> JointModule::request_mode, rearm -> JointModule::rearm
//   EmergencyStop     JointModule::request_mode(kSafeStop)
//   parameter request answered by the ParameterServer, whose block is joint::serialize() of the
//                     module's JointParameters; a written block is joint::deserialize()d and
//                     loaded with JointModule::load_parameters; either's ParameterError is the
//                     response's module_error; a write is allowed only in off or safe stop.
// After each tick, newly latched fault flags queue a FaultReport (once per new flag set).
//
// Wire (protocol Q16) to joint::HostCommand, all exact except where noted:
//   q_ref_rad            Q16 -> Q24  (<< 8, exact; the wire's +-8 rad fits Q24's +-128)
//   qd_ref_rad_s         Q16 -> Q20  (<< 4, exact)
//   gravity_torque_nm    Q16 -> Q16
//   inertia_kgm2         Q16 -> Q20  (<< 4, exact)
//   coupled_momentum_nms Q16 -> Q16
//   model_torque_nm      Q16 -> Q16
//   sequence             the FD part's sequence byte, or the classic cycle's Sync sequence
//   "no value" (protocol::kNoValue = Q16::min()) -> INT32_MIN raw in the target format, which
//   the module rejects as kMissingValue.
// joint::JointState to the state frame:
//   position Q24 -> Q16, velocity Q20 -> Q16 (round half up), then the signal's resolution
//   and saturation (fields.hpp); mode mapped; fault = any latched flag; sequence_echo = the
//   last accepted host sequence mod 4; joint_counter = state frames sent mod 4 (the host sees
//   a lost state frame as a gap).
//
// Firmware rules: no heap, a fixed transmit queue (kTransmitQueueFrames); when it is full the
// new frame is dropped and counted (transmit_overflows).
#pragma once

#include <cstdint>

#include "ltp/joint/joint_module.hpp"
#include "ltp/protocol/links.hpp"
#include "ltp/protocol/messages.hpp"
#include "ltp/protocol/parameters.hpp"

namespace ltp::node {

using fx::Q16;

// The mode mapping, both ways (total: every value of each enum has its counterpart).
joint::Mode to_joint_mode(protocol::JointMode mode);
protocol::JointMode to_protocol_mode(joint::Mode mode);

// The wire scales a parameter block states (its wire_* fields).
protocol::WireScales wire_scales(const joint::JointParameters& parameters);

// The conversions above, exposed for the tests and the host side's own checks.
joint::HostCommand to_host_command(const protocol::JointReference& reference, uint8_t sequence);
protocol::JointState to_state_frame(uint8_t joint, const joint::JointState& state,
                                    uint8_t frame_counter);

struct NodeCounters {
  uint32_t references_accepted = 0;
  uint32_t references_rejected = 0;     // by the module (CommandError != kOk)
  uint32_t mode_requests_rejected = 0;  // request_mode / rearm returned an error
  uint32_t parameter_requests = 0;
  uint32_t state_frames_queued = 0;
  uint32_t fault_reports_queued = 0;
  uint32_t transmit_overflows = 0;  // frames dropped because the queue was full
};

class JointNode {
 public:
  static constexpr uint8_t kTransmitQueueFrames = 8;

  // joint: 1..14 (a link for another number rejects every frame as out_of_range).
  JointNode(uint8_t joint, protocol::Profile profile);
  // The parameter server keeps a pointer to this node: not copyable, not movable.
  JointNode(const JointNode&) = delete;
  JointNode& operator=(const JointNode&) = delete;

  // One received frame and the board tick at which it arrived. Returns the link's verdict.
  protocol::DecodeStatus receive(const protocol::CanFrame& frame, uint32_t board_tick);

  // One control tick of the module; returns its current command [A]. Queues the state frame
  // if a Sync came since the last tick, and a FaultReport if new fault flags latched.
  Q16 tick(const joint::BoardInputs& in);

  // The oldest queued frame, if any.
  bool next_transmit(protocol::CanFrame& out);

  uint8_t joint() const { return link_.joint(); }
  protocol::Profile profile() const { return profile_; }
  const joint::JointModule& module() const { return module_; }
  // For set-up before the first tick (e.g. loading a joint's parameters from flash).
  joint::JointModule& module() { return module_; }
  const protocol::JointLink& link() const { return link_; }
  const NodeCounters& counters() const { return counters_; }
  joint::CommandError last_command_error() const { return last_command_error_; }
  joint::ModeError last_mode_error() const { return last_mode_error_; }
  uint8_t queued_frames() const { return queue_count_; }

 private:
  static uint16_t serialize_block(void* context, uint8_t* out, uint16_t capacity);
  static int16_t apply_block(void* context, const uint8_t* block, uint16_t length);
  static bool write_allowed(void* context);

  void push(const protocol::CanFrame& frame);
  void handle_mode_command(const protocol::ModeCommand& command);
  void open_cycle(uint8_t sequence);

  // The current sensor check (joint::fault::kCurrentSensor): a sensor whose raw reading stays
  // the same for kFrozenCurrentTicks ticks while the command spans more than the current limit
  // / kCommandSpanDivisor is stuck. A live sensor moves with the command (the current loop is
  // faster than a tick) and with its own noise; a constant command proves nothing.
  static constexpr uint16_t kFrozenCurrentTicks = 16;  // 4 ms at 4 kHz
  static constexpr int32_t kCommandSpanDivisor =
      32;  // 3 A limit: 94 mA, 48 steps of a 12-bit +-4 A ADC
  void check_current_sensor(Q16 measured_a, Q16 commanded_a);

  protocol::Profile profile_;
  joint::JointModule module_;
  int32_t frozen_current_raw_ = INT32_MIN;
  uint16_t frozen_current_ticks_ = 0;
  int32_t frozen_command_min_raw_ = 0;
  int32_t frozen_command_max_raw_ = 0;
  int32_t previous_command_raw_ = 0;
  protocol::JointLink link_;
  protocol::ParameterServer parameters_;
  NodeCounters counters_;
  joint::CommandError last_command_error_ = joint::CommandError::kOk;
  joint::ModeError last_mode_error_ = joint::ModeError::kOk;
  bool state_due_ = false;
  bool have_cycle_ = false;
  uint8_t cycle_sequence_ = 0;         // sequence of the cycle last answered (Sync or FD part)
  uint8_t state_frames_sent_ = 0;      // modulo 256; the wire carries it modulo 4
  uint16_t reported_fault_flags_ = 0;  // flags already sent in a FaultReport
  protocol::CanFrame queue_[kTransmitQueueFrames] = {};
  uint8_t queue_head_ = 0;
  uint8_t queue_count_ = 0;
};

}  // namespace ltp::node
