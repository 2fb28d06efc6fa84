#include "ltp/protocol/messages.hpp"

#include "ltp/crc/crc8.hpp"

namespace ltp::protocol {
namespace {

bool joint_in_range(uint32_t joint) {
  return joint >= 1 && joint <= kMaxJoints;
}

// The FD frame length of a part holding `records` records after its two header bytes.
uint8_t fd_part_length(uint8_t records) {
  return fd_length_for_payload(
      static_cast<uint8_t>(kFdReferenceHeaderBytes + records * kReferenceRecordBytes));
}

}  // namespace

bool is_valid(const WireScales& w) {
  return w.torque_lsb_exponent >= kTorqueLsbExponentMin &&
         w.torque_lsb_exponent <= kTorqueLsbExponentMax &&
         w.momentum_lsb_exponent >= kMomentumLsbExponentMin &&
         w.momentum_lsb_exponent <= kMomentumLsbExponentMax &&
         w.inertia_min_exponent >= kInertiaMinExponentMin &&
         w.inertia_min_exponent <= kInertiaMinExponentMax;
}

// By name, compared as text: the same literal may sit at different addresses in different
// translation units (an unoptimised build does not merge them).
static bool same_name(const char* a, const char* b) {
  while (*a != '\0' && *a == *b) {
    ++a;
    ++b;
  }
  return *a == *b;
}

SignalSpec scaled_signal(const SignalSpec& s, const WireScales& w) {
  if (same_name(s.name, kRefGravity.name) || same_name(s.name, kRefModelTorque.name) ||
      same_name(s.name, kStateTauExt.name)) {
    return with_lsb(s, w.torque_lsb_exponent);
  }
  if (same_name(s.name, kStateMotorTorque.name)) return with_lsb(s, motor_torque_lsb_exponent(w));
  if (same_name(s.name, kRefCoupledMomentum.name)) return with_lsb(s, w.momentum_lsb_exponent);
  return s;
}

// The minifloat's unit: 2^(inertia_min_exponent) in Q26 raw is 1 << (e + 26); e >= -17 keeps
// each mantissa step a whole Q26 raw count (2^(e + 26 - 9) >= 1), e <= -3 keeps the largest
// code inside int32.
uint32_t inertia_code_raw(int64_t v, int frac_bits, const WireScales& w) {
  if (frac_bits < 26 || frac_bits > 40) return kInertiaNoValueCode;
  const int unit_shift =
      w.inertia_min_exponent + frac_bits;  // raw of the smallest value, as a shift
  if (v <= (int64_t{1} << unit_shift)) return 0;
  // The octave from the highest set bit: one CLZ instead of a loop.
  const int top_bit = 63 - __builtin_clzll(static_cast<uint64_t>(v));
  uint32_t octave = top_bit - unit_shift > 7 ? 7u : static_cast<uint32_t>(top_bit - unit_shift);
  const int step_shift =
      unit_shift + static_cast<int>(octave) - static_cast<int>(kInertiaMantissaBits);
  const int64_t above = v - (int64_t{1} << (unit_shift + static_cast<int>(octave)));
  int64_t mantissa =
      step_shift > 0 ? (above + (int64_t{1} << (step_shift - 1))) >> step_shift : above;
  if (mantissa >= (int64_t{1} << kInertiaMantissaBits)) {  // rounded up into the next octave
    mantissa = 0;
    ++octave;
  }
  const uint32_t code = octave >= 8
                            ? kInertiaNoValueCode
                            : (octave << kInertiaMantissaBits) | static_cast<uint32_t>(mantissa);
  return code >= kInertiaNoValueCode ? kInertiaNoValueCode - 1 : code;
}

uint32_t inertia_code(fx::Q<26> inertia, const WireScales& w) {
  if (inertia.raw() == kNoValueRaw) return kInertiaNoValueCode;
  return inertia_code_raw(inertia.raw(), 26, w);
}

fx::Q<26> inertia_from_code(uint32_t code, const WireScales& w) {
  if (code >= kInertiaNoValueCode) return fx::Q<26>::from_raw(kNoValueRaw);
  const uint32_t octave = code >> kInertiaMantissaBits;
  const uint32_t mantissa = code & ((1u << kInertiaMantissaBits) - 1u);
  const int shift = w.inertia_min_exponent + 26 + static_cast<int>(octave) -
                    static_cast<int>(kInertiaMantissaBits);
  const int64_t raw = (int64_t{1 << kInertiaMantissaBits} + mantissa) << shift;
  return fx::Q<26>::from_raw(fx::saturate_i32(raw));
}

double inertia_wire_min(const WireScales& w) {
  double v = 1.0;
  for (int e = w.inertia_min_exponent; e < 0; ++e) v *= 0.5;
  for (int e = w.inertia_min_exponent; e > 0; --e) v *= 2.0;
  return v;
}
double inertia_wire_max(const WireScales& w) {
  // The largest code below "no value": octave 7, mantissa 510.
  return inertia_wire_min(w) * 128.0 * (1.0 + 510.0 / 512.0);
}

void DecodeErrors::count(DecodeStatus status) {
  switch (status) {
    case DecodeStatus::ok:
      break;
    case DecodeStatus::wrong_length:
      ++wrong_length;
      break;
    case DecodeStatus::unknown_identifier:
      ++unknown_identifier;
      break;
    case DecodeStatus::bad_crc:
      ++bad_crc;
      break;
    case DecodeStatus::bad_sequence:
      ++bad_sequence;
      break;
    case DecodeStatus::out_of_range:
      ++out_of_range;
      break;
  }
}

const char* to_string(DecodeStatus status) {
  switch (status) {
    case DecodeStatus::ok:
      return "ok";
    case DecodeStatus::wrong_length:
      return "wrong length";
    case DecodeStatus::unknown_identifier:
      return "unknown identifier";
    case DecodeStatus::bad_crc:
      return "bad CRC";
    case DecodeStatus::bad_sequence:
      return "bad sequence";
    case DecodeStatus::out_of_range:
      return "out-of-range value";
  }
  return "?";
}

CanFrame make_frame(Profile profile, uint32_t id, uint8_t length) {
  CanFrame f;
  f.id = id;
  f.fd = profile == Profile::fd;
  f.bit_rate_switch = f.fd;
  f.length = f.fd ? fd_length_for_payload(length)
                  : (length > kClassicMaxLength ? kClassicMaxLength : length);
  return f;
}

// ---- emergency stop: source u8, reason u8 ----------------------------------------------------
CanFrame encode(Profile profile, const EmergencyStop& m) {
  CanFrame f = make_frame(profile, kIdEmergencyStop, kEmergencyStopBytes);
  encode_uint(f.data, kStopSource, m.source_node);
  encode_uint(f.data, kStopReasonSignal, static_cast<uint32_t>(m.reason));
  return f;
}

DecodeStatus decode(const CanFrame& f, EmergencyStop& out) {
  if (f.extended || f.id != kIdEmergencyStop) return DecodeStatus::unknown_identifier;
  if (f.length != kEmergencyStopBytes) return DecodeStatus::wrong_length;
  const uint32_t source = decode_uint(f.data, kStopSource);
  const uint32_t reason = decode_uint(f.data, kStopReasonSignal);
  if (source > kMaxJoints || reason >= kStopReasonCount) return DecodeStatus::out_of_range;
  out.source_node = static_cast<uint8_t>(source);
  out.reason = static_cast<StopReason>(reason);
  return DecodeStatus::ok;
}

// ---- fault report: flags u32, mode u8, detail u8, counter u16 --------------------------------
CanFrame encode(Profile profile, const FaultReport& m) {
  CanFrame f = make_frame(profile, kIdFaultReportBase + m.joint, kFaultReportBytes);
  encode_uint(f.data, kFaultFlags, m.fault_flags);
  encode_uint(f.data, kFaultMode, static_cast<uint8_t>(m.mode));
  encode_uint(f.data, kFaultDetail, m.detail_code);
  encode_uint(f.data, kFaultCounter, m.joint_counter);
  return f;
}

DecodeStatus decode(const CanFrame& f, FaultReport& out) {
  if (f.extended || f.id < kIdFaultReportBase || !joint_in_range(f.id - kIdFaultReportBase)) {
    return DecodeStatus::unknown_identifier;
  }
  if (f.length != kFaultReportBytes) return DecodeStatus::wrong_length;
  const uint32_t mode = decode_uint(f.data, kFaultMode);
  if (mode >= kJointModeCount) return DecodeStatus::out_of_range;
  out.joint = static_cast<uint8_t>(f.id - kIdFaultReportBase);
  out.fault_flags = decode_uint(f.data, kFaultFlags);
  out.mode = static_cast<JointMode>(mode);
  out.detail_code = static_cast<uint8_t>(decode_uint(f.data, kFaultDetail));
  out.joint_counter = static_cast<uint16_t>(decode_uint(f.data, kFaultCounter));
  return DecodeStatus::ok;
}

// ---- mode command: joint u8, kind u8, mode u8 ------------------------------------------------
uint8_t mode_command_crc(const uint8_t* payload) {
  const uint8_t covered[6] = {static_cast<uint8_t>(kModeCommandDataId & 0xFF),
                              static_cast<uint8_t>(kModeCommandDataId >> 8),
                              payload[0],
                              payload[1],
                              payload[2],
                              payload[3]};
  return crc::crc8_sae_j1850(covered, sizeof covered);
}

CanFrame encode(Profile profile, const ModeCommand& m) {
  CanFrame f = make_frame(profile, kIdModeCommand, kModeCommandBytes);
  encode_uint(f.data, kModeJoint, m.joint);
  encode_uint(f.data, kModeKind, static_cast<uint32_t>(m.kind));
  encode_uint(f.data, kModeMode, static_cast<uint32_t>(m.mode));
  encode_uint(f.data, kModeSequence, m.sequence);
  encode_uint(f.data, kModeCrc, mode_command_crc(f.data));
  return f;
}

DecodeStatus decode(const CanFrame& f, ModeCommand& out) {
  if (f.extended || f.id != kIdModeCommand) return DecodeStatus::unknown_identifier;
  if (f.length != kModeCommandBytes) return DecodeStatus::wrong_length;
  if (decode_uint(f.data, kModeCrc) != mode_command_crc(f.data)) return DecodeStatus::bad_crc;
  const uint32_t joint = decode_uint(f.data, kModeJoint);
  const uint32_t kind = decode_uint(f.data, kModeKind);
  const uint32_t mode = decode_uint(f.data, kModeMode);
  if (joint > kMaxJoints || kind >= kModeCommandKindCount || mode >= kJointModeCount)
    return DecodeStatus::out_of_range;
  out.joint = static_cast<uint8_t>(joint);
  out.kind = static_cast<ModeCommandKind>(kind);
  out.mode = static_cast<JointMode>(mode);
  out.sequence = static_cast<uint8_t>(decode_uint(f.data, kModeSequence));
  return DecodeStatus::ok;
}

// ---- sync: sequence u8 -----------------------------------------------------------------------
CanFrame encode(Profile profile, const Sync& m) {
  CanFrame f = make_frame(profile, kIdSync, kSyncBytes);
  encode_uint(f.data, kSyncSequence, m.sequence);
  return f;
}

DecodeStatus decode(const CanFrame& f, Sync& out) {
  if (f.extended || f.id != kIdSync) return DecodeStatus::unknown_identifier;
  if (f.length != kSyncBytes) return DecodeStatus::wrong_length;
  out.sequence = static_cast<uint8_t>(decode_uint(f.data, kSyncSequence));
  return DecodeStatus::ok;
}

// ---- joint state -----------------------------------------------------------------------------
CanFrame encode(Profile profile, const JointState& m, const WireScales& scales) {
  CanFrame f = make_frame(profile, kIdStateBase + m.joint, kStateBytes);
  encode_q16(f.data, kStateQ, m.q_rad);
  encode_q16(f.data, kStateQd, m.qd_rad_s);
  encode_q16(f.data, with_lsb(kStateMotorTorque, motor_torque_lsb_exponent(scales)),
             m.motor_torque_nm);
  encode_q16(f.data, with_lsb(kStateTauExt, scales.torque_lsb_exponent), m.tau_ext_nm);
  encode_uint(f.data, kStateMode, static_cast<uint32_t>(m.mode));
  encode_uint(f.data, kStateFault, m.fault ? 1u : 0u);
  encode_uint(f.data, kStateSequenceEcho, m.sequence_echo & 3u);
  encode_uint(f.data, kStateJointCounter, m.joint_counter & 3u);
  return f;
}

DecodeStatus decode(const CanFrame& f, JointState& out, const WireScales& scales) {
  if (f.extended || f.id < kIdStateBase || !joint_in_range(f.id - kIdStateBase)) {
    return DecodeStatus::unknown_identifier;
  }
  if (f.length != kStateBytes) return DecodeStatus::wrong_length;
  const uint32_t mode = decode_uint(f.data, kStateMode);
  if (mode >= kJointModeCount) return DecodeStatus::out_of_range;
  JointState s;
  s.joint = static_cast<uint8_t>(f.id - kIdStateBase);
  s.q_rad = decode_q16(f.data, kStateQ);
  s.qd_rad_s = decode_q16(f.data, kStateQd);
  s.motor_torque_nm =
      decode_q16(f.data, with_lsb(kStateMotorTorque, motor_torque_lsb_exponent(scales)));
  s.tau_ext_nm = decode_q16(f.data, with_lsb(kStateTauExt, scales.torque_lsb_exponent));
  s.mode = static_cast<JointMode>(mode);
  s.fault = decode_uint(f.data, kStateFault) != 0;
  s.sequence_echo = static_cast<uint8_t>(decode_uint(f.data, kStateSequenceEcho));
  s.joint_counter = static_cast<uint8_t>(decode_uint(f.data, kStateJointCounter));
  out = s;
  return DecodeStatus::ok;
}

// ---- references ------------------------------------------------------------------------------
void encode_reference_record(uint8_t* record, const JointReference& r, const WireScales& scales) {
  encode_q16(record, kRefQ, r.q_ref_rad);
  encode_q16(record, kRefQd, r.qd_ref_rad_s);
  encode_q16(record, with_lsb(kRefGravity, scales.torque_lsb_exponent), r.gravity_torque_nm);
  encode_q16(record, with_lsb(kRefModelTorque, scales.torque_lsb_exponent), r.model_torque_nm);
  put_bits(record, kRefInertia.start_bit, kRefInertia.bit_count,
           inertia_code(r.inertia_kgm2, scales));  // 4095 included
  encode_fixed(record, with_lsb(kRefCoupledMomentum, scales.momentum_lsb_exponent),
               r.coupled_momentum_nms);
}

JointReference decode_reference_record(const uint8_t* record, const WireScales& scales) {
  JointReference r;
  r.q_ref_rad = decode_q16(record, kRefQ);
  r.qd_ref_rad_s = decode_q16(record, kRefQd);
  r.gravity_torque_nm = decode_q16(record, with_lsb(kRefGravity, scales.torque_lsb_exponent));
  r.model_torque_nm = decode_q16(record, with_lsb(kRefModelTorque, scales.torque_lsb_exponent));
  r.inertia_kgm2 = inertia_from_code(decode_uint(record, kRefInertia), scales);
  r.coupled_momentum_nms =
      decode_fixed<24>(record, with_lsb(kRefCoupledMomentum, scales.momentum_lsb_exponent));
  return r;
}

uint8_t encode_references(Profile profile, uint8_t sequence, const JointReference* references,
                          uint8_t joint_count, CanFrame* out, const WireScales* scales) {
  if (joint_count < 1 || joint_count > kMaxJoints) return 0;
  const WireScales defaults;
  const auto scales_of = [&](uint32_t index) -> const WireScales& {
    return scales ? scales[index] : defaults;
  };
  if (profile == Profile::fd) {
    uint8_t parts = 0;
    for (uint8_t first = 0; first < joint_count;
         first = static_cast<uint8_t>(first + kReferencesPerFdPart)) {
      const uint8_t left = static_cast<uint8_t>(joint_count - first);
      const uint8_t records = left < kReferencesPerFdPart ? left : kReferencesPerFdPart;
      CanFrame f = make_frame(profile, kIdReferenceFdBase + parts, fd_part_length(records));
      encode_uint(f.data, kFdReferenceSequence, sequence);
      encode_uint(f.data, kFdReferenceCount, records);
      for (uint8_t r = 0; r < records; ++r) {
        encode_reference_record(&f.data[kFdReferenceHeaderBytes + r * kReferenceRecordBytes],
                                references[first + r], scales_of(uint32_t{first} + r));
      }
      out[parts++] = f;
    }
    return parts;
  }
  uint8_t stream[kClassicReferenceChunks * 8] = {};
  for (uint8_t j = 0; j < joint_count; ++j) {
    encode_reference_record(&stream[j * kReferenceRecordBytes], references[j], scales_of(j));
  }
  const uint32_t total = uint32_t{joint_count} * kReferenceRecordBytes;
  uint8_t chunks = 0;
  for (uint32_t offset = 0; offset < total; offset += 8) {
    const uint32_t left = total - offset;
    CanFrame f = make_frame(profile, kIdReferenceClassicBase + chunks,
                            static_cast<uint8_t>(left < 8 ? left : 8));
    for (uint8_t i = 0; i < f.length; ++i) f.data[i] = stream[offset + i];
    out[chunks++] = f;
  }
  return chunks;
}

DecodeStatus decode_fd_reference(const CanFrame& f, uint8_t joint, uint8_t& sequence,
                                 JointReference& out, const WireScales& scales) {
  if (f.extended || f.id < kIdReferenceFdBase || f.id >= kIdReferenceFdBase + kFdReferenceParts) {
    return DecodeStatus::unknown_identifier;
  }
  if (!joint_in_range(joint)) return DecodeStatus::out_of_range;
  const uint8_t part = static_cast<uint8_t>(f.id - kIdReferenceFdBase);
  if (f.length < kFdReferenceHeaderBytes) return DecodeStatus::wrong_length;
  const uint32_t records = decode_uint(f.data, kFdReferenceCount);
  if (records < 1 || records > kReferencesPerFdPart) return DecodeStatus::out_of_range;
  if (f.length != fd_part_length(static_cast<uint8_t>(records))) return DecodeStatus::wrong_length;
  const int index = joint - 1 - part * kReferencesPerFdPart;
  if (index < 0 || index >= kReferencesPerFdPart) return DecodeStatus::unknown_identifier;
  if (index >= static_cast<int>(records))
    return DecodeStatus::out_of_range;  // the host sends fewer joints
  sequence = static_cast<uint8_t>(decode_uint(f.data, kFdReferenceSequence));
  out = decode_reference_record(&f.data[kFdReferenceHeaderBytes + index * kReferenceRecordBytes],
                                scales);
  return DecodeStatus::ok;
}

}  // namespace ltp::protocol
