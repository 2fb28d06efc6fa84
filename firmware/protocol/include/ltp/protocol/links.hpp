// The two ends of the bus: what a joint and the host make of the frames they receive. Each
// end decodes every frame meant for it, counts every rejected one in its DecodeErrors (the
// joint reports them in its diagnostics, the host logs them) and changes its state only on a
// valid frame. Frames meant for others (another joint's references, the joints' own states
// seen by a joint) are ignored without counting.
#pragma once

#include <cstdint>

#include "ltp/protocol/messages.hpp"
#include "ltp/protocol/parameters.hpp"

namespace ltp::protocol {

enum class JointEvent : uint8_t {
  none,
  sync,
  reference,
  mode_command,
  emergency_stop,
  parameter_request
};

// The cycle on a joint: classic buses need the Sync (it starts the reference chunk stream and
// carries the sequence). On FD buses each reference part carries the sequence itself, so the
// Sync is optional: when the host sends Syncs, a part must carry the last Sync's sequence;
// when it sends none, a part must be newer than the last accepted one (1..127 ahead, modulo
// 256). Either way a stale or repeated-out-of-order part is a bad_sequence.
class JointLink {
 public:
  JointLink(uint8_t joint, Profile profile) : joint_(joint), profile_(profile) {}

  // One received frame. `event` says what it brought; the matching accessor holds it.
  DecodeStatus receive(const CanFrame& frame, JointEvent& event);

  uint8_t joint() const { return joint_; }
  // How this joint's references are scaled (its parameter block's wire_* fields). Invalid
  // scales are refused (false) and the old ones stay.
  bool set_wire_scales(const WireScales& scales);
  const WireScales& wire_scales() const { return scales_; }
  // The newest complete reference, and the sequence of the cycle it belongs to.
  bool has_reference() const { return have_reference_; }
  const JointReference& reference() const { return reference_; }
  uint8_t reference_sequence() const { return reference_sequence_; }
  uint8_t last_sync_sequence() const { return sync_sequence_; }
  const ModeCommand& mode_command() const { return mode_command_; }
  const EmergencyStop& emergency_stop() const { return emergency_stop_; }
  const ParameterRequest& parameter_request() const { return parameter_request_; }
  const DecodeErrors& errors() const { return errors_; }

 private:
  DecodeStatus receive_classic_chunk(const CanFrame& frame, JointEvent& event);
  bool mode_command_in_cycle(uint8_t sequence) const;
  DecodeStatus receive_fd_part(const CanFrame& frame, JointEvent& event);

  uint8_t joint_;
  Profile profile_;
  WireScales scales_;
  DecodeErrors errors_;
  bool have_sync_ = false;
  uint8_t sync_sequence_ = 0;
  // Classic: the chunk expected next in this cycle, and this joint's record as it arrives.
  uint8_t next_chunk_ = 0;
  bool stream_ended_ = false;
  uint8_t record_[kReferenceRecordBytes] = {};
  uint8_t record_bytes_received_ = 0;
  JointReference reference_{};
  bool have_reference_ = false;
  uint8_t reference_sequence_ = 0;
  ModeCommand mode_command_;
  EmergencyStop emergency_stop_;
  ParameterRequest parameter_request_;
};

enum class HostEvent : uint8_t { none, state, fault_report, emergency_stop, parameter_response };

class HostLink {
 public:
  explicit HostLink(uint8_t joint_count) : joint_count_(joint_count) {}

  DecodeStatus receive(const CanFrame& frame, HostEvent& event);

  // How joint 1..14's states are scaled (the wire_* fields of the block it runs); false and no
  // change for a joint out of range or invalid scales.
  bool set_wire_scales(uint8_t joint, const WireScales& scales);
  const WireScales& wire_scales(uint8_t joint) const { return scales_[index(joint)]; }

  // The newest state of joint 1..joint_count, and how many valid ones arrived.
  const JointState& state(uint8_t joint) const { return states_[index(joint)]; }
  uint32_t states_received(uint8_t joint) const { return states_received_[index(joint)]; }
  const FaultReport& fault_report() const { return fault_report_; }
  const EmergencyStop& emergency_stop() const { return emergency_stop_; }
  const ParameterResponse& parameter_response() const { return parameter_response_; }
  const DecodeErrors& errors() const { return errors_; }

 private:
  static uint8_t index(uint8_t joint) {
    return joint >= 1 && joint <= kMaxJoints ? static_cast<uint8_t>(joint - 1) : 0;
  }

  uint8_t joint_count_;
  DecodeErrors errors_;
  WireScales scales_[kMaxJoints] = {};
  JointState states_[kMaxJoints] = {};
  uint32_t states_received_[kMaxJoints] = {};
  FaultReport fault_report_;
  EmergencyStop emergency_stop_;
  ParameterResponse parameter_response_;
};

}  // namespace ltp::protocol
