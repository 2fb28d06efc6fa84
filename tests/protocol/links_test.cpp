// The two ends of the bus: JointLink (one joint) and HostLink (the coordinator). Frames for the
// right end change its state; rejected frames are counted by reason and change nothing that
// was accepted before.
#include <gtest/gtest.h>

#include "ltp/protocol/links.hpp"
#include "test_support.hpp"

namespace ltp::protocol {
namespace {

using test::kProfiles;

struct Cycle {
  CanFrame frames[1 + kClassicReferenceChunks];
  uint8_t count = 0;
};

Cycle make_cycle(Profile p, uint8_t sequence, uint8_t joint_count, int salt = 0) {
  JointReference refs[kMaxJoints];
  for (int j = 0; j < kMaxJoints; ++j) refs[j] = test::sample_reference(j + 1 + salt);
  Cycle c;
  c.frames[0] = encode(p, Sync{sequence});
  c.count =
      static_cast<uint8_t>(1 + encode_references(p, sequence, refs, joint_count, &c.frames[1]));
  return c;
}

void deliver(JointLink& link, const Cycle& c, int& references) {
  for (uint8_t i = 0; i < c.count; ++i) {
    JointEvent e;
    ASSERT_EQ(link.receive(c.frames[i], e), DecodeStatus::ok) << "frame " << int{i};
    if (e == JointEvent::reference) ++references;
  }
}

TEST(ProtocolJointLink, EveryJointGetsItsReferenceInBothProfiles) {
  for (Profile p : kProfiles) {
    for (uint8_t n : {uint8_t{1}, uint8_t{6}, uint8_t{7}, uint8_t{14}}) {
      const Cycle c = make_cycle(p, 200, n);
      for (uint8_t joint = 1; joint <= n; ++joint) {
        JointLink link(joint, p);
        int references = 0;
        deliver(link, c, references);
        EXPECT_EQ(references, 1) << test::name(p) << " n " << int{n} << " joint " << int{joint};
        EXPECT_TRUE(test::same(link.reference(), test::sample_reference(joint)));
        EXPECT_EQ(link.reference_sequence(), 200);
        EXPECT_EQ(link.last_sync_sequence(), 200);
        EXPECT_EQ(link.errors().total(), 0u);
      }
    }
  }
}

TEST(ProtocolJointLink, AJointBeyondTheHostsCountGetsNoReference) {
  // Classic: the stream simply ends before this joint's record.
  JointLink classic(9, Profile::classic);
  int references = 0;
  deliver(classic, make_cycle(Profile::classic, 1, 7), references);
  EXPECT_EQ(references, 0);
  // FD: the part that should carry joint 9 holds joints 6 and 7 only; the joint counts it as
  // out of range (a configuration mismatch its diagnostics report).
  JointLink fd(9, Profile::fd);
  const Cycle c = make_cycle(Profile::fd, 1, 7);
  JointEvent e;
  ASSERT_EQ(fd.receive(c.frames[0], e), DecodeStatus::ok);
  ASSERT_EQ(fd.receive(c.frames[1], e), DecodeStatus::ok);  // part 0: not its part
  EXPECT_EQ(fd.receive(c.frames[2], e), DecodeStatus::out_of_range);
  EXPECT_EQ(e, JointEvent::none);
  EXPECT_EQ(fd.errors().out_of_range, 1u);
}

TEST(ProtocolJointLink, FdReferenceOfAnotherCycleIsABadSequence) {
  JointLink link(2, Profile::fd);
  int references = 0;
  deliver(link, make_cycle(Profile::fd, 5, 7), references);
  ASSERT_EQ(references, 1);
  const JointReference before = link.reference();
  // A part whose sequence is not the last Sync's.
  const Cycle other = make_cycle(Profile::fd, 6, 7, 3);
  JointEvent e;
  EXPECT_EQ(link.receive(other.frames[1], e), DecodeStatus::bad_sequence);
  EXPECT_EQ(e, JointEvent::none);
  EXPECT_EQ(link.errors().bad_sequence, 1u);
  EXPECT_TRUE(test::same(link.reference(), before));
  EXPECT_EQ(link.reference_sequence(), 5);
  // A link that never saw a Sync takes the part's own sequence (FD without Syncs, below).
  JointLink fresh(2, Profile::fd);
  EXPECT_EQ(fresh.receive(other.frames[1], e), DecodeStatus::ok);
}

TEST(ProtocolJointLink, FdWithoutSyncAcceptsNewerPartsOnly) {
  JointLink link(7, Profile::fd);  // joint 7: part 1
  const auto part = [](uint8_t sequence, int salt) {
    return make_cycle(Profile::fd, sequence, 7, salt).frames[2];
  };
  JointEvent e;
  ASSERT_EQ(link.receive(part(250, 0), e), DecodeStatus::ok);
  EXPECT_EQ(e, JointEvent::reference);
  EXPECT_TRUE(link.has_reference());
  ASSERT_EQ(link.receive(part(251, 1), e), DecodeStatus::ok);  // next cycle
  ASSERT_EQ(link.receive(part(4, 2), e), DecodeStatus::ok);  // 9 ahead across the wrap: lost cycles
  EXPECT_EQ(link.reference_sequence(), 4);
  EXPECT_TRUE(test::same(link.reference(), test::sample_reference(7 + 2)));
  EXPECT_EQ(link.receive(part(4, 3), e), DecodeStatus::bad_sequence);    // repeated
  EXPECT_EQ(link.receive(part(200, 3), e), DecodeStatus::bad_sequence);  // 60 behind
  EXPECT_EQ(link.receive(part(133, 3), e),
            DecodeStatus::bad_sequence);  // 129 ahead: as old as it is new
  EXPECT_EQ(e, JointEvent::none);
  EXPECT_TRUE(test::same(link.reference(), test::sample_reference(7 + 2)));
  EXPECT_EQ(link.errors().bad_sequence, 3u);
  ASSERT_EQ(link.receive(part(131, 4), e), DecodeStatus::ok);  // 127 ahead
  // Once the host sends Syncs, parts must match them.
  ASSERT_EQ(link.receive(encode(Profile::fd, Sync{140}), e), DecodeStatus::ok);
  EXPECT_EQ(link.receive(part(141, 5), e), DecodeStatus::bad_sequence);
  EXPECT_EQ(link.receive(part(140, 5), e), DecodeStatus::ok);
}

TEST(ProtocolJointLink, ClassicLostChunkSpoilsTheCycleNotTheAcceptedReference) {
  JointLink link(7, Profile::classic);  // joint 7's record is bytes 66..76: chunks 8 and 9
  int references = 0;
  deliver(link, make_cycle(Profile::classic, 1, 7), references);
  ASSERT_EQ(references, 1);
  const JointReference before = link.reference();
  Cycle next = make_cycle(Profile::classic, 2, 7, 5);
  JointEvent e;
  for (uint8_t i = 0; i < next.count; ++i) {
    if (i == 3) continue;  // lost chunk 2
    const DecodeStatus s = link.receive(next.frames[i], e);
    EXPECT_EQ(s, i < 3 ? DecodeStatus::ok : DecodeStatus::bad_sequence) << int{i};
    EXPECT_NE(e, JointEvent::reference);
  }
  EXPECT_EQ(link.errors().bad_sequence, 7u);  // chunks 3..9 (the first one drops the cycle)
  EXPECT_TRUE(test::same(link.reference(), before));
  EXPECT_EQ(link.reference_sequence(), 1);
  // The next complete cycle is accepted again.
  references = 0;
  deliver(link, make_cycle(Profile::classic, 3, 7, 5), references);
  EXPECT_EQ(references, 1);
  EXPECT_TRUE(test::same(link.reference(), test::sample_reference(7 + 5)));
}

TEST(ProtocolJointLink, ClassicRepeatedOrShortChunks) {
  JointLink link(2, Profile::classic);  // bytes 11..21: chunks 1, 2
  Cycle c = make_cycle(Profile::classic, 1, 7);
  JointEvent e;
  ASSERT_EQ(link.receive(c.frames[0], e), DecodeStatus::ok);
  ASSERT_EQ(link.receive(c.frames[1], e), DecodeStatus::ok);
  EXPECT_EQ(link.receive(c.frames[1], e), DecodeStatus::bad_sequence);  // repeated chunk 0
  // A stream that ends inside this joint's record.
  ASSERT_EQ(link.receive(c.frames[0], e), DecodeStatus::ok);
  ASSERT_EQ(link.receive(c.frames[1], e), DecodeStatus::ok);
  CanFrame short_chunk = c.frames[2];
  short_chunk.length = 4;  // bytes 8..11 of the stream: ends at 12 < 22
  EXPECT_EQ(link.receive(short_chunk, e), DecodeStatus::wrong_length);
  short_chunk.length = 0;
  EXPECT_EQ(link.receive(short_chunk, e), DecodeStatus::wrong_length);
  EXPECT_EQ(link.errors().wrong_length, 2u);
  EXPECT_EQ(link.errors().bad_sequence, 1u);
}

TEST(ProtocolJointLink, ModeCommandsEmergencyStopAndParameterRequests) {
  for (Profile p : kProfiles) {
    JointLink link(3, p);
    JointEvent e;
    // Before any cycle a joint has no sequence to check a mode command against: it takes none.
    EXPECT_EQ(link.receive(encode(p, ModeCommand{3, ModeCommandKind::set_mode,
                                                 JointMode::active_lead_through, 5}),
                           e),
              DecodeStatus::bad_sequence);
    EXPECT_EQ(e, JointEvent::none);
    ASSERT_EQ(link.receive(encode(p, Sync{5}), e), DecodeStatus::ok);
    // The cycle's sequence (the Sync came first) and the next one (the command before its Sync).
    ASSERT_EQ(link.receive(encode(p, ModeCommand{3, ModeCommandKind::set_mode,
                                                 JointMode::active_lead_through, 5}),
                           e),
              DecodeStatus::ok);
    EXPECT_EQ(e, JointEvent::mode_command);
    EXPECT_EQ(link.mode_command().mode, JointMode::active_lead_through);
    ASSERT_EQ(link.receive(encode(p, ModeCommand{0, ModeCommandKind::rearm, JointMode::off, 6}), e),
              DecodeStatus::ok);
    EXPECT_EQ(e, JointEvent::mode_command);  // joint 0: every joint
    EXPECT_EQ(link.mode_command().kind, ModeCommandKind::rearm);
    // A command of another cycle (replayed, or late) is refused and changes nothing.
    for (const uint8_t stale : {uint8_t{4}, uint8_t{7}, uint8_t{133}}) {
      EXPECT_EQ(link.receive(
                    encode(p, ModeCommand{3, ModeCommandKind::set_mode, JointMode::off, stale}), e),
                DecodeStatus::bad_sequence);
      EXPECT_EQ(e, JointEvent::none);
      EXPECT_EQ(link.mode_command().kind, ModeCommandKind::rearm);
    }
    ASSERT_EQ(
        link.receive(encode(p, ModeCommand{4, ModeCommandKind::set_mode, JointMode::off, 5}), e),
        DecodeStatus::ok);
    EXPECT_EQ(e, JointEvent::none);  // another joint's
    EXPECT_EQ(link.mode_command().kind, ModeCommandKind::rearm);

    ASSERT_EQ(link.receive(encode(p, EmergencyStop{0, StopReason::host_fault}), e),
              DecodeStatus::ok);
    EXPECT_EQ(e, JointEvent::emergency_stop);
    EXPECT_EQ(link.emergency_stop().reason, StopReason::host_fault);

    ParameterRequest r;
    r.joint = 3;
    r.op = ParameterOp::read_begin;
    ASSERT_EQ(link.receive(encode(p, r), e), DecodeStatus::ok);
    EXPECT_EQ(e, JointEvent::parameter_request);
    r.joint = 4;
    ASSERT_EQ(link.receive(encode(p, r), e), DecodeStatus::ok);
    EXPECT_EQ(e, JointEvent::none);
    // Other joints' states, fault reports and parameter responses: ignored, not counted.
    ASSERT_EQ(link.receive(encode(p, JointState{}), e), DecodeStatus::ok);
    ASSERT_EQ(link.receive(encode(p, FaultReport{}), e), DecodeStatus::ok);
    ASSERT_EQ(link.receive(encode(p, ParameterResponse{}), e), DecodeStatus::ok);
    EXPECT_EQ(e, JointEvent::none);
    EXPECT_EQ(link.errors().total(), 4u);  // the four commands out of their cycle
    EXPECT_EQ(link.errors().bad_sequence, 4u);
  }
}

TEST(ProtocolJointLink, RejectedFramesAreCountedAndChangeNothing) {
  JointLink link(3, Profile::fd);
  JointEvent e;
  ASSERT_EQ(link.receive(encode(Profile::fd, Sync{0}), e), DecodeStatus::ok);
  ASSERT_EQ(link.receive(encode(Profile::fd, ModeCommand{3, ModeCommandKind::set_mode,
                                                         JointMode::position_hold, 0}),
                         e),
            DecodeStatus::ok);
  CanFrame bad = encode(Profile::fd, ModeCommand{3, ModeCommandKind::set_mode, JointMode::off, 0});
  bad.data[2] = 6;
  EXPECT_EQ(link.receive(bad, e), DecodeStatus::bad_crc);  // its CRC no longer fits
  bad.data[4] = mode_command_crc(bad.data);
  EXPECT_EQ(link.receive(bad, e), DecodeStatus::out_of_range);
  EXPECT_EQ(e, JointEvent::none);
  EXPECT_EQ(link.mode_command().mode, JointMode::position_hold);
  bad = encode(Profile::fd, EmergencyStop{});
  bad.length = 3;
  EXPECT_EQ(link.receive(bad, e), DecodeStatus::wrong_length);
  EXPECT_EQ(e, JointEvent::none);
  bad.id = 0x7F0;
  EXPECT_EQ(link.receive(bad, e), DecodeStatus::unknown_identifier);
  bad = encode(Profile::fd, Sync{1});
  bad.extended = true;
  EXPECT_EQ(link.receive(bad, e), DecodeStatus::unknown_identifier);
  EXPECT_EQ(link.last_sync_sequence(), 0);
  // A classic chunk on an FD link is not a frame of this bus.
  EXPECT_EQ(link.receive(make_cycle(Profile::classic, 1, 7).frames[1], e),
            DecodeStatus::unknown_identifier);
  EXPECT_EQ(link.errors().out_of_range, 1u);
  EXPECT_EQ(link.errors().bad_crc, 1u);
  EXPECT_EQ(link.errors().wrong_length, 1u);
  EXPECT_EQ(link.errors().unknown_identifier, 3u);
  // A link configured for a joint that cannot exist accepts nothing.
  JointLink nobody(15, Profile::fd);
  EXPECT_EQ(nobody.receive(encode(Profile::fd, Sync{1}), e), DecodeStatus::out_of_range);
}

TEST(ProtocolHostLink, StatesFaultReportsAndResponses) {
  for (Profile p : kProfiles) {
    HostLink host(7);
    HostEvent e;
    JointState s;
    s.joint = 5;
    s.q_rad = fx::Q16::from_raw(12345);
    s.mode = JointMode::trajectory_replay;
    ASSERT_EQ(host.receive(encode(p, s), e), DecodeStatus::ok);
    EXPECT_EQ(e, HostEvent::state);
    EXPECT_EQ(host.state(5).q_rad, s.q_rad);
    EXPECT_EQ(host.state(5).mode, JointMode::trajectory_replay);
    EXPECT_EQ(host.states_received(5), 1u);
    EXPECT_EQ(host.states_received(4), 0u);

    ASSERT_EQ(host.receive(encode(p, FaultReport{6, 0x11, JointMode::safe_stop, 2, 9}), e),
              DecodeStatus::ok);
    EXPECT_EQ(e, HostEvent::fault_report);
    EXPECT_EQ(host.fault_report().joint, 6);
    ParameterResponse r;
    r.joint = 2;
    r.op = ParameterOp::write_commit;
    r.status = ParameterStatus::rejected_by_module;
    r.module_error = -3;
    ASSERT_EQ(host.receive(encode(p, r), e), DecodeStatus::ok);
    EXPECT_EQ(e, HostEvent::parameter_response);
    EXPECT_EQ(host.parameter_response().module_error, -3);
    ASSERT_EQ(host.receive(encode(p, EmergencyStop{4, StopReason::joint_fault}), e),
              DecodeStatus::ok);
    EXPECT_EQ(e, HostEvent::emergency_stop);
    // Its own frames seen again: ignored.
    const Cycle c = make_cycle(p, 1, 7);
    for (uint8_t i = 0; i < c.count; ++i) {
      ASSERT_EQ(host.receive(c.frames[i], e), DecodeStatus::ok);
      EXPECT_EQ(e, HostEvent::none);
    }
    EXPECT_EQ(host.errors().total(), 0u);

    // A state of a joint the host does not have, and a malformed state: counted, nothing changes.
    s.joint = 8;
    EXPECT_EQ(host.receive(encode(p, s), e), DecodeStatus::unknown_identifier);
    JointState five;
    five.joint = 5;
    CanFrame bad = encode(p, five);
    put_bits(bad.data, kStateMode.start_bit, kStateMode.bit_count, 7);
    EXPECT_EQ(host.receive(bad, e), DecodeStatus::out_of_range);
    EXPECT_EQ(host.state(5).q_rad, fx::Q16::from_raw(12345));
    EXPECT_EQ(host.states_received(5), 1u);
    EXPECT_EQ(host.errors().unknown_identifier, 1u);
    EXPECT_EQ(host.errors().out_of_range, 1u);
  }
}

}  // namespace
}  // namespace ltp::protocol
