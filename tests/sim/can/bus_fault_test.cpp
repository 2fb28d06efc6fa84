// Fault injection (drop, corrupt with retransmission, delay), fault confinement, bus-off and
// recovery, and determinism of the seeded injection of the virtual CAN bus (sim/can).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <vector>

#include "ltp/sim/can/virtual_bus.hpp"

namespace ltp::sim::can {
namespace {

CanFrame frame(uint32_t id, uint8_t tag = 0, uint8_t length = 8) {
  CanFrame f;
  f.id = id;
  f.length = length;
  for (uint8_t i = 0; i < length; ++i) f.data[i] = static_cast<uint8_t>(tag + i);
  return f;
}

std::vector<RxFrame> drain(VirtualBus& bus, NodeId node) {
  std::vector<RxFrame> out;
  RxFrame rx;
  while (bus.receive(node, rx)) out.push_back(rx);
  return out;
}

TEST(SimCanFaultDrop, DropRuleRemovesFrameForAllReceiversButSenderSeesSuccess) {
  VirtualBus bus;
  const NodeId a = bus.attach("a");
  const NodeId b = bus.attach("b");
  const NodeId c = bus.attach("c");
  FaultRule rule;
  rule.action = FaultAction::drop;
  rule.id = 0x123;
  const RuleId id = bus.add_fault_rule(rule);
  ASSERT_EQ(bus.send(a, frame(0x123)), SendStatus::queued);
  ASSERT_EQ(bus.send(a, frame(0x124)), SendStatus::queued);
  bus.advance_to(1'000'000);
  const auto rb = drain(bus, b);
  ASSERT_EQ(rb.size(), 1u);
  EXPECT_EQ(rb[0].frame.id, 0x124u);
  EXPECT_EQ(drain(bus, c).size(), 1u);
  EXPECT_EQ(bus.node_statistics(a).frames_sent, 2u);
  EXPECT_EQ(bus.statistics().drops, 2u);  // two receptions
  EXPECT_EQ(bus.rule_counters(id).matches, 1u);
  EXPECT_EQ(bus.rule_counters(id).fires, 1u);
  EXPECT_EQ(bus.transmit_error_count(a), 0u);
}

TEST(SimCanFaultDrop, DropForOneReceiverOnly) {
  VirtualBus bus;
  const NodeId a = bus.attach("a");
  const NodeId b = bus.attach("b");
  const NodeId host = bus.attach("host");
  FaultRule rule;
  rule.action = FaultAction::drop;
  rule.receiver = host;
  rule.nth = 2;  // only the second matching frame
  bus.add_fault_rule(rule);
  for (uint8_t i = 0; i < 3; ++i) ASSERT_EQ(bus.send(a, frame(0x100u + i)), SendStatus::queued);
  bus.advance_to(1'000'000);
  const auto rh = drain(bus, host);
  ASSERT_EQ(rh.size(), 2u);
  EXPECT_EQ(rh[0].frame.id, 0x100u);
  EXPECT_EQ(rh[1].frame.id, 0x102u);
  EXPECT_EQ(drain(bus, b).size(), 3u);
}

TEST(SimCanFaultCorrupt, CorruptedFrameIsRetransmittedAfterAnErrorFrame) {
  VirtualBus bus;
  const NodeId a = bus.attach("a");
  const NodeId b = bus.attach("b");
  FaultRule rule;
  rule.action = FaultAction::corrupt;
  rule.sender = a;
  rule.nth = 2;
  bus.add_fault_rule(rule);
  std::vector<BusEvent> events;
  std::vector<uint32_t> ids;
  bus.add_observer([&](const BusEvent& e) {
    events.push_back(e);
    ids.push_back(e.frame != nullptr ? e.frame->id : 0);
  });
  const CanFrame f1 = frame(0x200, 1);
  const CanFrame f2 = frame(0x201, 2);
  ASSERT_EQ(bus.send(a, f1), SendStatus::queued);
  ASSERT_EQ(bus.send(a, f2), SendStatus::queued);
  bus.advance_to(1'000'000);
  ASSERT_EQ(events.size(), 3u);
  EXPECT_EQ(events[0].kind, BusEventKind::frame);
  EXPECT_EQ(events[1].kind, BusEventKind::error_frame);
  EXPECT_EQ(events[2].kind, BusEventKind::frame);
  EXPECT_EQ(ids[2], 0x201u);
  EXPECT_EQ(ids[1], 0x201u);
  // The corrupted attempt runs to its ACK delimiter, then the error frame (kErrorFrameBits).
  const uint64_t t1 = bus.frame_time_ns(f1);
  const uint64_t t2 = bus.frame_time_ns(f2);
  const uint64_t corrupted = t2 - kTailAfterAckBits * 1000 + kErrorFrameBits * 1000;
  EXPECT_EQ(events[1].start_ns, t1);
  EXPECT_EQ(events[1].time_ns, t1 + t2 - kTailAfterAckBits * 1000);
  EXPECT_EQ(events[2].start_ns, t1 + corrupted);
  const auto rb = drain(bus, b);
  ASSERT_EQ(rb.size(), 2u);
  EXPECT_EQ(rb[1].frame.data[0], 2);
  EXPECT_EQ(bus.statistics().error_frames, 1u);
  EXPECT_EQ(bus.statistics().busy_ns, t1 + corrupted + t2);
  EXPECT_EQ(bus.id_statistics().at(0x201).error_frames, 1u);
  // Fault confinement: +8 for the transmitter's error, -1 for its next success; +1 / -1 for
  // the receiver.
  EXPECT_EQ(bus.transmit_error_count(a), 7u);
  EXPECT_EQ(bus.receive_error_count(b), 0u);
  EXPECT_EQ(bus.node_statistics(a).tx_errors, 1u);
  // Queueing delay of the retransmitted frame runs to the start of its good attempt.
  EXPECT_EQ(bus.statistics().max_queueing_delay_ns, t1 + corrupted);
}

TEST(SimCanFaultCorrupt, RepeatedErrorsMakeTheSenderErrorPassiveThenBusOff) {
  BusSettings s;
  s.auto_bus_off_recovery = false;  // stay bus-off for the checks at the end
  VirtualBus bus(s);
  const NodeId bad = bus.attach("bad");
  const NodeId good = bus.attach("good");
  const NodeId host = bus.attach("host");
  FaultRule rule;
  rule.action = FaultAction::corrupt;
  rule.sender = bad;
  bus.add_fault_rule(rule);
  std::vector<BusEvent> events;  // frame pointers are only valid inside the callback
  std::vector<uint32_t> ids;
  bus.add_observer([&](const BusEvent& e) {
    events.push_back(e);
    ids.push_back(e.frame != nullptr ? e.frame->id : 0);
  });
  ASSERT_EQ(bus.send(bad, frame(0x050)), SendStatus::queued);
  ASSERT_EQ(bus.send(bad, frame(0x051)), SendStatus::queued);
  const CanFrame f = frame(0x050);
  const uint64_t attempt_ns =
      bus.frame_time_ns(f) - kTailAfterAckBits * 1000 + kErrorFrameBits * 1000;
  // 15 errors: TEC 120, still error-active.
  bus.advance_to(15 * attempt_ns);
  EXPECT_EQ(bus.transmit_error_count(bad), 120u);
  EXPECT_EQ(bus.error_state(bad), ErrorState::error_active);
  bus.advance_to(16 * attempt_ns);
  EXPECT_EQ(bus.transmit_error_count(bad), 128u);
  EXPECT_EQ(bus.error_state(bad), ErrorState::error_passive);
  // An error-passive sender waits 8 more bits ("suspend transmission"): the good node, queued
  // now, gets the bus first.
  ASSERT_EQ(bus.send(good, frame(0x700)), SendStatus::queued);
  bus.advance_to(16 * attempt_ns + 1);
  bus.advance_to(60 * attempt_ns);
  // 32 errors in all: TEC 256 -> bus-off, its queue is gone.
  EXPECT_EQ(bus.error_state(bad), ErrorState::bus_off);
  EXPECT_EQ(bus.tx_pending(bad), 0u);
  EXPECT_EQ(bus.node_statistics(bad).frames_lost_bus_off, 2u);
  EXPECT_EQ(bus.node_statistics(bad).tx_errors, 32u);
  EXPECT_EQ(bus.send(bad, frame(0x052)), SendStatus::bus_off);
  std::size_t error_frames = 0;
  bool good_went_after_16 = false;
  for (std::size_t i = 0; i < events.size(); ++i) {
    if (events[i].kind == BusEventKind::error_frame) ++error_frames;
    if (events[i].kind == BusEventKind::frame && ids[i] == 0x700)
      good_went_after_16 = error_frames == 16;
  }
  EXPECT_EQ(error_frames, 32u);
  EXPECT_TRUE(good_went_after_16);
  EXPECT_EQ(events.back().kind, BusEventKind::bus_off);
  EXPECT_EQ(drain(bus, host).size(), 1u);  // only the good node's frame got through
  // Receivers counted +1 per error, -1 for the good frame.
  EXPECT_EQ(bus.receive_error_count(host), 31u);
}

TEST(SimCanFaultCorrupt, ErrorPassiveSenderFramesCarryEsi) {
  VirtualBus bus;
  const NodeId a = bus.attach("a");
  bus.attach("b");
  FaultRule rule;
  rule.action = FaultAction::corrupt;
  rule.max_fires = 16;
  bus.add_fault_rule(rule);
  std::vector<bool> esi;
  bus.add_observer([&](const BusEvent& e) {
    if (e.kind == BusEventKind::frame) esi.push_back(e.error_passive);
  });
  ASSERT_EQ(bus.send(a, frame(0x10)), SendStatus::queued);
  bus.advance_to(100'000'000);
  ASSERT_EQ(esi.size(), 1u);
  EXPECT_TRUE(esi[0]);
  EXPECT_EQ(bus.transmit_error_count(a), 127u);
  ASSERT_EQ(bus.send(a, frame(0x10)), SendStatus::queued);
  bus.advance_to(200'000'000);
  ASSERT_EQ(esi.size(), 2u);
  EXPECT_FALSE(esi[1]);
}

TEST(SimCanFaultDelay, DelayedFrameArrivesLaterAndAfterItsSuccessor) {
  VirtualBus bus;
  const NodeId a = bus.attach("a");
  const NodeId b = bus.attach("b");
  FaultRule rule;
  rule.action = FaultAction::delay;
  rule.id = 0x300;
  rule.delay_ns = 500'000;
  bus.add_fault_rule(rule);
  ASSERT_EQ(bus.send(a, frame(0x300)), SendStatus::queued);
  ASSERT_EQ(bus.send(a, frame(0x301)), SendStatus::queued);
  bus.advance_to(10'000'000);
  const auto rb = drain(bus, b);
  ASSERT_EQ(rb.size(), 2u);
  EXPECT_EQ(rb[0].frame.id, 0x301u);
  EXPECT_EQ(rb[1].frame.id, 0x300u);
  EXPECT_EQ(rb[1].time_ns, rb[1].bus_end_ns + 500'000);
  EXPECT_EQ(rb[0].time_ns, rb[0].bus_end_ns);
  EXPECT_EQ(bus.statistics().delays, 1u);
}

TEST(SimCanBusOff, ForcedBusOffStopsTxAndRxAndRecoversAfter128Times11Bits) {
  BusSettings s;
  s.nominal_bit_s = 500'000;  // 2 us bits: recovery 128 * 11 * 2 us = 2.816 ms of idle bus
  VirtualBus bus(s);
  const NodeId j = bus.attach("joint");
  const NodeId h = bus.attach("host");
  std::vector<BusEvent> events;
  bus.add_observer([&](const BusEvent& e) { events.push_back(e); });
  ASSERT_EQ(bus.send(j, frame(0x100)), SendStatus::queued);
  ASSERT_EQ(bus.send(j, frame(0x101)), SendStatus::queued);
  bus.advance_to(1'000);
  bus.force_bus_off(j);  // mid-frame: the frame breaks off, the host signals an error
  EXPECT_EQ(bus.error_state(j), ErrorState::bus_off);
  EXPECT_EQ(bus.tx_pending(j), 0u);
  EXPECT_EQ(bus.send(j, frame(0x102)), SendStatus::bus_off);
  // The host's frame is not received by the bus-off joint.
  ASSERT_EQ(bus.send(h, frame(0x200)), SendStatus::queued);
  bus.advance_to(1'500'000);
  EXPECT_EQ(bus.rx_pending(j), 0u);
  EXPECT_EQ(bus.rx_pending(h), 0u);
  EXPECT_EQ(bus.statistics().error_frames, 1u);
  // Recovery: the error frame's delimiter and intermission (11 recessive bits) and the host
  // frame's tail (ACK delimiter, EOF, intermission) are the first two sequences, then 126
  // more of idle bus.
  const uint64_t error_end = 1'000 + kErrorFrameBits * 2'000;
  const uint64_t host_end = error_end + bus.frame_time_ns(frame(0x200));
  const uint64_t recovered_at = host_end - 11 * 2'000 + 127ull * 11 * 2'000;
  bus.advance_to(recovered_at - 1);
  EXPECT_EQ(bus.error_state(j), ErrorState::bus_off);
  bus.advance_to(recovered_at);
  EXPECT_EQ(bus.error_state(j), ErrorState::error_active);
  EXPECT_EQ(bus.transmit_error_count(j), 0u);
  ASSERT_EQ(events.back().kind, BusEventKind::recovered);
  EXPECT_EQ(events.back().time_ns, recovered_at);
  ASSERT_EQ(bus.send(j, frame(0x103)), SendStatus::queued);
  bus.advance_to(recovered_at + 1'000'000);
  EXPECT_EQ(bus.rx_pending(h), 1u);
}

TEST(SimCanBusOff, BusyBusCountsOneSequencePerFrameTail) {
  // On a bus with back-to-back frames a bus-off node only sees one 11-bit recessive run per
  // frame (ACK delimiter, EOF, intermission), so recovery takes 128 frames.
  VirtualBus bus;
  const NodeId j = bus.attach("joint");
  NodeSettings deep;
  deep.tx_queue_capacity = 200;
  const NodeId h = bus.attach("host", deep);
  bus.force_bus_off(j);
  for (int i = 0; i < 127; ++i) ASSERT_EQ(bus.send(h, frame(0x300)), SendStatus::queued) << i;
  const uint64_t frame_ns = bus.frame_time_ns(frame(0x300));
  bus.advance_to(127 * frame_ns - 1);
  EXPECT_EQ(bus.error_state(j), ErrorState::bus_off) << "127 frames leave it one sequence short";
  bus.advance_to(127 * frame_ns + 11'000);
  EXPECT_EQ(bus.error_state(j), ErrorState::error_active);
}

TEST(SimCanBusOff, BusOffByErrorCountersRecoversAutomaticallyAndSendsAgain) {
  VirtualBus bus;
  const NodeId bad = bus.attach("bad");
  const NodeId host = bus.attach("host");
  FaultRule rule;
  rule.action = FaultAction::corrupt;
  rule.sender = bad;
  rule.max_fires = 32;
  bus.add_fault_rule(rule);
  uint64_t bus_off_at = 0;
  uint64_t recovered_at = 0;
  uint64_t last_error_end = 0;
  bus.add_observer([&](const BusEvent& e) {
    if (e.kind == BusEventKind::bus_off) bus_off_at = e.time_ns;
    if (e.kind == BusEventKind::recovered) recovered_at = e.time_ns;
    if (e.kind == BusEventKind::error_frame) last_error_end = e.time_ns + kErrorFrameBits * 1000;
  });
  ASSERT_EQ(bus.send(bad, frame(0x123)), SendStatus::queued);
  bus.advance_to(100'000'000);
  ASSERT_GT(bus_off_at, 0u);
  // The error frame's delimiter and intermission are the first sequence, then 127 of idle bus.
  EXPECT_EQ(recovered_at, last_error_end - 11'000 + 128ull * 11'000);
  EXPECT_EQ(bus.error_state(bad), ErrorState::error_active);
  EXPECT_EQ(bus.transmit_error_count(bad), 0u);
  EXPECT_EQ(bus.node_statistics(bad).frames_lost_bus_off, 1u);
  ASSERT_EQ(bus.send(bad, frame(0x124)), SendStatus::queued);  // the rule has used its 32 fires
  bus.advance_to(101'000'000);
  RxFrame rx;
  ASSERT_TRUE(bus.receive(host, rx));
  EXPECT_EQ(rx.frame.id, 0x124u);
  EXPECT_FALSE(bus.receive(host, rx));
}

TEST(SimCanBusOff, ManualRecoveryWhenAutomaticIsOff) {
  BusSettings s;
  s.auto_bus_off_recovery = false;
  VirtualBus bus(s);
  const NodeId j = bus.attach("joint");
  bus.attach("host");
  bus.force_bus_off(j);
  bus.advance_to(1'000'000'000);
  EXPECT_EQ(bus.error_state(j), ErrorState::bus_off);
  bus.recover(j);
  EXPECT_EQ(bus.error_state(j), ErrorState::error_active);
  EXPECT_EQ(bus.send(j, frame(0x1)), SendStatus::queued);
}

// --- Probabilities and determinism ---------------------------------------------------------------

struct Trace {
  std::vector<uint64_t> times;
  std::vector<uint32_t> ids;
  uint64_t error_frames = 0;
  uint64_t drops = 0;
  std::vector<std::vector<uint8_t>> seen_by_j0;  // per sender, the cycle tags j0 received
};

Trace run_random_faults(uint64_t seed) {
  BusSettings s;
  s.seed = seed;
  VirtualBus bus(s);
  std::vector<NodeId> joints;
  for (int i = 0; i < 7; ++i) joints.push_back(bus.attach("j" + std::to_string(i)));
  const NodeId host = bus.attach("host");
  FaultRule drop;
  drop.action = FaultAction::drop;
  drop.probability = 0.3;
  drop.receiver = host;
  bus.add_fault_rule(drop);
  FaultRule corrupt;
  corrupt.action = FaultAction::corrupt;
  corrupt.probability = 0.01;
  bus.add_fault_rule(corrupt);
  FaultRule delay;
  delay.action = FaultAction::delay;
  delay.probability = 0.05;
  delay.delay_ns = 300'000;
  bus.add_fault_rule(delay);
  Trace t;
  for (uint64_t cycle = 0; cycle < 400; ++cycle) {
    bus.advance_to(cycle * 1'000'000);
    for (std::size_t i = 0; i < joints.size(); ++i) {
      bus.send(joints[i], frame(0x100 + static_cast<uint32_t>(i), static_cast<uint8_t>(cycle)));
    }
    RxFrame rx;
    while (bus.receive(host, rx)) {
      t.times.push_back(rx.time_ns);
      t.ids.push_back(rx.frame.id);
    }
    t.seen_by_j0.resize(joints.size());
    while (bus.receive(joints[0], rx)) t.seen_by_j0[rx.sender].push_back(rx.frame.data[0]);
  }
  t.error_frames = bus.statistics().error_frames;
  t.drops = bus.statistics().drops;
  return t;
}

TEST(SimCanDeterminism, SameSeedSameTraceOtherSeedOtherTrace) {
  const Trace a = run_random_faults(42);
  const Trace b = run_random_faults(42);
  const Trace c = run_random_faults(43);
  EXPECT_EQ(a.times, b.times);
  EXPECT_EQ(a.ids, b.ids);
  EXPECT_EQ(a.error_frames, b.error_frames);
  EXPECT_NE(a.times, c.times);
  // About 30 % of the 2800 frames are dropped for the host (binomial, 5 sigma = 121).
  const double expected = 0.3 * 2800;
  EXPECT_NEAR(static_cast<double>(a.drops), expected, 5 * std::sqrt(2800 * 0.3 * 0.7));
  EXPECT_GT(a.error_frames, 0u);
  // Joint 0 loses nothing (the drop rule names the host): despite the corrupted attempts it
  // has every other joint's frames exactly once and in order, as retransmission promises;
  // at most the last cycle's frames may still be on their way.
  for (std::size_t sender = 1; sender < a.seen_by_j0.size(); ++sender) {
    const std::vector<uint8_t>& tags = a.seen_by_j0[sender];
    ASSERT_GE(tags.size(), 399u) << "sender " << sender;
    for (std::size_t k = 0; k < tags.size(); ++k)
      EXPECT_EQ(tags[k], static_cast<uint8_t>(k)) << "sender " << sender;
  }
}

// --- Rule validation
// -------------------------------------------------------------------------------

TEST(SimCanFaultRules, InvalidRulesAreRejectedWithTheirField) {
  VirtualBus bus;
  const NodeId a = bus.attach("a");
  const auto message_of = [&](const FaultRule& r) -> std::string {
    try {
      bus.add_fault_rule(r);
    } catch (const std::invalid_argument& e) {
      return e.what();
    }
    return "";
  };
  FaultRule p;
  p.probability = 1.5;
  EXPECT_NE(message_of(p).find("probability"), std::string::npos);
  p.probability = std::nan("");
  EXPECT_NE(message_of(p).find("probability"), std::string::npos);
  FaultRule s;
  s.sender = 5;
  EXPECT_NE(message_of(s).find("sender"), std::string::npos);
  FaultRule c;
  c.action = FaultAction::corrupt;
  c.receiver = a;
  EXPECT_NE(message_of(c).find("receiver"), std::string::npos);
  FaultRule d;
  d.action = FaultAction::delay;
  EXPECT_NE(message_of(d).find("delay_ns"), std::string::npos);
  FaultRule w;
  w.id = 0x800;
  w.extended = false;
  EXPECT_NE(message_of(w).find("id 0x800"), std::string::npos);
  // None of them was added: a frame goes through untouched.
  const NodeId b = bus.attach("b");
  ASSERT_EQ(bus.send(a, frame(0x1)), SendStatus::queued);
  bus.advance_to(1'000'000);
  EXPECT_EQ(bus.rx_pending(b), 1u);
  EXPECT_EQ(bus.statistics().error_frames + bus.statistics().drops, 0u);
}

TEST(SimCanFaultRules, RemovedRuleNoLongerFires) {
  VirtualBus bus;
  const NodeId a = bus.attach("a");
  const NodeId b = bus.attach("b");
  FaultRule r;
  r.action = FaultAction::drop;
  const RuleId id = bus.add_fault_rule(r);
  bus.send(a, frame(0x1));
  bus.advance_to(1'000'000);
  bus.remove_fault_rule(id);
  bus.send(a, frame(0x2));
  bus.advance_to(2'000'000);
  const auto rb = drain(bus, b);
  ASSERT_EQ(rb.size(), 1u);
  EXPECT_EQ(rb[0].frame.id, 0x2u);
  EXPECT_EQ(bus.rule_counters(id).fires, 0u);  // unknown now
}

}  // namespace
}  // namespace ltp::sim::can
