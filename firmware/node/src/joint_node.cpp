#include "ltp/node/joint_node.hpp"

#include "ltp/joint/parameters.hpp"

namespace ltp::node {
namespace {

// A wire value converted to the module's format; "no value" stays "no value" (INT32_MIN raw,
// which a left shift would also saturate to, but the intent is explicit here).
template <int To>
fx::Q<To> from_wire(Q16 value) {
  if (value == protocol::kNoValue) return fx::Q<To>::min();
  return fx::convert<To>(value);
}

static_assert(joint::kWireTorqueLsbExponentMin == protocol::kTorqueLsbExponentMin &&
                  joint::kWireTorqueLsbExponentMax == protocol::kTorqueLsbExponentMax &&
                  joint::kWireMomentumLsbExponentMin == protocol::kMomentumLsbExponentMin &&
                  joint::kWireMomentumLsbExponentMax == protocol::kMomentumLsbExponentMax &&
                  joint::kWireInertiaMinExponentMin == protocol::kInertiaMinExponentMin &&
                  joint::kWireInertiaMinExponentMax == protocol::kInertiaMinExponentMax,
              "the module's wire-scale ranges are the protocol's");
static_assert(protocol::WireScales{}.torque_lsb_exponent ==
                      joint::JointParameters{}.wire_torque_lsb_exponent &&
                  protocol::WireScales{}.momentum_lsb_exponent ==
                      joint::JointParameters{}.wire_momentum_lsb_exponent &&
                  protocol::WireScales{}.inertia_min_exponent ==
                      joint::JointParameters{}.wire_inertia_min_exponent,
              "the protocol's default scales are the default block's");

}  // namespace

protocol::WireScales wire_scales(const joint::JointParameters& p) {
  protocol::WireScales w;
  w.torque_lsb_exponent = p.wire_torque_lsb_exponent;
  w.momentum_lsb_exponent = p.wire_momentum_lsb_exponent;
  w.inertia_min_exponent = p.wire_inertia_min_exponent;
  return w;
}

joint::Mode to_joint_mode(protocol::JointMode mode) {
  switch (mode) {
    case protocol::JointMode::off:
      return joint::Mode::kOff;
    case protocol::JointMode::passive_lead_through:
      return joint::Mode::kPassiveLeadThrough;
    case protocol::JointMode::active_lead_through:
      return joint::Mode::kActiveLeadThrough;
    case protocol::JointMode::position_hold:
      return joint::Mode::kPositionHold;
    case protocol::JointMode::trajectory_replay:
      return joint::Mode::kTrajectoryReplay;
    case protocol::JointMode::safe_stop:
      return joint::Mode::kSafeStop;
  }
  return joint::Mode::kSafeStop;  // unreachable: the decoders admit only the values above
}

protocol::JointMode to_protocol_mode(joint::Mode mode) {
  switch (mode) {
    case joint::Mode::kOff:
      return protocol::JointMode::off;
    case joint::Mode::kPassiveLeadThrough:
      return protocol::JointMode::passive_lead_through;
    case joint::Mode::kActiveLeadThrough:
      return protocol::JointMode::active_lead_through;
    case joint::Mode::kPositionHold:
      return protocol::JointMode::position_hold;
    case joint::Mode::kTrajectoryReplay:
      return protocol::JointMode::trajectory_replay;
    case joint::Mode::kSafeStop:
      return protocol::JointMode::safe_stop;
  }
  return protocol::JointMode::safe_stop;
}

joint::HostCommand to_host_command(const protocol::JointReference& r, uint8_t sequence) {
  joint::HostCommand c;
  c.position_ref_rad = from_wire<24>(r.q_ref_rad);
  c.velocity_ref_rad_s = from_wire<20>(r.qd_ref_rad_s);
  c.gravity_torque_nm = from_wire<16>(r.gravity_torque_nm);
  c.inertia_kgm2 = r.inertia_kgm2;  // same formats: no conversion, "no value" stays
  c.coupled_momentum_nms = r.coupled_momentum_nms;
  c.model_torque_nm = from_wire<16>(r.model_torque_nm);
  c.sequence = sequence;
  return c;
}

protocol::JointState to_state_frame(uint8_t joint, const joint::JointState& s,
                                    uint8_t frame_counter) {
  protocol::JointState m;
  m.joint = joint;
  m.q_rad = fx::convert<16>(s.position_rad);
  m.qd_rad_s = fx::convert<16>(s.velocity_rad_s);
  m.motor_torque_nm = s.motor_torque_nm;
  m.tau_ext_nm = s.external_torque_nm;
  m.mode = to_protocol_mode(s.mode);
  m.fault = s.fault_flags != 0;
  m.sequence_echo = static_cast<uint8_t>(s.host_sequence & 3u);
  m.joint_counter = static_cast<uint8_t>(frame_counter & 3u);
  return m;
}

JointNode::JointNode(uint8_t joint, protocol::Profile profile)
    : profile_(profile),
      link_(joint, profile),
      parameters_(protocol::ParameterBlockAccess{
          this, &JointNode::serialize_block, &JointNode::apply_block, &JointNode::write_allowed}) {}

uint16_t JointNode::serialize_block(void* context, uint8_t* out, uint16_t capacity) {
  const auto* self = static_cast<const JointNode*>(context);
  return static_cast<uint16_t>(joint::serialize(self->module_.parameters(), out, capacity));
}

int16_t JointNode::apply_block(void* context, const uint8_t* block, uint16_t length) {
  auto* self = static_cast<JointNode*>(context);
  joint::JointParameters p;
  joint::ParameterError error = joint::deserialize(block, length, &p);
  if (error == joint::ParameterError::kOk) error = self->module_.load_parameters(p);
  return static_cast<int16_t>(error);
}

bool JointNode::write_allowed(void* context) {
  const auto* self = static_cast<const JointNode*>(context);
  const joint::Mode mode = self->module_.state().mode;
  return mode == joint::Mode::kOff || mode == joint::Mode::kSafeStop;
}

void JointNode::push(const protocol::CanFrame& frame) {
  if (queue_count_ >= kTransmitQueueFrames) {
    ++counters_.transmit_overflows;
    return;
  }
  queue_[(queue_head_ + queue_count_) % kTransmitQueueFrames] = frame;
  ++queue_count_;
}

bool JointNode::next_transmit(protocol::CanFrame& out) {
  if (queue_count_ == 0) return false;
  out = queue_[queue_head_];
  queue_head_ = static_cast<uint8_t>((queue_head_ + 1) % kTransmitQueueFrames);
  --queue_count_;
  return true;
}

void JointNode::open_cycle(uint8_t sequence) {
  if (have_cycle_ && sequence == cycle_sequence_) return;
  have_cycle_ = true;
  cycle_sequence_ = sequence;
  state_due_ = true;
}

void JointNode::handle_mode_command(const protocol::ModeCommand& command) {
  const joint::ModeError error = command.kind == protocol::ModeCommandKind::rearm
                                     ? module_.rearm()
                                     : module_.request_mode(to_joint_mode(command.mode));
  last_mode_error_ = error;
  if (error != joint::ModeError::kOk) ++counters_.mode_requests_rejected;
}

protocol::DecodeStatus JointNode::receive(const protocol::CanFrame& frame, uint32_t board_tick) {
  // The scales of the block the module runs, however it was loaded (CAN transfer or flash).
  link_.set_wire_scales(wire_scales(module_.parameters()));
  protocol::JointEvent event = protocol::JointEvent::none;
  const protocol::DecodeStatus status = link_.receive(frame, event);
  if (status != protocol::DecodeStatus::ok) return status;
  switch (event) {
    case protocol::JointEvent::none:
      break;
    case protocol::JointEvent::sync:
      open_cycle(link_.last_sync_sequence());
      break;
    case protocol::JointEvent::reference: {
      // On FD buses without Syncs the reference part opens the cycle (same sequence as a
      // Sync that came before it: no second state frame).
      open_cycle(link_.reference_sequence());
      const joint::CommandError error = module_.accept_host_command(
          to_host_command(link_.reference(), link_.reference_sequence()), board_tick);
      last_command_error_ = error;
      if (error == joint::CommandError::kOk) {
        ++counters_.references_accepted;
      } else {
        ++counters_.references_rejected;
      }
      break;
    }
    case protocol::JointEvent::mode_command:
      handle_mode_command(link_.mode_command());
      break;
    case protocol::JointEvent::emergency_stop:
      module_.request_mode(joint::Mode::kSafeStop);
      break;
    case protocol::JointEvent::parameter_request: {
      ++counters_.parameter_requests;
      push(protocol::encode(profile_, parameters_.handle(link_.parameter_request())));
      break;
    }
  }
  return status;
}

void JointNode::check_current_sensor(Q16 measured_a, Q16 commanded_a) {
  // A reading shows the command of the tick before (the current loop acts between ticks): the
  // span is taken over the commands the frozen readings should have shown.
  const int32_t measured = measured_a.raw();
  const int32_t shown = previous_command_raw_;
  previous_command_raw_ = commanded_a.raw();
  if (measured != frozen_current_raw_) {
    frozen_current_raw_ = measured;
    frozen_current_ticks_ = 0;
    frozen_command_min_raw_ = shown;
    frozen_command_max_raw_ = shown;
    return;
  }
  if (frozen_current_ticks_ < UINT16_MAX) ++frozen_current_ticks_;
  if (shown < frozen_command_min_raw_) frozen_command_min_raw_ = shown;
  if (shown > frozen_command_max_raw_) frozen_command_max_raw_ = shown;
  const int64_t span = int64_t{frozen_command_max_raw_} - frozen_command_min_raw_;
  if (frozen_current_ticks_ >= kFrozenCurrentTicks &&
      span > module_.parameters().current_limit_a.raw() / kCommandSpanDivisor &&
      (module_.state().fault_flags & joint::fault::kCurrentSensor) == 0) {
    module_.latch_fault(joint::fault::kCurrentSensor);
  }
}

Q16 JointNode::tick(const joint::BoardInputs& in) {
  const Q16 current_a = module_.tick(in);
  check_current_sensor(in.motor_current_a, current_a);
  const joint::JointState s = module_.state();
  // Flags cleared by a re-arm may be reported again when they latch again.
  reported_fault_flags_ = static_cast<uint16_t>(reported_fault_flags_ & s.fault_flags);
  const auto new_flags = static_cast<uint16_t>(s.fault_flags & ~reported_fault_flags_);
  if (new_flags != 0) {
    protocol::FaultReport report;
    report.joint = link_.joint();
    report.fault_flags = s.fault_flags;
    report.mode = to_protocol_mode(s.mode);
    report.detail_code = (new_flags & joint::fault::kBadHostCommand) != 0
                             ? static_cast<uint8_t>(last_command_error_)
                             : 0;
    report.joint_counter = static_cast<uint16_t>(s.joint_counter & 0xFFFFu);
    push(protocol::encode(profile_, report));
    ++counters_.fault_reports_queued;
    reported_fault_flags_ = s.fault_flags;
  }
  if (state_due_) {
    state_due_ = false;
    link_.set_wire_scales(
        wire_scales(module_.parameters()));  // a block loaded since the last frame
    push(protocol::encode(profile_, to_state_frame(link_.joint(), s, state_frames_sent_),
                          link_.wire_scales()));
    ++state_frames_sent_;
    ++counters_.state_frames_queued;
  }
  return current_a;
}

}  // namespace ltp::node
