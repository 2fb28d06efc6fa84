// Every message in both profiles: round trips, frame format, saturation, "no value", and every
// decoder's rejections (wrong length, unknown identifier, out-of-range values) leaving its
// output untouched.
#include <gtest/gtest.h>

#include "ltp/crc/crc8.hpp"
#include "ltp/protocol/messages.hpp"
#include "ltp/protocol/parameters.hpp"
#include "test_support.hpp"

namespace ltp::protocol {
namespace {

using fx::Q16;
using test::kProfiles;

void expect_format(const CanFrame& f, Profile p, uint32_t id, uint8_t length) {
  EXPECT_EQ(f.id, id);
  EXPECT_FALSE(f.extended);
  EXPECT_EQ(f.fd, p == Profile::fd);
  EXPECT_EQ(f.bit_rate_switch, p == Profile::fd);
  EXPECT_EQ(f.length, length);
  EXPECT_TRUE(is_well_formed(f));
}

TEST(ProtocolMessages, EmergencyStopRoundTrip) {
  for (Profile p : kProfiles) {
    for (uint8_t source = 0; source <= kMaxJoints; ++source) {
      for (uint8_t reason = 0; reason < kStopReasonCount; ++reason) {
        const EmergencyStop m{source, static_cast<StopReason>(reason)};
        const CanFrame f = encode(p, m);
        expect_format(f, p, kIdEmergencyStop, 2);
        EmergencyStop out;
        ASSERT_EQ(decode(f, out), DecodeStatus::ok);
        EXPECT_EQ(out.source_node, source);
        EXPECT_EQ(out.reason, m.reason);
      }
    }
  }
}

TEST(ProtocolMessages, FaultReportRoundTrip) {
  for (Profile p : kProfiles) {
    for (uint8_t joint = 1; joint <= kMaxJoints; ++joint) {
      for (uint8_t mode = 0; mode < kJointModeCount; ++mode) {
        const FaultReport m{joint, 0x80000021u + joint, static_cast<JointMode>(mode),
                            static_cast<uint8_t>(200 + mode), static_cast<uint16_t>(65000 + joint)};
        const CanFrame f = encode(p, m);
        expect_format(f, p, kIdFaultReportBase + joint, 8);
        FaultReport out;
        ASSERT_EQ(decode(f, out), DecodeStatus::ok);
        EXPECT_EQ(out.joint, joint);
        EXPECT_EQ(out.fault_flags, m.fault_flags);
        EXPECT_EQ(out.mode, m.mode);
        EXPECT_EQ(out.detail_code, m.detail_code);
        EXPECT_EQ(out.joint_counter, m.joint_counter);
      }
    }
  }
}

TEST(ProtocolMessages, ModeCommandRoundTrip) {
  for (Profile p : kProfiles) {
    for (uint8_t joint = 0; joint <= kMaxJoints; ++joint) {
      for (uint8_t kind = 0; kind < kModeCommandKindCount; ++kind) {
        for (uint8_t mode = 0; mode < kJointModeCount; ++mode) {
          const auto sequence = static_cast<uint8_t>(37 * joint + 11 * kind + mode);
          const ModeCommand m{joint, static_cast<ModeCommandKind>(kind),
                              static_cast<JointMode>(mode), sequence};
          const CanFrame f = encode(p, m);
          expect_format(f, p, kIdModeCommand, kModeCommandBytes);
          ModeCommand out;
          ASSERT_EQ(decode(f, out), DecodeStatus::ok);
          EXPECT_EQ(out.joint, joint);
          EXPECT_EQ(out.kind, m.kind);
          EXPECT_EQ(out.mode, m.mode);
          EXPECT_EQ(out.sequence, sequence);
        }
      }
    }
  }
}

TEST(ProtocolMessages, SyncRoundTrip) {
  for (Profile p : kProfiles) {
    for (int s = 0; s < 256; ++s) {
      const CanFrame f = encode(p, Sync{static_cast<uint8_t>(s)});
      expect_format(f, p, kIdSync, 1);
      Sync out;
      ASSERT_EQ(decode(f, out), DecodeStatus::ok);
      EXPECT_EQ(out.sequence, s);
    }
  }
}

JointState sample_state(uint8_t joint) {
  JointState m;
  m.joint = joint;
  m.q_rad = Q16::from_raw(200001 - joint * 7);            // 2^-16 grid
  m.qd_rad_s = Q16::from_raw(-(3000 + joint) << 6);       // 2^-10 grid
  m.motor_torque_nm = Q16::from_raw((joint - 40) << 12);  // 2^-4 grid
  m.tau_ext_nm = Q16::from_raw((joint * 30) << 10);       // 2^-6 grid
  m.mode = static_cast<JointMode>(joint % kJointModeCount);
  m.fault = joint % 2 == 0;
  m.sequence_echo = static_cast<uint8_t>(joint % 4);
  m.joint_counter = static_cast<uint8_t>((joint + 1) % 4);
  return m;
}

TEST(ProtocolMessages, JointStateRoundTripIsExactOnTheSignalGrid) {
  for (Profile p : kProfiles) {
    for (uint8_t joint = 1; joint <= kMaxJoints; ++joint) {
      const JointState m = sample_state(joint);
      const CanFrame f = encode(p, m);
      expect_format(f, p, kIdStateBase + joint, kStateBytes);
      JointState out;
      ASSERT_EQ(decode(f, out), DecodeStatus::ok);
      EXPECT_EQ(out.joint, joint);
      EXPECT_EQ(out.q_rad, m.q_rad);
      EXPECT_EQ(out.qd_rad_s, m.qd_rad_s);
      EXPECT_EQ(out.motor_torque_nm, m.motor_torque_nm);
      EXPECT_EQ(out.tau_ext_nm, m.tau_ext_nm);
      EXPECT_EQ(out.mode, m.mode);
      EXPECT_EQ(out.fault, m.fault);
      EXPECT_EQ(out.sequence_echo, m.sequence_echo);
      EXPECT_EQ(out.joint_counter, m.joint_counter);
    }
  }
}

TEST(ProtocolMessages, JointStateSaturatesAndCarriesNoValue) {
  JointState m = sample_state(3);
  m.q_rad = Q16::from_real(100.0);      // beyond +-8 rad
  m.qd_rad_s = Q16::from_real(-100.0);  // beyond +-8 rad/s
  m.motor_torque_nm = kNoValue;
  m.tau_ext_nm = Q16::from_real(1000.0);  // beyond +-32 Nm
  m.sequence_echo = 7;                    // only the low two bits travel
  JointState out;
  ASSERT_EQ(decode(encode(Profile::fd, m), out), DecodeStatus::ok);
  EXPECT_EQ(out.q_rad, q16_from_raw(kStateQ, raw_max(kStateQ)));
  EXPECT_EQ(out.qd_rad_s, q16_from_raw(kStateQd, raw_min(kStateQd)));
  EXPECT_EQ(out.motor_torque_nm, kNoValue);
  EXPECT_EQ(out.tau_ext_nm, q16_from_raw(kStateTauExt, raw_max(kStateTauExt)));
  EXPECT_NEAR(out.q_rad.to_double(), 8.0, 1e-4);
  EXPECT_EQ(out.sequence_echo, 3);
}

TEST(ProtocolMessages, StateSignalsFillTheFrameWithoutOverlap) {
  uint64_t used = 0;
  for (const SignalSpec& s : kStateSignals) {
    const uint64_t mask = ((uint64_t{1} << s.bit_count) - 1) << s.start_bit;
    EXPECT_EQ(used & mask, 0u) << s.name;
    used |= mask;
    EXPECT_LE(s.start_bit + s.bit_count, 8 * kStateBytes);
  }
  EXPECT_EQ(used, ~uint64_t{0});
  uint32_t bits = 0;
  for (const SignalSpec& s : kReferenceSignals) {
    EXPECT_EQ(s.start_bit, bits) << s.name;  // contiguous, in order
    bits += s.bit_count;
  }
  EXPECT_EQ(bits, 8u * kReferenceRecordBytes);
}

TEST(ProtocolMessages, ReferenceRecordRoundTripSaturationAndNoValue) {
  const JointReference r = test::sample_reference(4);
  uint8_t record[kReferenceRecordBytes] = {};
  encode_reference_record(record, r);
  EXPECT_TRUE(test::same(decode_reference_record(record), r));

  JointReference big;
  big.q_ref_rad = Q16::from_real(-50.0);
  big.qd_ref_rad_s = Q16::from_real(50.0);
  big.gravity_torque_nm = Q16::from_real(-500.0);
  big.model_torque_nm = kNoValue;
  big.inertia_kgm2 = fx::Q<26>::from_real(-3.0);  // below the minifloat's range: its smallest value
  big.coupled_momentum_nms = fx::Q24::from_real(9.0);
  encode_reference_record(record, big);
  const JointReference out = decode_reference_record(record);
  EXPECT_EQ(out.q_ref_rad, q16_from_raw(kRefQ, raw_min(kRefQ)));
  EXPECT_EQ(out.qd_ref_rad_s, q16_from_raw(kRefQd, raw_max(kRefQd)));
  EXPECT_EQ(out.gravity_torque_nm, q16_from_raw(kRefGravity, raw_min(kRefGravity)));
  EXPECT_EQ(out.model_torque_nm, kNoValue);
  EXPECT_EQ(out.inertia_kgm2.to_double(), inertia_wire_min(WireScales{}));
  EXPECT_EQ(out.coupled_momentum_nms.raw(),
            fixed_from_raw(kRefCoupledMomentum, raw_max(kRefCoupledMomentum), 24));
}

TEST(ProtocolMessages, FdReferencesRoundTripForEveryJointCount) {
  JointReference refs[kMaxJoints];
  for (int j = 0; j < kMaxJoints; ++j) refs[j] = test::sample_reference(j + 1);
  for (uint8_t n = 1; n <= kMaxJoints; ++n) {
    CanFrame frames[kClassicReferenceChunks];
    const uint8_t count = encode_references(Profile::fd, 42, refs, n, frames);
    ASSERT_EQ(count, (n + kReferencesPerFdPart - 1) / kReferencesPerFdPart);
    for (uint8_t i = 0; i < count; ++i) {
      EXPECT_EQ(frames[i].id, kIdReferenceFdBase + i);
      EXPECT_TRUE(frames[i].fd && frames[i].bit_rate_switch && is_well_formed(frames[i]));
    }
    for (uint8_t joint = 1; joint <= n; ++joint) {
      const CanFrame& f = frames[(joint - 1) / kReferencesPerFdPart];
      uint8_t sequence = 0;
      JointReference out;
      ASSERT_EQ(decode_fd_reference(f, joint, sequence, out), DecodeStatus::ok)
          << int{n} << " " << int{joint};
      EXPECT_EQ(sequence, 42);
      EXPECT_TRUE(test::same(out, refs[joint - 1]));
    }
    // A joint beyond the count, in the last part: out of range; in another part: not its frame.
    if (n % kReferencesPerFdPart != 0 && n < kMaxJoints) {
      uint8_t sequence = 0;
      JointReference out;
      test::fill_pattern(out);
      EXPECT_EQ(decode_fd_reference(frames[count - 1], static_cast<uint8_t>(n + 1), sequence, out),
                DecodeStatus::out_of_range);
      EXPECT_TRUE(test::still_pattern(out));
    }
  }
  CanFrame frames[kClassicReferenceChunks];
  EXPECT_EQ(encode_references(Profile::fd, 0, refs, 0, frames), 0);
  EXPECT_EQ(encode_references(Profile::fd, 0, refs, kMaxJoints + 1, frames), 0);
}

TEST(ProtocolMessages, ClassicReferencesAreTheRecordsConcatenated) {
  JointReference refs[kMaxJoints];
  for (int j = 0; j < kMaxJoints; ++j) refs[j] = test::sample_reference(j + 1);
  for (uint8_t n = 1; n <= kMaxJoints; ++n) {
    CanFrame frames[kClassicReferenceChunks];
    const uint8_t count = encode_references(Profile::classic, 0, refs, n, frames);
    const uint32_t total = uint32_t{n} * kReferenceRecordBytes;
    ASSERT_EQ(count, (total + 7) / 8);
    uint8_t stream[kClassicReferenceChunks * 8] = {};
    uint32_t at = 0;
    for (uint8_t i = 0; i < count; ++i) {
      EXPECT_EQ(frames[i].id, kIdReferenceClassicBase + i);
      EXPECT_FALSE(frames[i].fd);
      EXPECT_EQ(frames[i].length, i + 1 < count ? 8 : total - 8u * i);
      for (uint8_t b = 0; b < frames[i].length; ++b) stream[at++] = frames[i].data[b];
    }
    for (uint8_t j = 0; j < n; ++j) {
      EXPECT_TRUE(test::same(decode_reference_record(&stream[j * kReferenceRecordBytes]), refs[j]));
    }
  }
}

// ---- rejections ----------------------------------------------------------------------------

template <typename M>
void expect_rejected(const CanFrame& f, DecodeStatus expected, const char* what) {
  M out;
  test::fill_pattern(out);
  EXPECT_EQ(decode(f, out), expected) << what;
  EXPECT_TRUE(test::still_pattern(out)) << what << ": a rejected decode changed its output";
}

template <typename M>
void expect_rejects_length_and_id(const CanFrame& good, const char* what) {
  for (int length = 0; length <= kFdMaxLength; ++length) {
    if (length == good.length) continue;
    CanFrame f = good;
    f.length = static_cast<uint8_t>(length);
    expect_rejected<M>(f, DecodeStatus::wrong_length, what);
  }
  CanFrame f = good;
  f.extended = true;
  expect_rejected<M>(f, DecodeStatus::unknown_identifier, what);
  for (uint32_t id : {0x001u, 0x7FFu, 0x020u, 0x0FFu, 0x1FFu, 0x2FFu, 0x3FFu}) {
    f = good;
    f.id = id;
    expect_rejected<M>(f, DecodeStatus::unknown_identifier, what);
  }
}

TEST(ProtocolMessages, DecodersRejectWrongLengthAndUnknownIdentifier) {
  for (Profile p : kProfiles) {
    expect_rejects_length_and_id<EmergencyStop>(encode(p, EmergencyStop{}), "emergency stop");
    expect_rejects_length_and_id<FaultReport>(encode(p, FaultReport{}), "fault report");
    expect_rejects_length_and_id<ModeCommand>(encode(p, ModeCommand{}), "mode command");
    expect_rejects_length_and_id<Sync>(encode(p, Sync{}), "sync");
    expect_rejects_length_and_id<JointState>(encode(p, JointState{}), "state");
    expect_rejects_length_and_id<ParameterRequest>(encode(p, ParameterRequest{}),
                                                   "parameter request");
    expect_rejects_length_and_id<ParameterResponse>(encode(p, ParameterResponse{}),
                                                    "parameter response");
  }
  // Joint numbers 0 and 15 are not joints.
  CanFrame f = encode(Profile::fd, FaultReport{});
  f.id = kIdFaultReportBase;
  expect_rejected<FaultReport>(f, DecodeStatus::unknown_identifier, "fault report of joint 0");
  f.id = kIdFaultReportBase + kMaxJoints + 1;
  expect_rejected<FaultReport>(f, DecodeStatus::unknown_identifier, "fault report of joint 15");
  f = encode(Profile::fd, JointState{});
  f.id = kIdStateBase;
  expect_rejected<JointState>(f, DecodeStatus::unknown_identifier, "state of joint 0");
  f.id = kIdStateBase + kMaxJoints + 1;
  expect_rejected<JointState>(f, DecodeStatus::unknown_identifier, "state of joint 15");
}

TEST(ProtocolMessages, DecodersRejectOutOfRangeValues) {
  CanFrame f = encode(Profile::fd, EmergencyStop{});
  f.data[0] = kMaxJoints + 1;
  expect_rejected<EmergencyStop>(f, DecodeStatus::out_of_range, "estop source 15");
  f = encode(Profile::fd, EmergencyStop{});
  f.data[1] = kStopReasonCount;
  expect_rejected<EmergencyStop>(f, DecodeStatus::out_of_range, "estop reason");

  f = encode(Profile::fd, FaultReport{});
  f.data[4] = kJointModeCount;
  expect_rejected<FaultReport>(f, DecodeStatus::out_of_range, "fault report mode");

  for (int byte = 0; byte < 3; ++byte) {
    f = encode(Profile::classic, ModeCommand{});
    f.data[byte] =
        byte == 0 ? kMaxJoints + 1 : (byte == 1 ? kModeCommandKindCount : kJointModeCount);
    // With its CRC right for the bad value: the range check is what rejects it.
    f.data[4] = mode_command_crc(f.data);
    expect_rejected<ModeCommand>(f, DecodeStatus::out_of_range, "mode command field");
  }

  for (uint32_t mode = kJointModeCount; mode < 8; ++mode) {
    f = encode(Profile::fd, JointState{});
    put_bits(f.data, kStateMode.start_bit, kStateMode.bit_count, mode);
    expect_rejected<JointState>(f, DecodeStatus::out_of_range, "state mode 6, 7");
  }

  for (uint8_t op : {uint8_t{0}, uint8_t{7}, uint8_t{255}}) {
    f = encode(Profile::fd, ParameterRequest{});
    f.data[0] = op;
    expect_rejected<ParameterRequest>(f, DecodeStatus::out_of_range, "parameter request op");
    f = encode(Profile::fd, ParameterResponse{});
    f.data[0] = op;
    expect_rejected<ParameterResponse>(f, DecodeStatus::out_of_range, "parameter response op");
  }
  f = encode(Profile::fd, ParameterRequest{});
  f.data[1] = 1;  // reserved byte
  expect_rejected<ParameterRequest>(f, DecodeStatus::out_of_range,
                                    "parameter request reserved byte");
  f = encode(Profile::fd, ParameterResponse{});
  f.data[1] = kParameterStatusCount;
  expect_rejected<ParameterResponse>(f, DecodeStatus::out_of_range, "parameter response status");
}

TEST(ProtocolMessages, FdReferenceDecoderRejections) {
  JointReference refs[kMaxJoints] = {};
  CanFrame frames[kClassicReferenceChunks];
  ASSERT_EQ(encode_references(Profile::fd, 9, refs, 7, frames), 2);
  const auto rejected = [](const CanFrame& f, uint8_t joint, DecodeStatus expected) {
    uint8_t sequence = 0x77;
    JointReference out;
    test::fill_pattern(out);
    EXPECT_EQ(decode_fd_reference(f, joint, sequence, out), expected);
    EXPECT_EQ(sequence, 0x77);
    EXPECT_TRUE(test::still_pattern(out));
  };
  CanFrame f = frames[0];
  f.length = 48;
  rejected(f, 1, DecodeStatus::wrong_length);
  f.length = 1;
  rejected(f, 1, DecodeStatus::wrong_length);
  f = frames[0];
  f.data[1] = 0;
  rejected(f, 1, DecodeStatus::out_of_range);
  f.data[1] = kReferencesPerFdPart + 1;
  rejected(f, 1, DecodeStatus::out_of_range);
  f = frames[0];
  f.data[1] = 4;  // says 4 records, but 4 need 48 bytes and this is 64
  rejected(f, 1, DecodeStatus::wrong_length);
  rejected(frames[0], 6, DecodeStatus::unknown_identifier);  // joint 6 is in part 1
  rejected(frames[1], 8, DecodeStatus::out_of_range);        // part 1 carries joints 6, 7 only
  rejected(frames[0], 0, DecodeStatus::out_of_range);
  rejected(frames[0], kMaxJoints + 1, DecodeStatus::out_of_range);
  f = frames[0];
  f.id = kIdReferenceFdBase + kFdReferenceParts;
  rejected(f, 1, DecodeStatus::unknown_identifier);
  f = frames[0];
  f.extended = true;
  rejected(f, 1, DecodeStatus::unknown_identifier);
}

TEST(ProtocolMessages, DecodeErrorsCountEveryReason) {
  DecodeErrors e;
  e.count(DecodeStatus::ok);
  e.count(DecodeStatus::wrong_length);
  e.count(DecodeStatus::unknown_identifier);
  e.count(DecodeStatus::unknown_identifier);
  e.count(DecodeStatus::bad_crc);
  e.count(DecodeStatus::bad_sequence);
  e.count(DecodeStatus::out_of_range);
  EXPECT_EQ(e.wrong_length, 1u);
  EXPECT_EQ(e.unknown_identifier, 2u);
  EXPECT_EQ(e.bad_crc, 1u);
  EXPECT_EQ(e.bad_sequence, 1u);
  EXPECT_EQ(e.out_of_range, 1u);
  EXPECT_EQ(e.total(), 6u);
  EXPECT_STREQ(to_string(DecodeStatus::bad_crc), "bad CRC");
}

}  // namespace
// The mode command's CRC-8 (SAE J1850 over the data id and bytes 0..3): any single changed bit
// and any changed byte is rejected as bad_crc, before its values are looked at.
TEST(ProtocolMessages, AModeCommandWithAnyByteChangedIsRejectedByItsCrc) {
  const uint8_t check[] = {'1', '2', '3', '4', '5', '6', '7', '8', '9'};
  EXPECT_EQ(crc::crc8_sae_j1850(check, sizeof check), 0x4B);  // the published check value
  const CanFrame good =
      encode(Profile::fd, ModeCommand{0, ModeCommandKind::set_mode, JointMode::off, 200});
  ModeCommand out;
  ASSERT_EQ(decode(good, out), DecodeStatus::ok);
  for (int bit = 0; bit < 8 * kModeCommandBytes; ++bit) {
    CanFrame f = good;
    f.data[bit / 8] = static_cast<uint8_t>(f.data[bit / 8] ^ (1u << (bit % 8)));
    expect_rejected<ModeCommand>(f, DecodeStatus::bad_crc, "one flipped bit");
  }
  for (int byte = 0; byte < 4; ++byte) {
    for (int v = 0; v < 256; ++v) {
      CanFrame f = good;
      if (f.data[byte] == v) continue;
      f.data[byte] = static_cast<uint8_t>(v);
      expect_rejected<ModeCommand>(f, DecodeStatus::bad_crc, "a changed byte");
    }
  }
  // The old 3-byte command (and a spoofed "all joints off" of that form) is the wrong length.
  CanFrame old = good;
  old.length = 3;
  expect_rejected<ModeCommand>(old, DecodeStatus::wrong_length, "a 3-byte mode command");
}

}  // namespace ltp::protocol
