// One libFuzzer target per decoder, selected at compile time (LTP_FUZZ_DECODER). For any input:
// no undefined behaviour or out-of-bounds access (ASan, UBSan); a rejected frame leaves the
// output untouched; an accepted one holds only in-range values and survives a re-encode and
// decode unchanged.
#include <cstring>

#include "fuzz_input.hpp"
#include "ltp/protocol/messages.hpp"
#include "ltp/protocol/parameters.hpp"

namespace {

using namespace ltp::protocol;

template <typename M>
bool same_bytes(const M& a, const M& b) {
  return std::memcmp(static_cast<const void*>(&a), static_cast<const void*>(&b), sizeof(M)) == 0;
}

template <typename M>
void pattern(M& m) {
  std::memset(static_cast<void*>(&m), 0xA7, sizeof(M));
}

[[maybe_unused]] bool same(const JointReference& a, const JointReference& b) {
  return a.q_ref_rad == b.q_ref_rad && a.qd_ref_rad_s == b.qd_ref_rad_s &&
         a.gravity_torque_nm == b.gravity_torque_nm && a.model_torque_nm == b.model_torque_nm &&
         a.inertia_kgm2 == b.inertia_kgm2 && a.coupled_momentum_nms == b.coupled_momentum_nms;
}

[[maybe_unused]] Profile profile_of(const CanFrame& f) {
  return f.fd ? Profile::fd : Profile::classic;
}

// A decode into a patterned output: a rejected frame must leave it untouched, an accepted one
// must hold in-range values. (The round trip of the accepted values is checked per message.)
template <typename M, typename Check>
[[maybe_unused]] void plain_decoder(const CanFrame& f, Check&& in_range) {
  M out;
  pattern(out);
  const M before = out;
  const DecodeStatus status = decode(f, out);
  if (status != DecodeStatus::ok) {
    LTP_FUZZ_CHECK(same_bytes(out, before));
    return;
  }
  LTP_FUZZ_CHECK(in_range(out));
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  ltp::fuzz::Input in(data, size);
  while (!in.empty()) {
#if LTP_FUZZ_DECODER == 1
    const CanFrame f = in.frame(kIdEmergencyStop);
    plain_decoder<EmergencyStop>(f, [](const EmergencyStop& m) {
      return m.source_node <= kMaxJoints && static_cast<uint8_t>(m.reason) < kStopReasonCount;
    });
    EmergencyStop a, b;
    if (decode(f, a) == DecodeStatus::ok) {
      LTP_FUZZ_CHECK(decode(encode(profile_of(f), a), b) == DecodeStatus::ok);
      LTP_FUZZ_CHECK(a.source_node == b.source_node && a.reason == b.reason);
    }
#elif LTP_FUZZ_DECODER == 2
    const CanFrame f = in.frame(kIdFaultReportBase + (in.byte() % 16));
    plain_decoder<FaultReport>(f, [](const FaultReport& m) {
      return m.joint >= 1 && m.joint <= kMaxJoints &&
             static_cast<uint8_t>(m.mode) < kJointModeCount;
    });
    FaultReport a, b;
    if (decode(f, a) == DecodeStatus::ok) {
      LTP_FUZZ_CHECK(decode(encode(profile_of(f), a), b) == DecodeStatus::ok);
      LTP_FUZZ_CHECK(a.joint == b.joint && a.fault_flags == b.fault_flags && a.mode == b.mode &&
                     a.detail_code == b.detail_code && a.joint_counter == b.joint_counter);
    }
#elif LTP_FUZZ_DECODER == 3
    const CanFrame f = in.frame(kIdModeCommand);
    plain_decoder<ModeCommand>(f, [](const ModeCommand& m) {
      return m.joint <= kMaxJoints && static_cast<uint8_t>(m.kind) < kModeCommandKindCount &&
             static_cast<uint8_t>(m.mode) < kJointModeCount;
    });
    ModeCommand a, b;
    if (decode(f, a) == DecodeStatus::ok) {
      LTP_FUZZ_CHECK(decode(encode(profile_of(f), a), b) == DecodeStatus::ok);
      LTP_FUZZ_CHECK(a.joint == b.joint && a.kind == b.kind && a.mode == b.mode);
    }
#elif LTP_FUZZ_DECODER == 4
    const CanFrame f = in.frame(kIdSync);
    plain_decoder<Sync>(f, [](const Sync&) { return true; });
    Sync a, b;
    if (decode(f, a) == DecodeStatus::ok) {
      LTP_FUZZ_CHECK(decode(encode(profile_of(f), a), b) == DecodeStatus::ok &&
                     a.sequence == b.sequence);
    }
#elif LTP_FUZZ_DECODER == 5
    const WireScales w = in.scales();
    const CanFrame f = in.frame(kIdStateBase + (in.byte() % 16));
    {
      JointState out;
      pattern(out);
      const JointState before = out;
      if (decode(f, out, w) != DecodeStatus::ok) {
        LTP_FUZZ_CHECK(same_bytes(out, before));
      } else {
        LTP_FUZZ_CHECK(out.joint >= 1 && out.joint <= kMaxJoints &&
                       static_cast<uint8_t>(out.mode) < kJointModeCount && out.sequence_echo < 4 &&
                       out.joint_counter < 4);
      }
    }
    JointState a, b;
    if (decode(f, a, w) == DecodeStatus::ok) {
      LTP_FUZZ_CHECK(decode(encode(profile_of(f), a, w), b, w) == DecodeStatus::ok);
      LTP_FUZZ_CHECK(a.joint == b.joint && a.q_rad == b.q_rad && a.qd_rad_s == b.qd_rad_s &&
                     a.motor_torque_nm == b.motor_torque_nm && a.tau_ext_nm == b.tau_ext_nm &&
                     a.mode == b.mode && a.fault == b.fault && a.sequence_echo == b.sequence_echo &&
                     a.joint_counter == b.joint_counter);
    }
#elif LTP_FUZZ_DECODER == 6
    const uint8_t joint = in.byte() % 16;
    const CanFrame f = in.frame(kIdReferenceFdBase + (in.byte() % 4));
    uint8_t sequence = 0x5A;
    JointReference out;
    pattern(out);
    const JointReference before = out;
    const WireScales w = in.scales();
    const DecodeStatus status = decode_fd_reference(f, joint, sequence, out, w);
    if (status != DecodeStatus::ok) {
      LTP_FUZZ_CHECK(same_bytes(out, before) && sequence == 0x5A);
    } else {
      LTP_FUZZ_CHECK(joint >= 1 && joint <= kMaxJoints);
      // Re-encoding the record at the same scales gives the same values (every raw code, and
      // every inertia minifloat code, is exact in its fixed-point format).
      uint8_t record[kReferenceRecordBytes] = {};
      encode_reference_record(record, out, w);
      LTP_FUZZ_CHECK(same(decode_reference_record(record, w), out));
      // A decoded inertia is positive or "no value": the module never sees M_ii <= 0 from the wire.
      LTP_FUZZ_CHECK(out.inertia_kgm2.raw() == kNoValueRaw || out.inertia_kgm2.raw() > 0);
    }
#elif LTP_FUZZ_DECODER == 7
    const CanFrame f = in.frame(kIdParameterRequestBase + (in.byte() % 16));
    plain_decoder<ParameterRequest>(f, [](const ParameterRequest& m) {
      return m.joint >= 1 && m.joint <= kMaxJoints && static_cast<uint8_t>(m.op) >= 1 &&
             static_cast<uint8_t>(m.op) <= 6;
    });
    ParameterRequest a, b;
    if (decode(f, a) == DecodeStatus::ok) {
      LTP_FUZZ_CHECK(decode(encode(profile_of(f), a), b) == DecodeStatus::ok);
      LTP_FUZZ_CHECK(a.joint == b.joint && a.op == b.op && a.block_length == b.block_length &&
                     a.block_crc == b.block_crc && a.chunk_index == b.chunk_index &&
                     std::memcmp(a.data, b.data, sizeof a.data) == 0);
    }
#elif LTP_FUZZ_DECODER == 8
    const CanFrame f = in.frame(kIdParameterResponseBase + (in.byte() % 16));
    plain_decoder<ParameterResponse>(f, [](const ParameterResponse& m) {
      return m.joint >= 1 && m.joint <= kMaxJoints && static_cast<uint8_t>(m.op) >= 1 &&
             static_cast<uint8_t>(m.op) <= 6 &&
             static_cast<uint8_t>(m.status) < kParameterStatusCount;
    });
    ParameterResponse a, b;
    if (decode(f, a) == DecodeStatus::ok) {
      LTP_FUZZ_CHECK(decode(encode(profile_of(f), a), b) == DecodeStatus::ok);
      LTP_FUZZ_CHECK(a.joint == b.joint && a.op == b.op && a.status == b.status &&
                     a.block_length == b.block_length && a.block_crc == b.block_crc &&
                     a.module_error == b.module_error && a.chunk_index == b.chunk_index &&
                     std::memcmp(a.data, b.data, sizeof a.data) == 0);
    }
#else
#error "LTP_FUZZ_DECODER must select a decoder (1..8)"
#endif
  }
  return 0;
}
