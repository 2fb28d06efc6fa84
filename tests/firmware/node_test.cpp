// JointNode: the glue between the codec and the joint module. Cycles (Sync + references ->
// command accepted, one state frame per Sync), mode commands, emergency stop, fault reports,
// and the parameter transfer end to end (write, read back, bad CRC, rejected block keeps the
// old one, write refused while the joint is active).
#include <gtest/gtest.h>

#include <vector>

#include "ltp/crc/crc32.hpp"
#include "ltp/joint/parameters.hpp"
#include "ltp/node/joint_node.hpp"

namespace ltp::node {
namespace {

constexpr protocol::Profile kProfiles[] = {protocol::Profile::classic, protocol::Profile::fd};

using fx::Q16;
using protocol::CanFrame;
using protocol::DecodeStatus;
using protocol::Profile;

// A reference the module accepts (inside its default limits).
protocol::JointReference valid_reference() {
  protocol::JointReference r;
  r.q_ref_rad = Q16::from_real(0.25);
  r.qd_ref_rad_s = Q16::from_real(0.5);
  r.gravity_torque_nm = Q16::from_real(0.75);
  r.model_torque_nm = Q16::from_real(-0.125);
  r.inertia_kgm2 = fx::Q<26>::from_real(0.0625);
  r.coupled_momentum_nms = fx::Q24::from_real(0.03125 / 4);  // inside the default scale's +-0.031
  return r;
}

class Harness {
 public:
  Harness(uint8_t joint, Profile profile)
      : node(joint, profile), host(protocol::kMaxJoints), profile_(profile) {}

  // One host cycle: Sync + references for joints 1..7 (all the same reference), then ticks.
  void cycle(uint8_t sequence, const protocol::JointReference& r, int ticks = 4) {
    last_sequence = sequence;
    send(protocol::encode(profile_, protocol::Sync{sequence}));
    protocol::JointReference refs[protocol::kMaxJoints];
    for (auto& x : refs) x = r;
    CanFrame frames[protocol::kClassicReferenceChunks];
    const uint8_t n = protocol::encode_references(profile_, sequence, refs, 7, frames);
    for (uint8_t i = 0; i < n; ++i) send(frames[i]);
    for (int i = 0; i < ticks; ++i) tick();
  }
  void send(const CanFrame& f) { last_status = node.receive(f, tick_count_); }
  uint8_t last_sequence = 0;  // of the last cycle: a mode command carries it
  Q16 tick() {
    joint::BoardInputs in;
    in.tick_count = tick_count_++;
    in.encoder_counts = encoder_counts;
    // Unless a test sets current_a, the measured current follows the command (a current loop
    // faster than a tick): a reading frozen while the command moves is a stuck sensor.
    in.motor_current_a = measured_current_follows ? last_command_ : current_a;
    const Q16 out = node.tick(in);
    last_command_ = out;
    drain();
    return out;
  }
  // Frames the node sent, decoded by the host side.
  void drain() {
    CanFrame f;
    while (node.next_transmit(f)) {
      protocol::HostEvent e;
      ASSERT_EQ(host.receive(f, e), DecodeStatus::ok);
      sent.push_back(f);
      if (e == protocol::HostEvent::parameter_response)
        responses.push_back(host.parameter_response());
      if (e == protocol::HostEvent::fault_report) faults.push_back(host.fault_report());
    }
  }
  protocol::ParameterResponse request(const protocol::ParameterRequest& r) {
    const size_t before = responses.size();
    send(protocol::encode(profile_, r));
    drain();
    EXPECT_EQ(responses.size(), before + 1);
    return responses.empty() ? protocol::ParameterResponse{} : responses.back();
  }

  // The host's side of a whole-block write; returns the commit's response.
  protocol::ParameterResponse write_block(const uint8_t* block, uint16_t length,
                                          uint32_t announced_crc) {
    protocol::ParameterRequest r;
    r.joint = node.joint();
    r.op = protocol::ParameterOp::write_begin;
    r.block_length = length;
    r.block_crc = announced_crc;
    protocol::ParameterResponse a = request(r);
    if (a.status != protocol::ParameterStatus::ok) return a;
    for (uint8_t c = 0; c < protocol::parameter_chunk_count(length); ++c) {
      protocol::ParameterRequest chunk;
      chunk.joint = node.joint();
      chunk.op = protocol::ParameterOp::write_chunk;
      chunk.chunk_index = c;
      for (uint8_t i = 0; i < protocol::kParameterChunkBytes; ++i) {
        const uint32_t at = uint32_t{c} * protocol::kParameterChunkBytes + i;
        chunk.data[i] = at < length ? block[at] : 0;
      }
      a = request(chunk);
      if (a.status != protocol::ParameterStatus::ok || a.chunk_index != c) return a;
    }
    protocol::ParameterRequest commit;
    commit.joint = node.joint();
    commit.op = protocol::ParameterOp::write_commit;
    return request(commit);
  }

  // The host's side of a whole-block read; checks the CRC like the host must.
  bool read_block(std::vector<uint8_t>& out) {
    protocol::ParameterRequest r;
    r.joint = node.joint();
    r.op = protocol::ParameterOp::read_begin;
    const protocol::ParameterResponse begin = request(r);
    if (begin.status != protocol::ParameterStatus::ok) return false;
    out.assign(begin.block_length, 0);
    for (uint8_t c = 0; c < protocol::parameter_chunk_count(begin.block_length); ++c) {
      r.op = protocol::ParameterOp::read_chunk;
      r.chunk_index = c;
      const protocol::ParameterResponse a = request(r);
      if (a.status != protocol::ParameterStatus::ok || a.chunk_index != c) return false;
      for (uint8_t i = 0; i < protocol::kParameterChunkBytes; ++i) {
        const uint32_t at = uint32_t{c} * protocol::kParameterChunkBytes + i;
        if (at < out.size()) out[at] = a.data[i];
      }
    }
    return crc::crc32(out.data(), out.size()) == begin.block_crc;
  }

  JointNode node;
  protocol::HostLink host;
  std::vector<CanFrame> sent;
  std::vector<protocol::ParameterResponse> responses;
  std::vector<protocol::FaultReport> faults;
  DecodeStatus last_status = DecodeStatus::ok;
  int32_t encoder_counts = 0;
  Q16 current_a{};
  bool measured_current_follows = true;
  Q16 last_command_{};

 private:
  Profile profile_;
  uint32_t tick_count_ = 1000;
};

TEST(ProtocolNode, ModeMappingIsOneToOneBothWays) {
  for (uint8_t m = 0; m < protocol::kJointModeCount; ++m) {
    const auto p = static_cast<protocol::JointMode>(m);
    EXPECT_EQ(to_protocol_mode(to_joint_mode(p)), p);
  }
  EXPECT_EQ(to_joint_mode(protocol::JointMode::passive_lead_through),
            joint::Mode::kPassiveLeadThrough);
  EXPECT_EQ(to_joint_mode(protocol::JointMode::active_lead_through),
            joint::Mode::kActiveLeadThrough);
  EXPECT_EQ(to_joint_mode(protocol::JointMode::position_hold), joint::Mode::kPositionHold);
  EXPECT_EQ(to_joint_mode(protocol::JointMode::trajectory_replay), joint::Mode::kTrajectoryReplay);
  EXPECT_EQ(to_joint_mode(protocol::JointMode::safe_stop), joint::Mode::kSafeStop);
  EXPECT_EQ(to_joint_mode(protocol::JointMode::off), joint::Mode::kOff);
}

TEST(ProtocolNode, WireToHostCommandConversionIsExact) {
  const protocol::JointReference r = valid_reference();
  const joint::HostCommand c = to_host_command(r, 77);
  EXPECT_EQ(c.position_ref_rad.raw(), r.q_ref_rad.raw() * 256);
  EXPECT_EQ(c.velocity_ref_rad_s.raw(), r.qd_ref_rad_s.raw() * 16);
  EXPECT_EQ(c.gravity_torque_nm, r.gravity_torque_nm);
  EXPECT_EQ(c.inertia_kgm2, r.inertia_kgm2);
  EXPECT_EQ(c.coupled_momentum_nms, r.coupled_momentum_nms);
  EXPECT_EQ(c.model_torque_nm, r.model_torque_nm);
  EXPECT_EQ(c.sequence, 77);
  // "No value" stays "no value" (INT32_MIN raw) in every target format.
  protocol::JointReference missing = r;
  missing.q_ref_rad = protocol::kNoValue;
  missing.inertia_kgm2 = fx::Q<26>::from_raw(protocol::kNoValueRaw);
  const joint::HostCommand m = to_host_command(missing, 0);
  EXPECT_EQ(m.position_ref_rad.raw(), fx::kRawMin);
  EXPECT_EQ(m.inertia_kgm2.raw(), fx::kRawMin);
  // The wire's extreme values are inside the module's formats: no saturation.
  protocol::JointReference extreme = r;
  extreme.q_ref_rad = protocol::q16_from_raw(protocol::kRefQ, protocol::raw_min(protocol::kRefQ));
  EXPECT_EQ(to_host_command(extreme, 0).position_ref_rad.raw(), extreme.q_ref_rad.raw() * 256);
}

TEST(ProtocolNode, OneStateFramePerSyncAfterTheTick) {
  for (Profile p : kProfiles) {
    Harness h(3, p);
    h.encoder_counts = 1000;  // from the first tick on: a step would be an overspeed
    for (int i = 0; i < 5; ++i) h.tick();
    EXPECT_TRUE(h.sent.empty()) << "no state frame without a Sync";
    h.cycle(10, valid_reference());
    ASSERT_EQ(h.sent.size(), 1u);
    EXPECT_EQ(h.sent[0].id, protocol::kIdStateBase + 3);
    EXPECT_EQ(h.node.counters().references_accepted, 1u);
    EXPECT_EQ(h.node.module().state().host_sequence, 10);
    const protocol::JointState& s = h.host.state(3);
    EXPECT_EQ(s.sequence_echo, 10 % 4);
    EXPECT_EQ(s.joint_counter, 0);
    EXPECT_EQ(s.mode, protocol::JointMode::off);
    // Position: the module's Q24 value, rounded to the signal's 2^-16 rad.
    EXPECT_EQ(s.q_rad, fx::convert<16>(h.node.module().state().position_rad));
    EXPECT_NE(s.q_rad, Q16::zero());
    h.cycle(11, valid_reference());
    h.cycle(12, valid_reference());
    ASSERT_EQ(h.sent.size(), 3u);
    EXPECT_EQ(h.host.state(3).joint_counter, 2);
    EXPECT_EQ(h.host.state(3).sequence_echo, 0);
    EXPECT_EQ(h.host.states_received(3), 3u);
  }
}

TEST(ProtocolNode, FdCycleWithoutSyncAnswersOncePerPart) {
  Harness h(6, Profile::fd);
  protocol::JointReference refs[protocol::kMaxJoints];
  for (auto& x : refs) x = valid_reference();
  CanFrame frames[protocol::kClassicReferenceChunks];
  for (uint8_t sequence = 30; sequence < 33; ++sequence) {
    const uint8_t n = protocol::encode_references(Profile::fd, sequence, refs, 7, frames);
    for (uint8_t i = 0; i < n; ++i) h.send(frames[i]);
    h.tick();
    h.tick();
  }
  ASSERT_EQ(h.sent.size(), 3u);
  EXPECT_EQ(h.node.counters().references_accepted, 3u);
  EXPECT_EQ(h.host.state(6).sequence_echo, 32 % 4);
  // With the Sync as well (same sequence): still one state frame a cycle.
  h.cycle(33, valid_reference());
  EXPECT_EQ(h.sent.size(), 4u);
}

TEST(ProtocolNode, ModeCommandsRearmAndEmergencyStop) {
  Harness h(2, Profile::fd);
  // A cycle opened by a Sync alone: without a fresh host command the module refuses an active mode.
  h.send(protocol::encode(Profile::fd, protocol::Sync{0}));
  h.send(protocol::encode(
      Profile::fd,
      protocol::ModeCommand{2, protocol::ModeCommandKind::set_mode,
                            protocol::JointMode::active_lead_through, h.last_sequence}));
  EXPECT_EQ(h.node.last_mode_error(), joint::ModeError::kNoFreshHostCommand);
  EXPECT_EQ(h.node.counters().mode_requests_rejected, 1u);
  EXPECT_EQ(h.node.module().state().mode, joint::Mode::kOff);
  h.cycle(1, valid_reference());
  h.send(protocol::encode(
      Profile::fd,
      protocol::ModeCommand{0, protocol::ModeCommandKind::set_mode,
                            protocol::JointMode::active_lead_through, h.last_sequence}));
  EXPECT_EQ(h.node.last_mode_error(), joint::ModeError::kOk);
  h.cycle(2, valid_reference());
  EXPECT_EQ(h.host.state(2).mode, protocol::JointMode::active_lead_through);
  h.send(protocol::encode(Profile::fd,
                          protocol::EmergencyStop{0, protocol::StopReason::operator_button}));
  EXPECT_EQ(h.node.module().state().mode, joint::Mode::kSafeStop);
  h.cycle(3, valid_reference());
  EXPECT_EQ(h.host.state(2).mode, protocol::JointMode::safe_stop);
  // Safe stop is left only by a re-arm.
  h.send(protocol::encode(
      Profile::fd, protocol::ModeCommand{2, protocol::ModeCommandKind::set_mode,
                                         protocol::JointMode::position_hold, h.last_sequence}));
  EXPECT_EQ(h.node.last_mode_error(), joint::ModeError::kInSafeStop);
  h.send(protocol::encode(Profile::fd,
                          protocol::ModeCommand{2, protocol::ModeCommandKind::rearm,
                                                protocol::JointMode::off, h.last_sequence}));
  EXPECT_EQ(h.node.last_mode_error(), joint::ModeError::kOk);
  EXPECT_EQ(h.node.module().state().mode, joint::Mode::kOff);
}

TEST(ProtocolNode, WatchdogFaultIsReportedOnceUntilRearmed) {
  Harness h(4, Profile::classic);
  h.cycle(1, valid_reference());
  h.send(
      protocol::encode(Profile::classic,
                       protocol::ModeCommand{4, protocol::ModeCommandKind::set_mode,
                                             protocol::JointMode::position_hold, h.last_sequence}));
  ASSERT_EQ(h.node.module().state().mode, joint::Mode::kPositionHold);
  // No host data for longer than the watchdog (20 ms = 80 ticks at 4 kHz).
  for (int i = 0; i < 200; ++i) h.tick();
  ASSERT_EQ(h.faults.size(), 1u);
  EXPECT_EQ(h.faults[0].joint, 4);
  EXPECT_NE(h.faults[0].fault_flags & joint::fault::kWatchdog, 0u);
  EXPECT_EQ(h.faults[0].mode, protocol::JointMode::safe_stop);
  h.cycle(2, valid_reference());
  EXPECT_TRUE(h.host.state(4).fault);
  h.send(protocol::encode(Profile::classic,
                          protocol::ModeCommand{4, protocol::ModeCommandKind::rearm,
                                                protocol::JointMode::off, h.last_sequence}));
  ASSERT_EQ(h.node.last_mode_error(), joint::ModeError::kOk);
  h.cycle(3, valid_reference());
  EXPECT_FALSE(h.host.state(4).fault);
  EXPECT_EQ(h.faults.size(), 1u);
}

TEST(ProtocolNode, RejectedReferenceKeepsTheOldCommandAndIsReported) {
  Harness h(1, Profile::fd);
  h.cycle(1, valid_reference());
  // The wire's inertia minifloat cannot carry M_ii <= 0 (its smallest code is positive): a
  // missing inertia is the reference the module must refuse.
  protocol::JointReference bad = valid_reference();
  bad.inertia_kgm2 = fx::Q<26>::from_raw(protocol::kNoValueRaw);
  h.cycle(2, bad);
  EXPECT_EQ(h.node.last_command_error(), joint::CommandError::kMissingValue);
  EXPECT_EQ(h.node.counters().references_rejected, 1u);
  EXPECT_EQ(h.node.module().state().host_sequence, 1);  // the old command stays
  ASSERT_EQ(h.faults.size(), 1u);
  EXPECT_EQ(h.faults[0].fault_flags, joint::fault::kBadHostCommand);
  EXPECT_EQ(h.faults[0].detail_code, static_cast<uint8_t>(joint::CommandError::kMissingValue));
  protocol::JointReference missing = valid_reference();
  missing.gravity_torque_nm = protocol::kNoValue;
  h.cycle(3, missing);
  EXPECT_EQ(h.node.last_command_error(), joint::CommandError::kMissingValue);
}

TEST(ProtocolNode, BadFramesAreCountedByTheLinkAndChangeNothing) {
  Harness h(1, Profile::fd);
  h.cycle(1, valid_reference());
  CanFrame f = protocol::encode(
      Profile::fd, protocol::ModeCommand{1, protocol::ModeCommandKind::set_mode,
                                         protocol::JointMode::position_hold, h.last_sequence});
  f.length = 4;
  h.send(f);
  EXPECT_EQ(h.last_status, DecodeStatus::wrong_length);
  EXPECT_EQ(h.node.module().state().mode, joint::Mode::kOff);
  EXPECT_EQ(h.node.link().errors().wrong_length, 1u);
  f = protocol::encode(Profile::fd, protocol::Sync{9});
  f.id = 0x7FF;
  h.send(f);
  EXPECT_EQ(h.last_status, DecodeStatus::unknown_identifier);
  h.tick();
  EXPECT_EQ(h.sent.size(), 1u);  // no state frame for a frame that was not a Sync
}

TEST(ProtocolNode, TransmitQueueOverflowIsCountedNotCorrupting) {
  Harness h(1, Profile::fd);
  protocol::ParameterRequest r;
  r.joint = 1;
  r.op = protocol::ParameterOp::abort;
  for (int i = 0; i < JointNode::kTransmitQueueFrames + 3; ++i)
    h.node.receive(protocol::encode(Profile::fd, r), 0);
  EXPECT_EQ(h.node.queued_frames(), JointNode::kTransmitQueueFrames);
  EXPECT_EQ(h.node.counters().transmit_overflows, 3u);
  h.drain();
  EXPECT_EQ(h.responses.size(), size_t{JointNode::kTransmitQueueFrames});
  EXPECT_EQ(h.node.queued_frames(), 0);
}

std::vector<uint8_t> block_of(const joint::JointParameters& p) {
  std::vector<uint8_t> b(joint::kParameterBlockBytes);
  EXPECT_EQ(joint::serialize(p, b.data(), b.size()), joint::kParameterBlockBytes);
  return b;
}

TEST(ProtocolNode, ParameterWriteThenReadBackInBothProfiles) {
  for (Profile p : kProfiles) {
    Harness h(5, p);
    joint::JointParameters params = h.node.module().parameters();
    params.kp_nm_rad = Q16::from_real(12.5);
    params.watchdog_timeout_us = 15000;
    const std::vector<uint8_t> block = block_of(params);
    const auto commit = h.write_block(block.data(), static_cast<uint16_t>(block.size()),
                                      crc::crc32(block.data(), block.size()));
    EXPECT_EQ(commit.op, protocol::ParameterOp::write_commit);
    EXPECT_EQ(commit.status, protocol::ParameterStatus::ok) << protocol::to_string(commit.status);
    EXPECT_EQ(h.node.module().parameters().kp_nm_rad, Q16::from_real(12.5));
    EXPECT_EQ(h.node.module().parameters().watchdog_timeout_us, 15000u);
    std::vector<uint8_t> read;
    ASSERT_TRUE(h.read_block(read));
    EXPECT_EQ(read, block);
    // Every response went out in a frame of this bus's profile.
    for (const CanFrame& f : h.sent) EXPECT_EQ(f.fd, p == Profile::fd);
  }
}

TEST(ProtocolNode, ParameterBadCrcKeepsTheOldBlock) {
  Harness h(5, Profile::fd);
  const std::vector<uint8_t> original = block_of(h.node.module().parameters());
  joint::JointParameters params = h.node.module().parameters();
  params.kp_nm_rad = Q16::from_real(3.0);
  std::vector<uint8_t> block = block_of(params);
  const uint32_t crc = crc::crc32(block.data(), block.size());
  auto commit = h.write_block(block.data(), static_cast<uint16_t>(block.size()), crc ^ 1u);
  EXPECT_EQ(commit.status, protocol::ParameterStatus::bad_crc);
  // A block corrupted in transit (one bit of one chunk) with the right CRC announced.
  block[17] ^= 0x10;
  commit = h.write_block(block.data(), static_cast<uint16_t>(block.size()), crc);
  EXPECT_EQ(commit.status, protocol::ParameterStatus::bad_crc);
  std::vector<uint8_t> read;
  ASSERT_TRUE(h.read_block(read));
  EXPECT_EQ(read, original);
}

TEST(ProtocolNode, ParameterBlockRejectedByTheModuleKeepsTheOldOne) {
  Harness h(5, Profile::classic);
  const std::vector<uint8_t> original = block_of(h.node.module().parameters());
  joint::JointParameters params = h.node.module().parameters();
  params.tick_rate_hz = 5;  // outside 1000 .. 20000
  const std::vector<uint8_t> block = block_of(params);
  auto commit = h.write_block(block.data(), static_cast<uint16_t>(block.size()),
                              crc::crc32(block.data(), block.size()));
  EXPECT_EQ(commit.status, protocol::ParameterStatus::rejected_by_module);
  EXPECT_EQ(commit.module_error, static_cast<int16_t>(joint::ParameterError::k_tick_rate_hz));
  // A block of the wrong length for the module's format (CRC right): the module says so.
  const std::vector<uint8_t> shorter(original.begin(), original.end() - 4);
  commit = h.write_block(shorter.data(), static_cast<uint16_t>(shorter.size()),
                         crc::crc32(shorter.data(), shorter.size()));
  EXPECT_EQ(commit.status, protocol::ParameterStatus::rejected_by_module);
  EXPECT_EQ(commit.module_error, static_cast<int16_t>(joint::ParameterError::kWrongLength));
  std::vector<uint8_t> read;
  ASSERT_TRUE(h.read_block(read));
  EXPECT_EQ(read, original);
}

TEST(ProtocolNode, ParameterWriteRefusedWhileActiveAndOutOfOrderChunks) {
  Harness h(6, Profile::fd);
  h.cycle(1, valid_reference());
  h.send(protocol::encode(
      Profile::fd,
      protocol::ModeCommand{6, protocol::ModeCommandKind::set_mode,
                            protocol::JointMode::passive_lead_through, h.last_sequence}));
  ASSERT_EQ(h.node.module().state().mode, joint::Mode::kPassiveLeadThrough);
  const std::vector<uint8_t> block = block_of(h.node.module().parameters());
  auto a = h.write_block(block.data(), static_cast<uint16_t>(block.size()),
                         crc::crc32(block.data(), block.size()));
  EXPECT_EQ(a.op, protocol::ParameterOp::write_begin);
  EXPECT_EQ(a.status, protocol::ParameterStatus::not_allowed);
  h.send(protocol::encode(Profile::fd,
                          protocol::ModeCommand{6, protocol::ModeCommandKind::set_mode,
                                                protocol::JointMode::off, h.last_sequence}));

  protocol::ParameterRequest r;
  r.joint = 6;
  r.op = protocol::ParameterOp::write_begin;
  r.block_length = static_cast<uint16_t>(block.size());
  r.block_crc = crc::crc32(block.data(), block.size());
  ASSERT_EQ(h.request(r).status, protocol::ParameterStatus::ok);
  r.op = protocol::ParameterOp::write_chunk;
  r.chunk_index = 1;  // chunk 0 lost
  EXPECT_EQ(h.request(r).status, protocol::ParameterStatus::bad_sequence);
  r.op = protocol::ParameterOp::write_commit;
  EXPECT_EQ(h.request(r).status,
            protocol::ParameterStatus::bad_sequence);  // the transfer was dropped
  r.op = protocol::ParameterOp::write_begin;
  r.block_length = protocol::kMaxParameterBlockBytes + 1;
  EXPECT_EQ(h.request(r).status, protocol::ParameterStatus::bad_length);
  r.block_length = 0;
  EXPECT_EQ(h.request(r).status, protocol::ParameterStatus::bad_length);
  // Commit before all chunks arrived.
  r.block_length = 20;
  ASSERT_EQ(h.request(r).status, protocol::ParameterStatus::ok);
  r.op = protocol::ParameterOp::write_commit;
  EXPECT_EQ(h.request(r).status, protocol::ParameterStatus::bad_length);
  // One chunk more than the announced length.
  r.op = protocol::ParameterOp::write_begin;
  r.block_length = 5;
  ASSERT_EQ(h.request(r).status, protocol::ParameterStatus::ok);
  r.op = protocol::ParameterOp::write_chunk;
  r.chunk_index = 0;
  ASSERT_EQ(h.request(r).status, protocol::ParameterStatus::ok);
  r.chunk_index = 1;
  EXPECT_EQ(h.request(r).status, protocol::ParameterStatus::bad_length);
  // Reading a chunk without read_begin, or past the end.
  r.op = protocol::ParameterOp::read_chunk;
  r.chunk_index = 0;
  EXPECT_EQ(h.request(r).status, protocol::ParameterStatus::bad_sequence);
  r.op = protocol::ParameterOp::read_begin;
  ASSERT_EQ(h.request(r).status, protocol::ParameterStatus::ok);
  r.op = protocol::ParameterOp::read_chunk;
  r.chunk_index =
      protocol::parameter_chunk_count(static_cast<uint16_t>(joint::kParameterBlockBytes));
  EXPECT_EQ(h.request(r).status, protocol::ParameterStatus::bad_sequence);
  EXPECT_EQ(h.node.module().parameters().kp_nm_rad, joint::JointParameters{}.kp_nm_rad);
}

}  // namespace
}  // namespace ltp::node
