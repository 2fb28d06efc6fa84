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
inline constexpr uint32_t kIdFaultReportBase = 0x010;  // + joint (1..14)
inline constexpr uint32_t kIdModeCommand = 0x040;
inline constexpr uint32_t kIdSync = 0x080;                   // per cycle; also the heartbeat
inline constexpr uint32_t kIdReferenceFdBase = 0x100;        // + part (0..2), 5 joints each
inline constexpr uint32_t kIdReferenceClassicBase = 0x110;   // + chunk (0..19)
inline constexpr uint32_t kIdStateBase = 0x200;              // + joint
inline constexpr uint32_t kIdParameterRequestBase = 0x300;   // + joint
inline constexpr uint32_t kIdParameterResponseBase = 0x380;  // + joint

// ---- decode results ----------------------------------------------------------------------
enum class DecodeStatus : uint8_t {
  ok,
  wrong_length,
  unknown_identifier,
  bad_crc,
  bad_sequence,
  out_of_range
};

// Counts of rejected frames by reason: every receiver keeps one and reports it.
struct DecodeErrors {
  uint32_t wrong_length = 0;
  uint32_t unknown_identifier = 0;
  uint32_t bad_crc = 0;
  uint32_t bad_sequence = 0;
  uint32_t out_of_range = 0;
  void count(DecodeStatus status);
  uint32_t total() const {
    return wrong_length + unknown_identifier + bad_crc + bad_sequence + out_of_range;
  }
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
  uint32_t fault_flags = 0;  // the joint module's flags, bit meanings in docs/firmware.md
  JointMode mode = JointMode::off;
  uint8_t detail_code = 0;  // module-specific detail of the most recent fault
  uint16_t joint_counter = 0;
};

// A mode command moves (or drops) the arm, so a joint takes one only if it fits (AUTOSAR
// E2E-style): a CRC-8 (SAE J1850) over a data id and the payload rejects random and stray
// frames, and the host's cycle sequence rejects one replayed from another moment (the joint
// accepts the sequence of its last Sync or the next one; docs/protocol.md). Not a MAC: a
// deliberate forger who knows the protocol can compute both.
struct ModeCommand {
  uint8_t joint = 0;  // 0 every joint, 1..14 one joint
  ModeCommandKind kind = ModeCommandKind::set_mode;
  JointMode mode = JointMode::position_hold;  // for set_mode
  uint8_t sequence = 0;  // the host cycle it belongs to: the sequence of the Sync sent with it
};

struct Sync {
  uint8_t sequence = 0;  // the cycle's sequence number; the references that follow belong to it
};

// How one joint's values are scaled on the wire, so that a 0.2 Nm wrist and a 150 Nm shoulder
// both get the resolution and range they need from the same bits (docs/protocol.md, "Wire
// scales"). Each board gets its scales in its parameter block (joint::JointParameters
// wire_*), the host from the same block; both ends of a joint's frames use the same ones.
//   torque_lsb_exponent: gravity_torque, model_torque and tau_ext step 2^e Nm (14 bits:
//     +-8191 steps), motor_torque 2^(e+6) Nm (8 bits); sized so that 2^e <= limit / 4000.
//   momentum_lsb_exponent: coupled_momentum steps 2^e N m s (14 bits), 2^e <= M_ii x 1e-3 rad/s.
//   inertia_min_exponent: inertia is a 12-bit minifloat from 2^e to 2^(e+8) kg m^2, relative
//     step 2^-9 (error <= 0.098 %), sized so that the joint's M_ii lies well inside.
struct WireScales {
  int8_t torque_lsb_exponent = -10;    // the default block's 4 Nm wrist: 2^-10 Nm, range +-8 Nm
  int8_t momentum_lsb_exponent = -18;  // 3.8e-6 N m s, range +-0.031 N m s
  int8_t inertia_min_exponent = -11;   // 4.9e-4 .. 0.125 kg m^2
};
// The ranges the fixed-point formats below can hold (validated on both ends).
inline constexpr int8_t kTorqueLsbExponentMin = -16, kTorqueLsbExponentMax = 0;
inline constexpr int8_t kMomentumLsbExponentMin = -24, kMomentumLsbExponentMax = -7;
inline constexpr int8_t kInertiaMinExponentMin = -17, kInertiaMinExponentMax = -3;
bool is_valid(const WireScales& scales);
// The display-only motor torque's exponent: 2^6 coarser than the other torques (8 bits).
constexpr int8_t motor_torque_lsb_exponent(const WireScales& w) {
  return static_cast<int8_t>(w.torque_lsb_exponent + 6);
}

// The per-cycle content for one joint (the contract of docs/architecture.md). "No value"
// (kNoValueRaw in any format) marks a value the host does not provide this cycle. Momentum and
// inertia are finer than Q16 so that a light wrist's values keep their resolution.
struct JointReference {
  fx::Q16 q_ref_rad;
  fx::Q16 qd_ref_rad_s;
  fx::Q16 gravity_torque_nm;
  fx::Q16 model_torque_nm;
  fx::Q<26> inertia_kgm2;        // +-32 kg m^2, step 1.5e-8
  fx::Q24 coupled_momentum_nms;  // +-128 N m s, step 6e-8
};

struct JointState {
  uint8_t joint = 1;
  fx::Q16 q_rad;
  fx::Q16 qd_rad_s;
  fx::Q16 motor_torque_nm;
  fx::Q16 tau_ext_nm;
  JointMode mode = JointMode::off;
  bool fault = false;         // any fault flag set; the flags themselves in the FaultReport
  uint8_t sequence_echo = 0;  // last host sequence received, modulo 4
  uint8_t joint_counter = 0;  // the joint's own cycle counter, modulo 4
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
inline constexpr SignalSpec kFaultReportSignals[] = {kFaultFlags, kFaultMode, kFaultDetail,
                                                     kFaultCounter};
inline constexpr uint8_t kFaultReportBytes = 8;

inline constexpr SignalSpec kModeJoint{"joint", "", 0, 8, false, 0, false};
inline constexpr SignalSpec kModeKind{"kind", "", 8, 8, false, 0, false};
inline constexpr SignalSpec kModeMode{"mode", "", 16, 8, false, 0, false};
inline constexpr SignalSpec kModeSequence{"sequence", "", 24, 8, false, 0, false};
inline constexpr SignalSpec kModeCrc{"crc", "", 32, 8, false, 0, false};
inline constexpr SignalSpec kModeCommandSignals[] = {kModeJoint, kModeKind, kModeMode,
                                                     kModeSequence, kModeCrc};
inline constexpr uint8_t kModeCommandBytes = 5;
// The CRC covers these two bytes (the message's data id, little-endian) and bytes 0..3.
inline constexpr uint16_t kModeCommandDataId = 0x0040;
uint8_t mode_command_crc(const uint8_t* payload);

inline constexpr SignalSpec kSyncSequence{"sequence", "", 0, 8, false, 0, false};
inline constexpr SignalSpec kSyncSignals[] = {kSyncSequence};
inline constexpr uint8_t kSyncBytes = 1;

// Bit offsets within one 88-bit (11-byte) reference record. The torque and momentum signals'
// lsb_exponent here is the default WireScales'; a joint's own is with_lsb(...) of its scales
// (reference_signal()). The inertia is one 12-bit minifloat code, described to DBC tools as
// its two parts (mantissa bits 62..70, octave bits 71..73); code 4095 is "no value".
inline constexpr uint8_t kReferenceRecordBytes = 11;
inline constexpr SignalSpec kRefQ{"q_ref", "rad", 0, 20, true, -16, true};
inline constexpr SignalSpec kRefQd{"qd_ref", "rad/s", 20, 14, true, -10, true};
inline constexpr SignalSpec kRefGravity{"gravity_torque", "Nm", 34, 14, true, -10, true};
inline constexpr SignalSpec kRefModelTorque{"model_torque", "Nm", 48, 14, true, -10, true};
inline constexpr SignalSpec kRefInertia{"inertia", "", 62,  12,
                                        false,     0,  true};  // the minifloat code
inline constexpr SignalSpec kRefInertiaMantissa{"inertia_mantissa", "", 62, 9, false, 0, false};
inline constexpr SignalSpec kRefInertiaOctave{"inertia_octave", "", 71, 3, false, 0, false};
inline constexpr SignalSpec kRefCoupledMomentum{
    "coupled_momentum", "N.m.s", 74, 14, true, -18, true};
inline constexpr SignalSpec kReferenceSignals[] = {
    kRefQ, kRefQd, kRefGravity, kRefModelTorque, kRefInertia, kRefCoupledMomentum};
inline constexpr uint32_t kInertiaMantissaBits = 9;
inline constexpr uint32_t kInertiaNoValueCode = 4095;

inline constexpr uint8_t kStateBytes = 8;
inline constexpr SignalSpec kStateQ{"q", "rad", 0, 20, true, -16, true};
inline constexpr SignalSpec kStateQd{"qd", "rad/s", 20, 14, true, -10, true};
inline constexpr SignalSpec kStateMotorTorque{"motor_torque", "Nm", 34, 8, true, -4, true};
inline constexpr SignalSpec kStateTauExt{"tau_ext", "Nm", 42, 14, true, -10, true};
inline constexpr SignalSpec kStateMode{"mode", "", 56, 3, false, 0, false};
inline constexpr SignalSpec kStateFault{"fault", "", 59, 1, false, 0, false};
inline constexpr SignalSpec kStateSequenceEcho{"sequence_echo", "", 60, 2, false, 0, false};
inline constexpr SignalSpec kStateJointCounter{"joint_counter", "", 62, 2, false, 0, false};
inline constexpr SignalSpec kStateSignals[] = {
    kStateQ,    kStateQd,    kStateMotorTorque,  kStateTauExt,
    kStateMode, kStateFault, kStateSequenceEcho, kStateJointCounter};

// FD reference parts: byte 0 the sequence, byte 1 the number of records (1..5), the records.
inline constexpr uint8_t kFdReferenceHeaderBytes = 2;
inline constexpr SignalSpec kFdReferenceSequence{"sequence", "", 0, 8, false, 0, false};
inline constexpr SignalSpec kFdReferenceCount{"record_count", "", 8, 8, false, 0, false};
inline constexpr uint8_t kReferencesPerFdPart = 5;
inline constexpr uint8_t kFdReferenceParts = 3;
// Classic reference chunks: the records of joints 1..n concatenated, 8 bytes a frame.
inline constexpr uint8_t kClassicReferenceChunks = (kMaxJoints * kReferenceRecordBytes + 7) / 8;

// A joint's copy of a scaled signal (kRefGravity, kRefModelTorque, kRefCoupledMomentum,
// kStateTauExt, kStateMotorTorque); any other signal is returned as it is.
SignalSpec scaled_signal(const SignalSpec& s, const WireScales& scales);

// The inertia minifloat: code = octave << 9 | mantissa stands for (1 + mantissa / 512) x
// 2^(inertia_min_exponent + octave) kg m^2. Encoding rounds to the nearest code and saturates
// to [2^e, the largest code below "no value"]; a non-positive value gives the smallest.
uint32_t inertia_code(fx::Q<26> inertia_kgm2, const WireScales& scales);
// The same from a finer value (raw x 2^-frac_bits kg m^2, frac_bits 26..40; "no value" outside
// that), so that a host rounds its M_ii once, to the minifloat, not first to Q26: every code's
// value is exact in Q26 (inertia_from_code).
uint32_t inertia_code_raw(int64_t value_raw, int frac_bits, const WireScales& scales);
fx::Q<26> inertia_from_code(uint32_t code, const WireScales& scales);
// The smallest and largest inertia a joint's scales carry, kg m^2.
double inertia_wire_min(const WireScales& scales);
double inertia_wire_max(const WireScales& scales);

// ---- encoders -------------------------------------------------------------------------------
CanFrame make_frame(Profile profile, uint32_t id, uint8_t length);

CanFrame encode(Profile profile, const EmergencyStop& m);
CanFrame encode(Profile profile, const FaultReport& m);
CanFrame encode(Profile profile, const ModeCommand& m);
CanFrame encode(Profile profile, const Sync& m);
CanFrame encode(Profile profile, const JointState& m, const WireScales& scales = {});

void encode_reference_record(uint8_t* record, const JointReference& r,
                             const WireScales& scales = {});
JointReference decode_reference_record(const uint8_t* record, const WireScales& scales = {});

// The reference frames of one cycle for joints 1..joint_count (1..14), written to `out`
// (capacity: kClassicReferenceChunks frames). Returns the number of frames; 0 if joint_count
// is out of range. FD: parts of 5 records after a sequence byte; classic: 8-byte chunks of the
// concatenated records (the preceding Sync carries the sequence). Every record is encoded
// with the saturating rules of fields.hpp, joint j (1-based) with scales[j - 1] (nullptr: the
// default WireScales for every joint).
uint8_t encode_references(Profile profile, uint8_t sequence, const JointReference* references,
                          uint8_t joint_count, CanFrame* out, const WireScales* scales = nullptr);

// ---- decoders -------------------------------------------------------------------------------
DecodeStatus decode(const CanFrame& f, EmergencyStop& out);
DecodeStatus decode(const CanFrame& f, FaultReport& out);
DecodeStatus decode(const CanFrame& f, ModeCommand& out);
DecodeStatus decode(const CanFrame& f, Sync& out);
DecodeStatus decode(const CanFrame& f, JointState& out, const WireScales& scales = {});

// One joint's record from an FD reference part: the part's sequence and the record. A part
// that does not carry this joint (another part, or fewer records) is rejected with
// unknown_identifier (other part) or out_of_range (fewer records).
DecodeStatus decode_fd_reference(const CanFrame& f, uint8_t joint, uint8_t& sequence,
                                 JointReference& out, const WireScales& scales = {});

}  // namespace ltp::protocol
