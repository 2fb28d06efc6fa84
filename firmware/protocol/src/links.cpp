#include "ltp/protocol/links.hpp"

namespace ltp::protocol {
namespace {

bool in_block(uint32_t id, uint32_t base, uint32_t count) {
  return id >= base && id < base + count;
}

}  // namespace

bool JointLink::set_wire_scales(const WireScales& scales) {
  if (!is_valid(scales)) return false;
  scales_ = scales;
  return true;
}

bool HostLink::set_wire_scales(uint8_t joint, const WireScales& scales) {
  if (joint < 1 || joint > kMaxJoints || !is_valid(scales)) return false;
  scales_[joint - 1] = scales;
  return true;
}

DecodeStatus JointLink::receive(const CanFrame& frame, JointEvent& event) {
  event = JointEvent::none;
  DecodeStatus status = DecodeStatus::ok;
  const uint32_t id = frame.id;
  if (joint_ < 1 || joint_ > kMaxJoints) {
    status = DecodeStatus::out_of_range;  // a link configured for a joint that cannot exist
  } else if (frame.extended) {
    status = DecodeStatus::unknown_identifier;
  } else if (id == kIdEmergencyStop) {
    EmergencyStop m;
    status = decode(frame, m);
    if (status == DecodeStatus::ok) {
      emergency_stop_ = m;
      event = JointEvent::emergency_stop;
    }
  } else if (id == kIdModeCommand) {
    ModeCommand m;
    status = decode(frame, m);
    if (status == DecodeStatus::ok && !mode_command_in_cycle(m.sequence))
      status = DecodeStatus::bad_sequence;
    if (status == DecodeStatus::ok && (m.joint == 0 || m.joint == joint_)) {
      mode_command_ = m;
      event = JointEvent::mode_command;
    }
  } else if (id == kIdSync) {
    Sync m;
    status = decode(frame, m);
    if (status == DecodeStatus::ok) {
      have_sync_ = true;
      sync_sequence_ = m.sequence;
      next_chunk_ = 0;
      stream_ended_ = false;
      record_bytes_received_ = 0;
      event = JointEvent::sync;
    }
  } else if (in_block(id, kIdReferenceFdBase, kFdReferenceParts)) {
    status = receive_fd_part(frame, event);
  } else if (in_block(id, kIdReferenceClassicBase, kClassicReferenceChunks)) {
    status = receive_classic_chunk(frame, event);
  } else if (in_block(id, kIdParameterRequestBase + 1, kMaxJoints)) {
    if (id == kIdParameterRequestBase + joint_) {
      ParameterRequest m;
      status = decode(frame, m);
      if (status == DecodeStatus::ok) {
        parameter_request_ = m;
        event = JointEvent::parameter_request;
      }
    }
  } else if (in_block(id, kIdFaultReportBase + 1, kMaxJoints) ||
             in_block(id, kIdStateBase + 1, kMaxJoints) ||
             in_block(id, kIdParameterResponseBase + 1, kMaxJoints)) {
    // Other joints' traffic.
  } else {
    status = DecodeStatus::unknown_identifier;
  }
  errors_.count(status);
  return status;
}

// The host sends a cycle's mode command just before its Sync (or, on FD without Syncs, before
// its first reference part): the command carries that cycle's sequence, which is the last one
// this joint saw plus one, or the last one itself if the Sync came first. Before the first
// cycle the joint has nothing to compare with, and takes none.
bool JointLink::mode_command_in_cycle(uint8_t sequence) const {
  const bool have_cycle = have_sync_ || have_reference_;
  if (!have_cycle) return false;
  const uint8_t last = have_sync_ ? sync_sequence_ : reference_sequence_;
  return sequence == last || sequence == static_cast<uint8_t>(last + 1);
}

DecodeStatus JointLink::receive_fd_part(const CanFrame& frame, JointEvent& event) {
  if (profile_ != Profile::fd) return DecodeStatus::unknown_identifier;
  const uint8_t part = static_cast<uint8_t>(frame.id - kIdReferenceFdBase);
  if ((joint_ - 1) / kReferencesPerFdPart != part) return DecodeStatus::ok;  // not ours
  uint8_t sequence = 0;
  JointReference r;
  const DecodeStatus status = decode_fd_reference(frame, joint_, sequence, r, scales_);
  if (status != DecodeStatus::ok) return status;
  if (have_sync_) {
    // The host sends Syncs: the part must belong to the cycle the last one opened.
    if (sequence != sync_sequence_) return DecodeStatus::bad_sequence;
  } else if (have_reference_) {
    // No Syncs on this FD bus (the part's own sequence marks the cycle): a part must be newer
    // than the last accepted one, by 1..127 cycles modulo 256; a repeat or an old part is not.
    const auto ahead = static_cast<uint8_t>(sequence - reference_sequence_);
    if (ahead == 0 || ahead > 127) return DecodeStatus::bad_sequence;
  }
  have_reference_ = true;
  reference_ = r;
  reference_sequence_ = sequence;
  event = JointEvent::reference;
  return DecodeStatus::ok;
}

DecodeStatus JointLink::receive_classic_chunk(const CanFrame& frame, JointEvent& event) {
  if (profile_ != Profile::classic || frame.fd) return DecodeStatus::unknown_identifier;
  const uint8_t chunk = static_cast<uint8_t>(frame.id - kIdReferenceClassicBase);
  if (frame.length == 0 || frame.length > 8) return DecodeStatus::wrong_length;
  if (!have_sync_ || stream_ended_ || chunk != next_chunk_) {
    // Lost or reordered chunk: nothing more of this cycle can be trusted.
    have_sync_ = false;
    return DecodeStatus::bad_sequence;
  }
  const uint32_t first = uint32_t{chunk} * 8;
  const uint32_t last = first + frame.length;  // exclusive
  const uint32_t mine_first = uint32_t{joint_ - 1u} * kReferenceRecordBytes;
  const uint32_t mine_last = mine_first + kReferenceRecordBytes;
  // The stream ends with a short chunk; it must still reach the end of this joint's record.
  if (frame.length < 8 && last < mine_last && last > mine_first) return DecodeStatus::wrong_length;
  ++next_chunk_;
  stream_ended_ = frame.length < 8;
  for (uint32_t b = first; b < last; ++b) {
    if (b >= mine_first && b < mine_last) {
      record_[b - mine_first] = frame.data[b - first];
      ++record_bytes_received_;
    }
  }
  if (record_bytes_received_ == kReferenceRecordBytes && last >= mine_last && first < mine_last) {
    reference_ = decode_reference_record(record_, scales_);
    reference_sequence_ = sync_sequence_;
    have_reference_ = true;
    event = JointEvent::reference;
  }
  return DecodeStatus::ok;
}

DecodeStatus HostLink::receive(const CanFrame& frame, HostEvent& event) {
  event = HostEvent::none;
  DecodeStatus status = DecodeStatus::ok;
  const uint32_t id = frame.id;
  if (frame.extended) {
    status = DecodeStatus::unknown_identifier;
  } else if (id == kIdEmergencyStop) {
    EmergencyStop m;
    status = decode(frame, m);
    if (status == DecodeStatus::ok) {
      emergency_stop_ = m;
      event = HostEvent::emergency_stop;
    }
  } else if (in_block(id, kIdStateBase + 1, kMaxJoints)) {
    JointState m;
    status = decode(frame, m, scales_[index(static_cast<uint8_t>(id - kIdStateBase))]);
    if (status == DecodeStatus::ok && m.joint > joint_count_)
      status = DecodeStatus::unknown_identifier;
    if (status == DecodeStatus::ok) {
      states_[index(m.joint)] = m;
      ++states_received_[index(m.joint)];
      event = HostEvent::state;
    }
  } else if (in_block(id, kIdFaultReportBase + 1, kMaxJoints)) {
    FaultReport m;
    status = decode(frame, m);
    if (status == DecodeStatus::ok && m.joint > joint_count_)
      status = DecodeStatus::unknown_identifier;
    if (status == DecodeStatus::ok) {
      fault_report_ = m;
      event = HostEvent::fault_report;
    }
  } else if (in_block(id, kIdParameterResponseBase + 1, kMaxJoints)) {
    ParameterResponse m;
    status = decode(frame, m);
    if (status == DecodeStatus::ok) {
      parameter_response_ = m;
      event = HostEvent::parameter_response;
    }
  } else if (id == kIdModeCommand || id == kIdSync ||
             in_block(id, kIdReferenceFdBase, kFdReferenceParts) ||
             in_block(id, kIdReferenceClassicBase, kClassicReferenceChunks) ||
             in_block(id, kIdParameterRequestBase + 1, kMaxJoints)) {
    // The host's own frames, seen again (loopback or a second host tool on the bus).
  } else {
    status = DecodeStatus::unknown_identifier;
  }
  errors_.count(status);
  return status;
}

}  // namespace ltp::protocol
