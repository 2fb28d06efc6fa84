// The shared CAN codec (firmware/protocol) and the joint node (firmware/node) on fixed
// pseudo-random inputs, built for the host and for the Cortex-M4 target. Each section's
// results (frame bytes, decode statuses, decoded values, error counts, the node's currents and
// transmitted frames) go into one OUT digest, and ctest requires the host's and the target's
// digests to be identical. In-program checks (FAIL lines) hold the round trips and the
// rejections to the codec's documented rules on both platforms.
//
//   encode_<profile>     every message kind with random contents: encode, check the frame's
//                        format, decode back, check each value against the signal's rules
//                        (exact on the grid, half an LSB off it, saturated outside the range,
//                        "no value" kept); references decoded by a JointLink per joint
//   malformed_<profile>  wrong lengths, unknown identifiers, out-of-range codes, bad sequences:
//                        the expected status and an untouched output; then a random frame
//                        stream through a JointLink and a HostLink whose error counts must equal
//                        the statuses they returned
//   node_<profile>       a JointNode (joint 3) through 320 host cycles: Sync + references for 7
//                        joints, 4 ticks each, state frames decoded by a HostLink, a parameter
//                        block written and read back, mode commands, a host lapse (watchdog
//                        fault report), a rejected reference, an emergency stop, re-arms
#include <cstring>

#include "ltp/crc/crc32.hpp"
#include "ltp/joint/parameters.hpp"
#include "ltp/node/joint_node.hpp"
#include "ltp/protocol/links.hpp"
#include "ltp/protocol/messages.hpp"
#include "ltp/protocol/parameters.hpp"
#include "support/report.hpp"

namespace {

using namespace ltp::protocol;
using ltp::fx::Q16;
using ltp::test::Digest;
using ltp::test::Report;
using ltp::test::SplitMix64;

constexpr uint32_t kRoundTripsPerKind = 64;

const char* profile_name(Profile p) {
  return p == Profile::fd ? "fd" : "classic";
}

uint32_t below(SplitMix64& rng, uint32_t n) {
  return rng.next_u32() % n;
}

void add_frame(Digest& d, const CanFrame& f) {
  d.add_u32(f.id);
  d.add_u32(uint32_t{f.length} | (f.extended ? 1u << 8 : 0u) | (f.fd ? 1u << 9 : 0u) |
            (f.bit_rate_switch ? 1u << 10 : 0u));
  const uint32_t n = f.length <= kFdMaxLength ? f.length : kFdMaxLength;
  for (uint32_t i = 0; i < n; i += 4) {
    uint32_t word = 0;
    for (uint32_t b = 0; b < 4 && i + b < n; ++b) word |= uint32_t{f.data[i + b]} << (8 * b);
    d.add_u32(word);
  }
}

// ---- signal values ---------------------------------------------------------------------------
// One raw step of a signal in raw units of a format with F fraction bits (every signal's LSB is
// 2^-F or coarser in the format it is decoded into).
template <int F>
int64_t lsb_raw(const SignalSpec& s) {
  return int64_t{1} << (F + s.lsb_exponent);
}

// A value for signal s: often on its grid inside its range, sometimes off the grid, sometimes
// any 32-bit value (saturation), sometimes "no value".
template <int F = 16>
ltp::fx::Q<F> random_value(SplitMix64& rng, const SignalSpec& s) {
  const uint32_t pick = below(rng, 16);
  if (pick == 0) return ltp::fx::Q<F>::from_raw(kNoValueRaw);
  if (pick < 4) return ltp::fx::Q<F>::from_raw(rng.next_raw_log_uniform());
  const auto span = static_cast<uint64_t>(raw_max(s) - raw_min(s) + 1);
  const int64_t raw = raw_min(s) + static_cast<int64_t>(rng.next_u64() % span);
  int64_t q = raw * lsb_raw<F>(s);
  if (pick >= 10) q += static_cast<int64_t>(rng.next_u64() % static_cast<uint64_t>(lsb_raw<F>(s)));
  return ltp::fx::Q<F>::from_raw(ltp::fx::saturate_i32(q));
}

// What the wire must give back for `sent` (fields.hpp): "no value" stays (or becomes the range
// minimum for a signal without the code); otherwise rounded half up to the grid and saturated
// (to int32 too, short of the "no value" raw). Written here from the rules, not with the
// codec's functions.
template <int F = 16>
bool value_ok(const SignalSpec& s, ltp::fx::Q<F> sent, ltp::fx::Q<F> got) {
  const int64_t lsb = lsb_raw<F>(s);
  const auto clamp32 = [](int64_t v) {
    return v < int64_t{INT32_MIN} + 1 ? int64_t{INT32_MIN} + 1 : (v > INT32_MAX ? INT32_MAX : v);
  };
  const int64_t lo = clamp32(raw_min(s) * lsb);
  const int64_t hi = clamp32(raw_max(s) * lsb);
  if (sent.raw() == kNoValueRaw) return s.has_no_value ? got.raw() == kNoValueRaw : got.raw() == lo;
  const int64_t x = sent.raw();
  const int64_t y = got.raw();
  if (x - lsb / 2 >= hi) return y == hi;  // rounds to the top code or above it
  if (x < lo) return y == lo;
  if (y % lsb != 0) return false;
  // Round half up: the error lies in (-lsb/2, +lsb/2]; none on a 2^-F grid.
  const int64_t error = y - x;
  if (lsb == 1) return error == 0;
  return error > -(lsb / 2) && error <= lsb / 2;
}

// Valid wire scales, anywhere in the protocol's ranges.
WireScales random_scales(SplitMix64& rng) {
  WireScales w;
  w.torque_lsb_exponent = static_cast<int8_t>(
      kTorqueLsbExponentMin +
      static_cast<int32_t>(below(rng, kTorqueLsbExponentMax - kTorqueLsbExponentMin + 1)));
  w.momentum_lsb_exponent = static_cast<int8_t>(
      kMomentumLsbExponentMin +
      static_cast<int32_t>(below(rng, kMomentumLsbExponentMax - kMomentumLsbExponentMin + 1)));
  w.inertia_min_exponent = static_cast<int8_t>(
      kInertiaMinExponentMin +
      static_cast<int32_t>(below(rng, kInertiaMinExponentMax - kInertiaMinExponentMin + 1)));
  return w;
}

// An inertia for scales w: "no value", below, inside (log-uniform over the 8 octaves) or above.
ltp::fx::Q<26> random_inertia(SplitMix64& rng, const WireScales& w) {
  const uint32_t pick = below(rng, 16);
  if (pick == 0) return ltp::fx::Q<26>::from_raw(kNoValueRaw);
  const int unit_shift = w.inertia_min_exponent + 26;
  if (pick == 1)
    return ltp::fx::Q<26>::from_raw(
        static_cast<int32_t>(below(rng, 1u << unit_shift)));  // below the range
  if (pick == 2)
    return ltp::fx::Q<26>::from_raw(
        INT32_MAX - static_cast<int32_t>(below(rng, 1000)));  // above, for most scales
  const uint32_t octave = below(rng, 8);
  const int64_t base = int64_t{1} << (unit_shift + static_cast<int>(octave));
  return ltp::fx::Q<26>::from_raw(ltp::fx::saturate_i32(
      base + static_cast<int64_t>(rng.next_u64() % static_cast<uint64_t>(base))));
}

// The minifloat's rules (messages.hpp): within 2^-10 of the value inside the range (plus one
// raw count of rounding), the range's ends outside it, "no value" kept.
bool inertia_ok(const WireScales& w, ltp::fx::Q<26> sent, ltp::fx::Q<26> got) {
  if (sent.raw() == kNoValueRaw) return got.raw() == kNoValueRaw;
  const int64_t lo = int64_t{1} << (w.inertia_min_exponent + 26);
  const int64_t hi = ((int64_t{1} << 9) + 510) << (w.inertia_min_exponent + 26 + 7 - 9);
  const int64_t x = sent.raw();
  const int64_t y = got.raw();
  if (x <= lo) return y == lo;
  if (x >= hi) return y == hi;
  const int64_t error = y > x ? y - x : x - y;
  return error * 1024 <= x + 1024;
}

JointReference random_reference(SplitMix64& rng, const WireScales& w) {
  JointReference r;
  r.q_ref_rad = random_value(rng, kRefQ);
  r.qd_ref_rad_s = random_value(rng, kRefQd);
  r.gravity_torque_nm = random_value(rng, scaled_signal(kRefGravity, w));
  r.model_torque_nm = random_value(rng, scaled_signal(kRefModelTorque, w));
  r.inertia_kgm2 = random_inertia(rng, w);
  r.coupled_momentum_nms = random_value<24>(rng, scaled_signal(kRefCoupledMomentum, w));
  return r;
}

bool reference_ok(const WireScales& w, const JointReference& sent, const JointReference& got) {
  return value_ok(kRefQ, sent.q_ref_rad, got.q_ref_rad) &&
         value_ok(kRefQd, sent.qd_ref_rad_s, got.qd_ref_rad_s) &&
         value_ok(scaled_signal(kRefGravity, w), sent.gravity_torque_nm, got.gravity_torque_nm) &&
         value_ok(scaled_signal(kRefModelTorque, w), sent.model_torque_nm, got.model_torque_nm) &&
         inertia_ok(w, sent.inertia_kgm2, got.inertia_kgm2) &&
         value_ok<24>(scaled_signal(kRefCoupledMomentum, w), sent.coupled_momentum_nms,
                      got.coupled_momentum_nms);
}

// ---- encode / decode round trips --------------------------------------------------------------
bool frame_format_ok(Profile p, const CanFrame& f, uint8_t payload_bytes) {
  const uint8_t expected = p == Profile::fd ? fd_length_for_payload(payload_bytes) : payload_bytes;
  return is_well_formed(f) && !f.extended && f.fd == (p == Profile::fd) &&
         f.bit_rate_switch == f.fd && f.length == expected;
}

void add_reference(Digest& d, const JointReference& r) {
  d.add_i32(r.q_ref_rad.raw());
  d.add_i32(r.qd_ref_rad_s.raw());
  d.add_i32(r.gravity_torque_nm.raw());
  d.add_i32(r.model_torque_nm.raw());
  d.add_i32(r.inertia_kgm2.raw());
  d.add_i32(r.coupled_momentum_nms.raw());
}

void round_trips(Report& report, Profile p, uint64_t seed) {
  SplitMix64 rng(seed);
  Digest d;
  for (uint32_t k = 0; k < kRoundTripsPerKind; ++k) {
    {
      EmergencyStop m{static_cast<uint8_t>(below(rng, kMaxJoints + 1)),
                      static_cast<StopReason>(below(rng, kStopReasonCount))};
      const CanFrame f = encode(p, m);
      add_frame(d, f);
      LTP_CHECK(report, frame_format_ok(p, f, kEmergencyStopBytes) && f.id == kIdEmergencyStop);
      EmergencyStop got{};
      const DecodeStatus st = decode(f, got);
      d.add_u32(static_cast<uint32_t>(st));
      LTP_CHECK(report, st == DecodeStatus::ok && got.source_node == m.source_node &&
                            got.reason == m.reason);
    }
    {
      FaultReport m;
      m.joint = static_cast<uint8_t>(1 + below(rng, kMaxJoints));
      m.fault_flags = rng.next_u32();
      m.mode = static_cast<JointMode>(below(rng, kJointModeCount));
      m.detail_code = static_cast<uint8_t>(rng.next_u32());
      m.joint_counter = static_cast<uint16_t>(rng.next_u32());
      const CanFrame f = encode(p, m);
      add_frame(d, f);
      LTP_CHECK(report,
                frame_format_ok(p, f, kFaultReportBytes) && f.id == kIdFaultReportBase + m.joint);
      FaultReport got;
      const DecodeStatus st = decode(f, got);
      d.add_u32(static_cast<uint32_t>(st));
      LTP_CHECK(report, st == DecodeStatus::ok && got.joint == m.joint &&
                            got.fault_flags == m.fault_flags && got.mode == m.mode &&
                            got.detail_code == m.detail_code &&
                            got.joint_counter == m.joint_counter);
    }
    {
      ModeCommand m{static_cast<uint8_t>(below(rng, kMaxJoints + 1)),
                    static_cast<ModeCommandKind>(below(rng, kModeCommandKindCount)),
                    static_cast<JointMode>(below(rng, kJointModeCount)),
                    static_cast<uint8_t>(rng.next_u32())};
      const CanFrame f = encode(p, m);
      add_frame(d, f);
      LTP_CHECK(report, frame_format_ok(p, f, kModeCommandBytes) && f.id == kIdModeCommand);
      ModeCommand got;
      const DecodeStatus st = decode(f, got);
      d.add_u32(static_cast<uint32_t>(st));
      LTP_CHECK(report, st == DecodeStatus::ok && got.joint == m.joint && got.kind == m.kind &&
                            got.mode == m.mode && got.sequence == m.sequence);
    }
    {
      const Sync m{static_cast<uint8_t>(rng.next_u32())};
      const CanFrame f = encode(p, m);
      add_frame(d, f);
      LTP_CHECK(report, frame_format_ok(p, f, kSyncBytes) && f.id == kIdSync);
      Sync got{};
      const DecodeStatus st = decode(f, got);
      d.add_u32(static_cast<uint32_t>(st));
      LTP_CHECK(report, st == DecodeStatus::ok && got.sequence == m.sequence);
    }
    {
      JointState m;
      const WireScales w = random_scales(rng);
      m.joint = static_cast<uint8_t>(1 + below(rng, kMaxJoints));
      m.q_rad = random_value(rng, kStateQ);
      m.qd_rad_s = random_value(rng, kStateQd);
      m.motor_torque_nm = random_value(rng, scaled_signal(kStateMotorTorque, w));
      m.tau_ext_nm = random_value(rng, scaled_signal(kStateTauExt, w));
      m.mode = static_cast<JointMode>(below(rng, kJointModeCount));
      m.fault = (rng.next_u32() & 1u) != 0;
      m.sequence_echo = static_cast<uint8_t>(rng.next_u32());  // the wire keeps it modulo 4
      m.joint_counter = static_cast<uint8_t>(rng.next_u32());
      const CanFrame f = encode(p, m, w);
      add_frame(d, f);
      LTP_CHECK(report, frame_format_ok(p, f, kStateBytes) && f.id == kIdStateBase + m.joint);
      JointState got;
      const DecodeStatus st = decode(f, got, w);
      d.add_u32(static_cast<uint32_t>(st));
      d.add_i32(got.q_rad.raw());
      d.add_i32(got.qd_rad_s.raw());
      d.add_i32(got.motor_torque_nm.raw());
      d.add_i32(got.tau_ext_nm.raw());
      LTP_CHECK(report, st == DecodeStatus::ok && got.joint == m.joint && got.mode == m.mode &&
                            got.fault == m.fault && got.sequence_echo == (m.sequence_echo & 3u) &&
                            got.joint_counter == (m.joint_counter & 3u));
      LTP_CHECK(report, value_ok(kStateQ, m.q_rad, got.q_rad) &&
                            value_ok(kStateQd, m.qd_rad_s, got.qd_rad_s) &&
                            value_ok(scaled_signal(kStateMotorTorque, w), m.motor_torque_nm,
                                     got.motor_torque_nm) &&
                            value_ok(scaled_signal(kStateTauExt, w), m.tau_ext_nm, got.tau_ext_nm));
      // Encoding what was decoded gives the same bytes: the wire value is a fixed point.
      LTP_CHECK(report, std::memcmp(encode(p, got, w).data, f.data, kStateBytes) == 0);
    }
    {
      ParameterRequest m;
      m.joint = static_cast<uint8_t>(1 + below(rng, kMaxJoints));
      m.op = static_cast<ParameterOp>(1 + below(rng, 6));
      m.block_length = static_cast<uint16_t>(rng.next_u32());
      m.block_crc = rng.next_u32();
      m.chunk_index = static_cast<uint8_t>(rng.next_u32());
      for (uint8_t& b : m.data) b = static_cast<uint8_t>(rng.next_u32());
      const CanFrame f = encode(p, m);
      add_frame(d, f);
      LTP_CHECK(report, frame_format_ok(p, f, kParameterFrameBytes) &&
                            f.id == kIdParameterRequestBase + m.joint);
      ParameterRequest got;
      const DecodeStatus st = decode(f, got);
      d.add_u32(static_cast<uint32_t>(st));
      bool same = st == DecodeStatus::ok && got.joint == m.joint && got.op == m.op;
      if (m.op == ParameterOp::write_begin) {
        same = same && got.block_length == m.block_length && got.block_crc == m.block_crc;
      } else {
        same = same && got.chunk_index == m.chunk_index &&
               std::memcmp(got.data, m.data, kParameterChunkBytes) == 0;
      }
      LTP_CHECK(report, same);
    }
    {
      ParameterResponse m;
      m.joint = static_cast<uint8_t>(1 + below(rng, kMaxJoints));
      m.op = static_cast<ParameterOp>(1 + below(rng, 6));
      m.status = static_cast<ParameterStatus>(below(rng, kParameterStatusCount));
      m.block_length = static_cast<uint16_t>(rng.next_u32());
      m.block_crc = rng.next_u32();
      m.module_error = static_cast<int16_t>(static_cast<int32_t>(below(rng, 65536)) - 32768);
      m.chunk_index = static_cast<uint8_t>(rng.next_u32());
      for (uint8_t& b : m.data) b = static_cast<uint8_t>(rng.next_u32());
      const CanFrame f = encode(p, m);
      add_frame(d, f);
      LTP_CHECK(report, frame_format_ok(p, f, kParameterFrameBytes) &&
                            f.id == kIdParameterResponseBase + m.joint);
      ParameterResponse got;
      const DecodeStatus st = decode(f, got);
      d.add_u32(static_cast<uint32_t>(st));
      bool same = st == DecodeStatus::ok && got.joint == m.joint && got.op == m.op &&
                  got.status == m.status;
      if (m.op == ParameterOp::read_begin) {
        same = same && got.block_length == m.block_length && got.block_crc == m.block_crc;
      } else if (m.op == ParameterOp::write_commit) {
        same = same && got.module_error == m.module_error;
      } else {
        same = same && got.chunk_index == m.chunk_index &&
               std::memcmp(got.data, m.data, kParameterChunkBytes) == 0;
      }
      LTP_CHECK(report, same);
    }
    {
      // One cycle's references for 1..14 joints, decoded by each joint's own link.
      static JointReference refs[kMaxJoints];
      static WireScales scales[kMaxJoints];
      static CanFrame frames[kClassicReferenceChunks];
      const auto joints = static_cast<uint8_t>(1 + below(rng, kMaxJoints));
      const auto sequence = static_cast<uint8_t>(rng.next_u32());
      for (uint8_t j = 0; j < joints; ++j) {
        scales[j] = random_scales(rng);
        refs[j] = random_reference(rng, scales[j]);
      }
      const uint8_t n = encode_references(p, sequence, refs, joints, frames, scales);
      const uint32_t bytes = uint32_t{joints} * kReferenceRecordBytes;
      const uint32_t expected_frames =
          p == Profile::fd ? (joints + kReferencesPerFdPart - 1u) / kReferencesPerFdPart
                           : (bytes + 7u) / 8u;
      LTP_CHECK(report, n == expected_frames);
      d.add_u32(n);
      for (uint8_t i = 0; i < n; ++i) {
        add_frame(d, frames[i]);
        LTP_CHECK(report, is_well_formed(frames[i]) && frames[i].fd == (p == Profile::fd));
      }
      const CanFrame sync = encode(p, Sync{sequence});
      for (uint8_t j = 1; j <= joints; ++j) {
        JointLink link(j, p);
        LTP_CHECK(report, link.set_wire_scales(scales[j - 1]));
        JointEvent event = JointEvent::none;
        LTP_CHECK(report,
                  link.receive(sync, event) == DecodeStatus::ok && event == JointEvent::sync);
        uint32_t references = 0;
        for (uint8_t i = 0; i < n; ++i) {
          LTP_CHECK(report, link.receive(frames[i], event) == DecodeStatus::ok);
          if (event == JointEvent::reference) ++references;
        }
        LTP_CHECK(report,
                  references == 1 && link.has_reference() && link.reference_sequence() == sequence);
        LTP_CHECK(report, reference_ok(scales[j - 1], refs[j - 1], link.reference()));
        add_reference(d, link.reference());
        if (p == Profile::fd) {
          // The decoder on its own agrees with the link.
          uint8_t seq = 0;
          JointReference direct;
          LTP_CHECK(report, decode_fd_reference(frames[(j - 1) / kReferencesPerFdPart], j, seq,
                                                direct, scales[j - 1]) == DecodeStatus::ok);
          LTP_CHECK(report,
                    seq == sequence && std::memcmp(&direct, &link.reference(), sizeof direct) == 0);
        }
      }
    }
  }
  char label[24] = "encode_";
  std::strcat(label, profile_name(p));
  report.out(label, d);
}

// ---- malformed frames ---------------------------------------------------------------------------
// The lengths a frame of this profile can have.
uint8_t lengths_of(Profile p, uint8_t* out) {
  constexpr uint8_t kFdLengths[] = {0, 1, 2, 3, 4, 5, 6, 7, 8, 12, 16, 20, 24, 32, 48, 64};
  if (p == Profile::classic) {
    for (uint8_t i = 0; i <= kClassicMaxLength; ++i) out[i] = i;
    return kClassicMaxLength + 1;
  }
  for (uint8_t i = 0; i < sizeof kFdLengths; ++i) out[i] = kFdLengths[i];
  return sizeof kFdLengths;
}

// Decodes f as message type M, which must fail with `expected` and leave the output as it was.
template <class M>
void expect_reject(Report& report, Digest& d, const CanFrame& f, DecodeStatus expected,
                   const char* what) {
  M out;
  std::memset(static_cast<void*>(&out), 0x5C, sizeof out);
  M before;
  std::memcpy(static_cast<void*>(&before), static_cast<const void*>(&out), sizeof out);
  const DecodeStatus st = decode(f, out);
  d.add_u32(static_cast<uint32_t>(st));
  const bool ok = st == expected && std::memcmp(static_cast<const void*>(&out),
                                                static_cast<const void*>(&before), sizeof out) == 0;
  report.check(ok, what, __FILE__, __LINE__);
}

template <class M>
void wrong_lengths(Report& report, Digest& d, Profile p, const CanFrame& valid, const char* what) {
  uint8_t lengths[16];
  const uint8_t n = lengths_of(p, lengths);
  for (uint8_t i = 0; i < n; ++i) {
    if (lengths[i] == valid.length) continue;
    CanFrame f = valid;
    f.length = lengths[i];
    expect_reject<M>(report, d, f, DecodeStatus::wrong_length, what);
  }
}

void malformed(Report& report, Profile p, uint64_t seed) {
  Digest d;
  const CanFrame stop = encode(p, EmergencyStop{3, StopReason::bus_fault});
  FaultReport fr;
  fr.joint = 4;
  fr.mode = JointMode::safe_stop;
  const CanFrame fault = encode(p, fr);
  const CanFrame mode =
      encode(p, ModeCommand{2, ModeCommandKind::set_mode, JointMode::position_hold});
  const CanFrame sync = encode(p, Sync{9});
  JointState js;
  js.joint = 5;
  const CanFrame state = encode(p, js);
  ParameterRequest preq;
  preq.joint = 6;
  preq.op = ParameterOp::read_chunk;
  const CanFrame request = encode(p, preq);
  ParameterResponse pres;
  pres.joint = 6;
  pres.op = ParameterOp::read_chunk;
  const CanFrame response = encode(p, pres);

  // Wrong lengths: every length the profile can carry but the message's own.
  wrong_lengths<EmergencyStop>(report, d, p, stop, "emergency stop: wrong length");
  wrong_lengths<FaultReport>(report, d, p, fault, "fault report: wrong length");
  wrong_lengths<ModeCommand>(report, d, p, mode, "mode command: wrong length");
  wrong_lengths<Sync>(report, d, p, sync, "sync: wrong length");
  wrong_lengths<JointState>(report, d, p, state, "state: wrong length");
  wrong_lengths<ParameterRequest>(report, d, p, request, "parameter request: wrong length");
  wrong_lengths<ParameterResponse>(report, d, p, response, "parameter response: wrong length");

  // Unknown identifiers: another message's identifier, the extended format, joints 0 and 15.
  CanFrame f = stop;
  f.extended = true;
  expect_reject<EmergencyStop>(report, d, f, DecodeStatus::unknown_identifier,
                               "emergency stop: extended id");
  expect_reject<Sync>(report, d, mode, DecodeStatus::unknown_identifier, "sync: mode command id");
  expect_reject<ModeCommand>(report, d, sync, DecodeStatus::unknown_identifier,
                             "mode command: sync id");
  for (uint32_t joint : {0u, 15u}) {
    f = state;
    f.id = kIdStateBase + joint;
    expect_reject<JointState>(report, d, f, DecodeStatus::unknown_identifier,
                              "state: joint 0 or 15");
    f = fault;
    f.id = kIdFaultReportBase + joint;
    expect_reject<FaultReport>(report, d, f, DecodeStatus::unknown_identifier,
                               "fault report: joint 0 or 15");
    f = request;
    f.id = kIdParameterRequestBase + joint;
    expect_reject<ParameterRequest>(report, d, f, DecodeStatus::unknown_identifier,
                                    "parameter request: joint 0 or 15");
    f = response;
    f.id = kIdParameterResponseBase + joint;
    expect_reject<ParameterResponse>(report, d, f, DecodeStatus::unknown_identifier,
                                     "parameter response: joint 0 or 15");
  }

  // Out-of-range codes.
  for (uint32_t m = kJointModeCount; m < 8; ++m) {
    f = state;
    put_bits(f.data, kStateMode.start_bit, kStateMode.bit_count, m);
    expect_reject<JointState>(report, d, f, DecodeStatus::out_of_range, "state: mode 6, 7");
  }
  for (uint32_t m : {6u, 7u, 255u}) {
    f = fault;
    f.data[4] = static_cast<uint8_t>(m);
    expect_reject<FaultReport>(report, d, f, DecodeStatus::out_of_range,
                               "fault report: mode out of range");
    f = mode;
    f.data[2] = static_cast<uint8_t>(m);
    expect_reject<ModeCommand>(report, d, f, DecodeStatus::bad_crc, "mode command: a changed byte");
    f.data[4] =
        mode_command_crc(f.data);  // a CRC that fits the bad value: the range check rejects it
    expect_reject<ModeCommand>(report, d, f, DecodeStatus::out_of_range,
                               "mode command: mode out of range");
  }
  f = mode;
  f.data[0] = kMaxJoints + 1;
  f.data[4] = mode_command_crc(f.data);
  expect_reject<ModeCommand>(report, d, f, DecodeStatus::out_of_range, "mode command: joint 15");
  f = mode;
  f.data[1] = kModeCommandKindCount;
  f.data[4] = mode_command_crc(f.data);
  expect_reject<ModeCommand>(report, d, f, DecodeStatus::out_of_range, "mode command: kind 2");
  f = stop;
  f.data[0] = kMaxJoints + 1;
  expect_reject<EmergencyStop>(report, d, f, DecodeStatus::out_of_range,
                               "emergency stop: source 15");
  f = stop;
  f.data[1] = kStopReasonCount;
  expect_reject<EmergencyStop>(report, d, f, DecodeStatus::out_of_range,
                               "emergency stop: reason 4");
  for (uint8_t op : {uint8_t{0}, uint8_t{7}}) {
    f = request;
    f.data[0] = op;
    expect_reject<ParameterRequest>(report, d, f, DecodeStatus::out_of_range,
                                    "parameter request: op 0, 7");
    f = response;
    f.data[0] = op;
    expect_reject<ParameterResponse>(report, d, f, DecodeStatus::out_of_range,
                                     "parameter response: op 0, 7");
  }
  f = request;
  f.data[1] = 1;
  expect_reject<ParameterRequest>(report, d, f, DecodeStatus::out_of_range,
                                  "parameter request: status byte set");
  f = response;
  f.data[1] = kParameterStatusCount;
  expect_reject<ParameterResponse>(report, d, f, DecodeStatus::out_of_range,
                                   "parameter response: status 7");

  // References: FD record counts 0 and 6, a joint the part does not carry, a bad length; the
  // links' sequence rules (classic chunk lost, FD part of another cycle).
  static JointReference refs[kMaxJoints];
  static CanFrame frames[kClassicReferenceChunks];
  for (uint8_t j = 0; j < kMaxJoints; ++j) refs[j].inertia_kgm2 = ltp::fx::Q<26>::from_real(0.0625);
  const uint8_t n = encode_references(p, 9, refs, 7, frames);
  LTP_CHECK(report, encode_references(p, 9, refs, 0, frames) == 0 &&
                        encode_references(p, 9, refs, 15, frames) == 0);
  if (p == Profile::fd) {
    uint8_t seq = 0xA5;
    JointReference out{};
    for (uint8_t count : {uint8_t{0}, uint8_t{6}}) {
      f = frames[0];
      f.data[1] = count;
      d.add_u32(static_cast<uint32_t>(decode_fd_reference(f, 1, seq, out)));
      LTP_CHECK(report,
                decode_fd_reference(f, 1, seq, out) == DecodeStatus::out_of_range && seq == 0xA5);
    }
    LTP_CHECK(report, decode_fd_reference(frames[1], 9, seq, out) ==
                          DecodeStatus::out_of_range);  // part 1 has joints 6, 7
    LTP_CHECK(report, decode_fd_reference(frames[1], 3, seq, out) ==
                          DecodeStatus::unknown_identifier);  // joint 3 is in part 0
    LTP_CHECK(report, decode_fd_reference(frames[0], 0, seq, out) == DecodeStatus::out_of_range);
    f = frames[0];
    f.length = 48;
    LTP_CHECK(report,
              decode_fd_reference(f, 1, seq, out) == DecodeStatus::wrong_length && seq == 0xA5);
    JointLink link(2, p);
    JointEvent e = JointEvent::none;
    link.receive(encode(p, Sync{10}), e);
    d.add_u32(static_cast<uint32_t>(
        link.receive(frames[0], e)));  // a part of cycle 9 after the Sync of cycle 10
    LTP_CHECK(report, link.errors().bad_sequence == 1 && !link.has_reference());
  } else {
    JointLink link(7, p);  // joint 7's record is in bytes 66..76: chunks 8 and 9
    JointEvent e = JointEvent::none;
    link.receive(encode(p, Sync{9}), e);
    for (uint8_t i = 0; i < n; ++i) {
      if (i == 3) continue;  // chunk 3 lost
      d.add_u32(static_cast<uint32_t>(link.receive(frames[i], e)));
    }
    LTP_CHECK(report,
              !link.has_reference() && link.errors().bad_sequence == n - 4u);  // chunks 4..n-1
    CanFrame wrong_profile = frames[0];
    wrong_profile.fd = true;
    LTP_CHECK(report, link.receive(wrong_profile, e) == DecodeStatus::unknown_identifier);
  }

  // A random stream (identifiers around the protocol's blocks, random lengths and bytes) through
  // a joint's link and the host's link: each counts exactly the rejections it returned.
  SplitMix64 rng(seed);
  JointLink joint_link(2, p);
  HostLink host_link(7);
  uint32_t joint_status[6] = {};
  uint32_t host_status[6] = {};
  uint32_t joint_events = 0;
  uint32_t host_events = 0;
  uint8_t lengths[16];
  const uint8_t length_count = lengths_of(p, lengths);
  constexpr uint32_t kBases[] = {
      kIdEmergencyStop, kIdFaultReportBase,      kIdModeCommand,
      kIdSync,          kIdReferenceFdBase,      kIdReferenceClassicBase,
      kIdStateBase,     kIdParameterRequestBase, kIdParameterResponseBase};
  for (uint32_t k = 0; k < 1500; ++k) {
    // A valid frame of a random kind, then (mostly) one corruption: a byte, the length, the
    // identifier; or pure noise around the protocol's identifier blocks.
    const uint32_t r = rng.next_u32();
    CanFrame g;
    switch (r % 8u) {
      case 0:
        g = encode(p, EmergencyStop{static_cast<uint8_t>(rng.next_u32() % 16u),
                                    static_cast<StopReason>(rng.next_u32() % 4u)});
        break;
      case 1:
        g = encode(p, ModeCommand{static_cast<uint8_t>(rng.next_u32() % 4u),
                                  static_cast<ModeCommandKind>(rng.next_u32() % 2u),
                                  static_cast<JointMode>(rng.next_u32() % kJointModeCount)});
        break;
      case 2:
        g = encode(p, Sync{static_cast<uint8_t>(rng.next_u32())});
        break;
      case 3: {
        JointState m;
        m.joint = static_cast<uint8_t>(1 + rng.next_u32() % 9u);
        m.q_rad = Q16::from_raw(rng.next_raw_log_uniform());
        g = encode(p, m);
        break;
      }
      case 4: {
        static JointReference stream_refs[kMaxJoints];
        static CanFrame stream_frames[kClassicReferenceChunks];
        for (JointReference& x : stream_refs) x = random_reference(rng, WireScales{});
        const auto sequence = static_cast<uint8_t>(rng.next_u32());
        const uint8_t count =
            encode_references(p, sequence, stream_refs,
                              static_cast<uint8_t>(1 + rng.next_u32() % kMaxJoints), stream_frames);
        g = stream_frames[rng.next_u32() % count];
        break;
      }
      case 5: {
        ParameterRequest m;
        m.joint = 2;
        m.op = static_cast<ParameterOp>(1 + rng.next_u32() % 6u);
        g = encode(p, m);
        break;
      }
      case 6: {
        ParameterResponse m;
        m.joint = static_cast<uint8_t>(1 + rng.next_u32() % 9u);
        m.op = static_cast<ParameterOp>(1 + rng.next_u32() % 6u);
        g = encode(p, m);
        break;
      }
      default: {
        // Two draws in separate statements: the order of a call's arguments is unspecified.
        const uint32_t id = (r >> 3) % 8u == 0 ? rng.next_u32() % (kMaxStandardId + 1)
                                               : kBases[(r >> 6) % 9u] + (r >> 10) % 20u;
        g = make_frame(p, id, lengths[rng.next_u32() % length_count]);
        for (uint8_t i = 0; i < g.length; ++i) g.data[i] = static_cast<uint8_t>(rng.next_u32());
        break;
      }
    }
    const uint32_t mutation = (r >> 16) % 8u;
    if (mutation < 3 && g.length > 0) {
      g.data[rng.next_u32() % g.length] = static_cast<uint8_t>(rng.next_u32());
    } else if (mutation == 3) {
      g.length = lengths[rng.next_u32() % length_count];
    } else if (mutation == 4) {
      g.id = (g.id + 1 + rng.next_u32() % 3u) & kMaxStandardId;
    } else if (mutation == 5) {
      g.extended = (rng.next_u32() & 1u) != 0;
    }
    JointEvent je = JointEvent::none;
    HostEvent he = HostEvent::none;
    const DecodeStatus js_status = joint_link.receive(g, je);
    const DecodeStatus hs_status = host_link.receive(g, he);
    ++joint_status[static_cast<uint8_t>(js_status)];
    ++host_status[static_cast<uint8_t>(hs_status)];
    joint_events += je != JointEvent::none ? 1u : 0u;
    host_events += he != HostEvent::none ? 1u : 0u;
    d.add_u32(static_cast<uint32_t>(js_status) | uint32_t{static_cast<uint8_t>(je)} << 8 |
              uint32_t{static_cast<uint8_t>(hs_status)} << 16 |
              uint32_t{static_cast<uint8_t>(he)} << 24);
  }
  const auto counted_as_returned = [&](const DecodeErrors& errors, const uint32_t* status) {
    LTP_CHECK(report,
              errors.wrong_length == status[static_cast<uint8_t>(DecodeStatus::wrong_length)]);
    LTP_CHECK(report, errors.unknown_identifier ==
                          status[static_cast<uint8_t>(DecodeStatus::unknown_identifier)]);
    LTP_CHECK(report, errors.bad_crc == status[static_cast<uint8_t>(DecodeStatus::bad_crc)]);
    LTP_CHECK(report,
              errors.bad_sequence == status[static_cast<uint8_t>(DecodeStatus::bad_sequence)]);
    LTP_CHECK(report,
              errors.out_of_range == status[static_cast<uint8_t>(DecodeStatus::out_of_range)]);
    d.add_u32(errors.wrong_length);
    d.add_u32(errors.unknown_identifier);
    d.add_u32(errors.bad_sequence);
    d.add_u32(errors.out_of_range);
  };
  counted_as_returned(joint_link.errors(), joint_status);
  counted_as_returned(host_link.errors(), host_status);
  // The stream is not all noise: each link accepted some frames and rejected some for each of
  // the reasons it can see.
  LTP_CHECK(report, joint_events > 0 && host_events > 0);
  LTP_CHECK(report, joint_link.errors().wrong_length > 0 &&
                        joint_link.errors().unknown_identifier > 0 &&
                        joint_link.errors().out_of_range > 0);
  LTP_CHECK(report, host_link.errors().wrong_length > 0 &&
                        host_link.errors().unknown_identifier > 0 &&
                        host_link.errors().out_of_range > 0);
  d.add_u32(joint_events);
  d.add_u32(host_events);
  char label[24] = "malformed_";
  std::strcat(label, profile_name(p));
  report.out(label, d);
  report.info_value(p == Profile::fd ? "malformed_fd_joint_link_rejections"
                                     : "malformed_classic_joint_link_rejections",
                    joint_link.errors().total());
}

// ---- a joint node through host cycles
// --------------------------------------------------------------
constexpr uint8_t kNodeJoint = 3;
constexpr uint32_t kCycles = 320;
constexpr uint32_t kTicksPerCycle = 4;  // 1 ms host cycle at the default 4 kHz tick
constexpr uint32_t kLapseFirst = 150;   // no host frames for 30 cycles = 120 ticks > the watchdog
constexpr uint32_t kLapseEnd = 180;

class NodeRun {
 public:
  explicit NodeRun(Profile p) : p_(p), node_(kNodeJoint, p), host_(7) {}

  void run(Report& report) {
    report_ = &report;
    // The parameter block the host writes: new PD gain and watchdog, a valid block.
    ltp::joint::JointParameters params = node_.module().parameters();
    params.kp_nm_rad = Q16::from_real(12.5);
    params.watchdog_timeout_us = 15000;
    block_length_ = static_cast<uint16_t>(ltp::joint::serialize(params, block_, sizeof block_));
    LTP_CHECK(*report_, block_length_ == ltp::joint::kParameterBlockBytes);
    const uint32_t block_crc = ltp::crc::crc32(block_, block_length_);
    const uint8_t chunks = parameter_chunk_count(block_length_);
    // Requests, one per cycle from cycle 5: begin with a bad length (refused), then the write,
    // then the read-back.
    const uint32_t write_first = 6;
    const uint32_t commit_cycle = write_first + 1 + chunks;
    const uint32_t read_first = commit_cycle + 1;
    const uint32_t read_end = read_first + 1 + chunks;

    uint32_t syncs = 0;
    for (uint32_t c = 0; c < kCycles; ++c) {
      const bool lapse = c >= kLapseFirst && c < kLapseEnd;
      const auto sequence = static_cast<uint8_t>(c);
      if (!lapse) {
        send(encode(p_, Sync{sequence}));
        ++syncs;
        send_references(sequence, c == 220);
      }
      // Parameter transfer.
      ParameterRequest r;
      r.joint = kNodeJoint;
      if (c == 5) {
        r.op = ParameterOp::write_begin;
        r.block_length = kMaxParameterBlockBytes + 1;
        send(encode(p_, r));
      } else if (c == write_first) {
        r.op = ParameterOp::write_begin;
        r.block_length = block_length_;
        r.block_crc = block_crc;
        send(encode(p_, r));
      } else if (c > write_first && c < commit_cycle) {
        r.op = ParameterOp::write_chunk;
        r.chunk_index = static_cast<uint8_t>(c - write_first - 1);
        for (uint8_t i = 0; i < kParameterChunkBytes; ++i) {
          const uint32_t at = uint32_t{r.chunk_index} * kParameterChunkBytes + i;
          r.data[i] = at < block_length_ ? block_[at] : 0;
        }
        send(encode(p_, r));
      } else if (c == commit_cycle) {
        r.op = ParameterOp::write_commit;
        send(encode(p_, r));
      } else if (c == read_first) {
        r.op = ParameterOp::read_begin;
        send(encode(p_, r));
      } else if (c > read_first && c < read_end) {
        r.op = ParameterOp::read_chunk;
        r.chunk_index = static_cast<uint8_t>(c - read_first - 1);
        send(encode(p_, r));
      }
      // Modes, faults and stray frames.
      if (c == 90)
        send(encode(p_, ModeCommand{kNodeJoint, ModeCommandKind::set_mode,
                                    JointMode::active_lead_through, sequence}));
      if (c == 185)
        send(encode(p_, ModeCommand{0, ModeCommandKind::rearm, JointMode::off, sequence}));
      if (c == 190)
        send(encode(p_,
                    ModeCommand{0, ModeCommandKind::set_mode, JointMode::position_hold, sequence}));
      if (c == 250) send(encode(p_, EmergencyStop{0, StopReason::operator_button}));
      if (c == 260)
        send(encode(p_, ModeCommand{kNodeJoint, ModeCommandKind::rearm, JointMode::off, sequence}));
      if (c == 265)
        send(encode(p_, ModeCommand{kNodeJoint, ModeCommandKind::set_mode,
                                    JointMode::passive_lead_through, sequence}));
      if (c % 37 == 36) {
        CanFrame stray = encode(p_, Sync{sequence});
        stray.id = 0x7F0;  // nobody's identifier
        send(stray);
        stray = encode(
            p_, ModeCommand{kNodeJoint, ModeCommandKind::set_mode, JointMode::off, sequence});
        stray.length = 2;
        send(stray);
      }
      for (uint32_t t = 0; t < kTicksPerCycle; ++t) tick(c);
      modes_seen_ |= 1u << static_cast<uint8_t>(node_.module().state().mode);
    }

    const ltp::node::NodeCounters& n = node_.counters();
    LTP_CHECK(*report_, host_errors_ == 0);
    // One state frame per Sync, none lost in the queue.
    LTP_CHECK(*report_,
              n.state_frames_queued == syncs && host_.states_received(kNodeJoint) == syncs);
    LTP_CHECK(*report_, n.transmit_overflows == 0);
    // The parameter transfer: refused begin, then write accepted and applied, read back equal.
    LTP_CHECK(*report_, responses_ == 2u + 2u * chunks + 2u);
    LTP_CHECK(*report_, commit_status_ == ParameterStatus::ok &&
                            first_begin_status_ == ParameterStatus::bad_length);
    LTP_CHECK(*report_, node_.module().parameters().kp_nm_rad == Q16::from_real(12.5));
    LTP_CHECK(*report_, node_.module().parameters().watchdog_timeout_us == 15000u);
    LTP_CHECK(*report_, read_length_ == block_length_ && read_crc_ == block_crc);
    LTP_CHECK(*report_, std::memcmp(read_, block_, block_length_) == 0 &&
                            ltp::crc::crc32(read_, read_length_) == block_crc);
    // Faults: the lapse latched the watchdog, the zero-inertia reference was rejected.
    LTP_CHECK(*report_, (fault_flags_seen_ & ltp::joint::fault::kWatchdog) != 0);
    LTP_CHECK(*report_, (fault_flags_seen_ & ltp::joint::fault::kBadHostCommand) != 0);
    LTP_CHECK(*report_,
              bad_command_detail_ == static_cast<uint8_t>(ltp::joint::CommandError::kMissingValue));
    LTP_CHECK(*report_, n.references_rejected == 1 && n.references_accepted == syncs - 1);
    // Modes reached: off, active lead-through, safe stop, position hold, passive lead-through.
    constexpr uint32_t kExpectedModes =
        (1u << static_cast<uint8_t>(ltp::joint::Mode::kOff)) |
        (1u << static_cast<uint8_t>(ltp::joint::Mode::kActiveLeadThrough)) |
        (1u << static_cast<uint8_t>(ltp::joint::Mode::kSafeStop)) |
        (1u << static_cast<uint8_t>(ltp::joint::Mode::kPositionHold)) |
        (1u << static_cast<uint8_t>(ltp::joint::Mode::kPassiveLeadThrough));
    LTP_CHECK(*report_, modes_seen_ == kExpectedModes);
    LTP_CHECK(*report_, node_.module().state().mode == ltp::joint::Mode::kPassiveLeadThrough);
    LTP_CHECK(*report_, n.mode_requests_rejected == 0);
    // The stray frames: counted by the node's link, nothing else changed.
    const uint32_t strays = kCycles / 37;
    LTP_CHECK(*report_, node_.link().errors().unknown_identifier == strays &&
                            node_.link().errors().wrong_length == strays);
    d_.add_u32(n.references_accepted);
    d_.add_u32(n.references_rejected);
    d_.add_u32(n.state_frames_queued);
    d_.add_u32(n.fault_reports_queued);
    d_.add_u32(n.parameter_requests);
    d_.add_u32(node_.link().errors().total());
    char label[24] = "node_";
    std::strcat(label, profile_name(p_));
    report_->out(label, d_);
  }

 private:
  void send(const CanFrame& f) {
    const DecodeStatus st = node_.receive(f, board_tick_);
    d_.add_u32(static_cast<uint32_t>(st));
  }

  void send_references(uint8_t sequence, bool bad) {
    static JointReference refs[7];
    static CanFrame frames[kClassicReferenceChunks];
    for (uint8_t j = 0; j < 7; ++j) {
      JointReference& r = refs[j];
      // Hold near the position the joint last reported, plus a small sweep.
      const int32_t sweep = static_cast<int32_t>(sequence % 64u) - 32;
      r.q_ref_rad = Q16::from_raw(host_position_raw_ + sweep * 16);
      r.qd_ref_rad_s = Q16::from_raw(sweep * 64);
      r.gravity_torque_nm = Q16::from_raw((j + 1) * 20000 - 70000);
      r.model_torque_nm = Q16::from_raw(-r.gravity_torque_nm.raw());
      r.inertia_kgm2 = ltp::fx::Q<26>::from_real(0.0625);
      r.coupled_momentum_nms = ltp::fx::convert<24>(Q16::from_raw(sweep * 8));
    }
    if (bad)
      refs[kNodeJoint - 1].inertia_kgm2 =
          ltp::fx::Q<26>::from_raw(kNoValueRaw);  // the module needs every value
    const uint8_t n = encode_references(p_, sequence, refs, 7, frames);
    for (uint8_t i = 0; i < n; ++i) send(frames[i]);
  }

  void tick(uint32_t cycle) {
    ltp::joint::BoardInputs in;
    in.tick_count = board_tick_++;
    // The arm creeps one count every 8 ticks, then back: well below the overspeed limit.
    encoder_step_ += 1;
    in.encoder_counts =
        5000 + static_cast<int32_t>(((cycle / 40) % 2 == 0) ? encoder_step_ / 8
                                                            : (800 - encoder_step_ % 800) / 8);
    // Measured current: half the last command plus a small deterministic ripple.
    in.motor_current_a =
        Q16::from_raw(last_current_raw_ / 2 + static_cast<int32_t>(board_tick_ % 7) * 64 - 192);
    const Q16 out = node_.tick(in);
    last_current_raw_ = out.raw();
    d_.add_i32(out.raw());
    CanFrame f;
    while (node_.next_transmit(f)) {
      add_frame(d_, f);
      HostEvent e = HostEvent::none;
      if (host_.receive(f, e) != DecodeStatus::ok) ++host_errors_;
      if (e == HostEvent::state) host_position_raw_ = host_.state(kNodeJoint).q_rad.raw();
      if (e == HostEvent::fault_report) {
        fault_flags_seen_ |= host_.fault_report().fault_flags;
        if ((host_.fault_report().fault_flags & ltp::joint::fault::kBadHostCommand) != 0) {
          bad_command_detail_ = host_.fault_report().detail_code;
        }
      }
      if (e == HostEvent::parameter_response) on_response(host_.parameter_response());
    }
  }

  void on_response(const ParameterResponse& r) {
    ++responses_;
    d_.add_u32(static_cast<uint32_t>(r.status));
    if (r.op == ParameterOp::write_begin && responses_ == 1) first_begin_status_ = r.status;
    if (r.op == ParameterOp::write_commit) commit_status_ = r.status;
    if (r.op == ParameterOp::read_begin && r.status == ParameterStatus::ok) {
      read_length_ = r.block_length;
      read_crc_ = r.block_crc;
    }
    if (r.op == ParameterOp::read_chunk && r.status == ParameterStatus::ok) {
      for (uint8_t i = 0; i < kParameterChunkBytes; ++i) {
        const uint32_t at = uint32_t{r.chunk_index} * kParameterChunkBytes + i;
        if (at < read_length_ && at < sizeof read_) read_[at] = r.data[i];
      }
    }
  }

  Report* report_ = nullptr;
  Profile p_;
  ltp::node::JointNode node_;
  HostLink host_;
  Digest d_;
  uint32_t board_tick_ = 0xFFFFFF00u;  // the board counter wraps during the run
  uint32_t encoder_step_ = 0;
  int32_t last_current_raw_ = 0;
  int32_t host_position_raw_ = 0;
  uint32_t host_errors_ = 0;
  uint32_t fault_flags_seen_ = 0;
  uint8_t bad_command_detail_ = 0;
  uint32_t modes_seen_ = 0;
  uint32_t responses_ = 0;
  ParameterStatus first_begin_status_ = ParameterStatus::ok;
  ParameterStatus commit_status_ = ParameterStatus::bad_request;
  uint8_t block_[kMaxParameterBlockBytes] = {};
  uint16_t block_length_ = 0;
  uint8_t read_[kMaxParameterBlockBytes] = {};
  uint16_t read_length_ = 0;
  uint32_t read_crc_ = 0;
};

// Large (a JointNode and two parameter blocks each): static storage rather than the stack.
NodeRun g_classic_run(Profile::classic);
NodeRun g_fd_run(Profile::fd);

}  // namespace

int main() {
  Report report;
  for (Profile p : {Profile::classic, Profile::fd}) {
    round_trips(report, p, p == Profile::fd ? 0xFD01u : 0xC101u);
    malformed(report, p, p == Profile::fd ? 0xFD02u : 0xC102u);
    (p == Profile::fd ? g_fd_run : g_classic_run).run(report);
  }
  return report.finish();
}
