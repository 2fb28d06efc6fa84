// The messages between the host and up to 14 joints on one CAN bus, their identifiers, signal
// layouts and codecs. docs/protocol.md explains the choices; firmware/protocol/ltp.dbc is
// generated from the signal tables below (tools/protocol), so the two cannot drift.
//
// Every encoder writes a complete frame of the bus's profile (classic frames, or FD frames
// with bit-rate switching). Every decoder checks identifier, length and value ranges and
// writes its output only when the frame is valid; otherwise it returns why and leaves the
// output untouched.
#pragma once

#include <cstdint>

#include "ltp/fx/q.hpp"
#include "ltp/protocol/fields.hpp"
#include "ltp/protocol/frame.hpp"

namespace ltp::protocol {

inline constexpr uint8_t kMaxJoints = 14;  // a dual-arm YuMi; joints are numbered 1..14

// ---- identifiers (11-bit; lower wins arbitration) -------------------------------------------
inline constexpr uint32_t kIdEmergencyStop = 0x000;
inline constexpr uint32_t kIdFaultReportBase = 0x010;    // + joint (1..14)
inline constexpr uint32_t kIdModeCommand = 0x040;
inline constexpr uint32_t kIdSync = 0x080;               // per cycle; also the heartbeat
inline constexpr uint32_t kIdReferenceFdBase = 0x100;    // + part (0..2), 5 joints each
inline constexpr uint32_t kIdReferenceClassicBase = 0x110;  // + chunk (0..19)
inline constexpr uint32_t kIdStateBase = 0x200;          // + joint
inline constexpr uint32_t kIdParameterRequestBase = 0x300;   // + joint
inline constexpr uint32_t kIdParameterResponseBase = 0x380;  // + joint

// ---- decode results ----------------------------------------------------------------------
enum class DecodeStatus : uint8_t { ok, wrong_length, unknown_identifier, bad_crc, bad_sequence, out_of_range };

// Counts of rejected frames by reason: every receiver keeps one and reports it.
struct DecodeErrors {
  uint32_t wrong_length = 0;
  uint32_t unknown_identifier = 0;
  uint32_t bad_crc = 0;
  uint32_t bad_sequence = 0;
  uint32_t out_of_range = 0;
  void count(DecodeStatus status);
  uint32_t total() const { return wrong_length + unknown_identifier + bad_crc + bad_sequence + out_of_range; }
};

const char* to_string(DecodeStatus status);

// ---- enumerations ---------------------------------------------------------------------------
// The joint's operating modes as the wire carries them (3 bits in the state frame, one byte in
// mode commands and fault reports). They mirror the joint module's modes one to one
// (firmware/joint joint_module.hpp); the protocol does not depend on the joint module, the
// node (firmware/node) maps between the two. A latched fault is not a mode: it puts the joint
// in safe_stop and sets the state frame's fault bit; the flags come in a FaultReport.
enum class JointMode : uint8_t {
  off = 0,                   // zero current
  passive_lead_through = 1,  // gravity + friction feedforward + dither, no PD
  active_lead_through = 2,   // passive + PD on the host's admittance references
  position_hold = 3,         // gravity + friction feedforward + PD on the references
  trajectory_replay = 4,     // as position_hold, the references move
  safe_stop = 5,             // damped, torque-limited; left only by a re-arm
};
inline constexpr uint8_t kJointModeCount = 6;

enum class ModeCommandKind : uint8_t { set_mode, rearm };
inline constexpr uint8_t kModeCommandKindCount = 2;

enum class StopReason : uint8_t { operator_button, host_fault, joint_fault, bus_fault };
inline constexpr uint8_t kStopReasonCount = 4;

// ---- messages -------------------------------------------------------------------------------
struct EmergencyStop {
  uint8_t source_node = 0;  // 0 the host, 1..14 a joint
  StopReason reason = StopReason::operator_button;
};

struct FaultReport {
  uint8_t joint = 1;
  uint32_t fault_flags = 0;   // the joint module's flags, bit meanings in docs/firmware.md
  JointMode mode = JointMode::off;
  uint8_t detail_code = 0;    // module-specific detail of the most recent fault
  uint16_t joint_counter = 0;
};

struct ModeCommand {
  uint8_t joint = 0;  // 0 every joint, 1..14 one joint
  ModeCommandKind kind = ModeCommandKind::set_mode;
  JointMode mode = JointMode::position_hold;  // for set_mode
};

struct Sync {
  uint8_t sequence = 0;  // the cycle's sequence number; the references that follow belong to it
};

// The per-cycle content for one joint (the contract of docs/architecture.md). kNoValue marks a
// value the host does not provide this cycle.
struct JointReference {
  fx::Q16 q_ref_rad;
  fx::Q16 qd_ref_rad_s;
  fx::Q16 gravity_torque_nm;
  fx::Q16 model_torque_nm;
  fx::Q16 inertia_kgm2;
  fx::Q16 coupled_momentum_nms;
};

struct JointState {
  uint8_t joint = 1;
  fx::Q16 q_rad;
  fx::Q16 qd_rad_s;
  fx::Q16 motor_torque_nm;
  fx::Q16 tau_ext_nm;
  JointMode mode = JointMode::off;
  bool fault = false;            // any fault flag set; the flags themselves in the FaultReport
  uint8_t sequence_echo = 0;     // last host sequence received, modulo 4
  uint8_t joint_counter = 0;     // the joint's own cycle counter, modulo 4
};

// ---- signal tables (codec and DBC generator) ---------------------------------------------------
// The codec reads and writes every field through these tables, and tools/protocol generates
// ltp.dbc from them: one source for the code and the DBC.
inline constexpr SignalSpec kStopSource{"source_node", "", 0, 8, false, 0, false};
inline constexpr SignalSpec kStopReasonSignal{"reason", "", 8, 8, false, 0, false};
inline constexpr SignalSpec kEmergencyStopSignals[] = {kStopSource, kStopReasonSignal};
inline constexpr uint8_t kEmergencyStopBytes = 2;

inline constexpr SignalSpec kFaultFlags{"fault_flags", "", 0, 32, false, 0, false};
inline constexpr SignalSpec kFaultMode{"mode", "", 32, 8, false, 0, false};
inline constexpr SignalSpec kFaultDetail{"detail_code", "", 40, 8, false, 0, false};
inline constexpr SignalSpec kFaultCounter{"joint_counter", "", 48, 16, false, 0, false};
inline constexpr SignalSpec kFaultReportSignals[] = {kFaultFlags, kFaultMode, kFaultDetail, kFaultCounter};
inline constexpr uint8_t kFaultReportBytes = 8;

inline constexpr SignalSpec kModeJoint{"joint", "", 0, 8, false, 0, false};
inline constexpr SignalSpec kModeKind{"kind", "", 8, 8, false, 0, false};
inline constexpr SignalSpec kModeMode{"mode", "", 16, 8, false, 0, false};
inline constexpr SignalSpec kModeCommandSignals[] = {kModeJoint, kModeKind, kModeMode};
inline constexpr uint8_t kModeCommandBytes = 3;

inline constexpr SignalSpec kSyncSequence{"sequence", "", 0, 8, false, 0, false};
inline constexpr SignalSpec kSyncSignals[] = {kSyncSequence};
inline constexpr uint8_t kSyncBytes = 1;

// Bit offsets within one 88-bit (11-byte) reference record.
inline constexpr uint8_t kReferenceRecordBytes = 11;
inline constexpr SignalSpec kRefQ{"q_ref", "rad", 0, 20, true, -16, true};
inline constexpr SignalSpec kRefQd{"qd_ref", "rad/s", 20, 14, true, -10, true};
inline constexpr SignalSpec kRefGravity{"gravity_torque", "Nm", 34, 14, true, -8, true};
inline constexpr SignalSpec kRefModelTorque{"model_torque", "Nm", 48, 14, true, -8, true};
inline constexpr SignalSpec kRefInertia{"inertia", "kg.m2", 62, 12, false, -10, true};
inline constexpr SignalSpec kRefCoupledMomentum{"coupled_momentum", "N.m.s", 74, 14, true, -10, true};
inline constexpr SignalSpec kReferenceSignals[] = {kRefQ, kRefQd, kRefGravity, kRefModelTorque, kRefInertia, kRefCoupledMomentum};

inline constexpr uint8_t kStateBytes = 8;
inline constexpr SignalSpec kStateQ{"q", "rad", 0, 20, true, -16, true};
inline constexpr SignalSpec kStateQd{"qd", "rad/s", 20, 14, true, -10, true};
inline constexpr SignalSpec kStateMotorTorque{"motor_torque", "Nm", 34, 10, true, -4, true};
inline constexpr SignalSpec kStateTauExt{"tau_ext", "Nm", 44, 12, true, -6, true};
inline constexpr SignalSpec kStateMode{"mode", "", 56, 3, false, 0, false};
inline constexpr SignalSpec kStateFault{"fault", "", 59, 1, false, 0, false};
inline constexpr SignalSpec kStateSequenceEcho{"sequence_echo", "", 60, 2, false, 0, false};
inline constexpr SignalSpec kStateJointCounter{"joint_counter", "", 62, 2, false, 0, false};
inline constexpr SignalSpec kStateSignals[] = {kStateQ, kStateQd, kStateMotorTorque, kStateTauExt,
                                               kStateMode, kStateFault, kStateSequenceEcho, kStateJointCounter};

// FD reference parts: byte 0 the sequence, byte 1 the number of records (1..5), the records.
inline constexpr uint8_t kFdReferenceHeaderBytes = 2;
inline constexpr SignalSpec kFdReferenceSequence{"sequence", "", 0, 8, false, 0, false};
inline constexpr SignalSpec kFdReferenceCount{"record_count", "", 8, 8, false, 0, false};
inline constexpr uint8_t kReferencesPerFdPart = 5;
inline constexpr uint8_t kFdReferenceParts = 3;
// Classic reference chunks: the records of joints 1..n concatenated, 8 bytes a frame.
inline constexpr uint8_t kClassicReferenceChunks = (kMaxJoints * kReferenceRecordBytes + 7) / 8;

// ---- encoders -------------------------------------------------------------------------------
CanFrame make_frame(Profile profile, uint32_t id, uint8_t length);

CanFrame encode(Profile profile, const EmergencyStop& m);
CanFrame encode(Profile profile, const FaultReport& m);
CanFrame encode(Profile profile, const ModeCommand& m);
CanFrame encode(Profile profile, const Sync& m);
CanFrame encode(Profile profile, const JointState& m);

void encode_reference_record(uint8_t* record, const JointReference& r);
JointReference decode_reference_record(const uint8_t* record);

// The reference frames of one cycle for joints 1..joint_count (1..14), written to `out`
// (capacity: kClassicReferenceChunks frames). Returns the number of frames; 0 if joint_count
// is out of range. FD: parts of 5 records after a sequence byte; classic: 8-byte chunks of the
// concatenated records (the preceding Sync carries the sequence). Every record is encoded
// with the saturating rules of fields.hpp.
uint8_t encode_references(Profile profile, uint8_t sequence, const JointReference* references,
                          uint8_t joint_count, CanFrame* out);

// ---- decoders -------------------------------------------------------------------------------
DecodeStatus decode(const CanFrame& f, EmergencyStop& out);
DecodeStatus decode(const CanFrame& f, FaultReport& out);
DecodeStatus decode(const CanFrame& f, ModeCommand& out);
DecodeStatus decode(const CanFrame& f, Sync& out);
DecodeStatus decode(const CanFrame& f, JointState& out);

// One joint's record from an FD reference part: the part's sequence and the record. A part
// that does not carry this joint (another part, or fewer records) is rejected with
// unknown_identifier (other part) or out_of_range (fewer records).
DecodeStatus decode_fd_reference(const CanFrame& f, uint8_t joint, uint8_t& sequence, JointReference& out);

}  // namespace ltp::protocol
