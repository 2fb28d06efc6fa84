// Random sequences of every bus operation (send, send_at, advance, receive, fault rules,
// bus-off, recovery, filters, statistics resets) against invariants that hold whatever
// happens; run under ASan + UBSan in the sanitizer tree as well.
#include <gtest/gtest.h>

#include <cstdint>
#include <numeric>
#include <set>
#include <vector>

#include "ltp/sim/can/virtual_bus.hpp"

namespace ltp::sim::can {
namespace {

// FNV-1a over a frame's fields: what a receiver got must be something its sender sent.
uint64_t frame_digest(const CanFrame& f) {
  uint64_t h = 1469598103934665603ull;
  const auto mix = [&](uint64_t v) {
    h ^= v;
    h *= 1099511628211ull;
  };
  mix(f.id);
  mix(f.extended);
  mix(f.fd);
  mix(f.bit_rate_switch);
  mix(f.length);
  for (uint8_t i = 0; i < f.length; ++i) mix(f.data[i]);
  return h;
}

struct Rng {
  uint64_t s;
  uint64_t next() {
    s ^= s << 13;
    s ^= s >> 7;
    s ^= s << 17;
    return s;
  }
  uint64_t below(uint64_t n) { return next() % n; }
};

CanFrame random_frame(Rng& r, bool fd_bus) {
  CanFrame f;
  f.extended = r.below(4) == 0;
  f.id = static_cast<uint32_t>(r.below(f.extended ? 0x20000000u : 0x800u));
  f.fd = fd_bus && r.below(2) == 0;
  f.bit_rate_switch = f.fd && r.below(3) != 0;
  static constexpr uint8_t kFdLengths[] = {0, 1, 5, 8, 12, 16, 20, 24, 32, 48, 64};
  f.length = f.fd ? kFdLengths[r.below(sizeof kFdLengths)] : static_cast<uint8_t>(r.below(9));
  for (uint8_t i = 0; i < f.length; ++i) f.data[i] = static_cast<uint8_t>(r.next());
  if (r.below(50) == 0) f.length = 13;  // malformed now and then
  return f;
}

void run_random(uint64_t seed, bool fd_bus) {
  Rng r{seed * 0x9E3779B97F4A7C15ull + 1};
  BusSettings s;
  s.fd = fd_bus;
  s.nominal_bit_s = r.below(2) ? 1'000'000 : 500'000;
  s.data_bit_s = 4'000'000;
  s.rx_latency_ns = r.below(20'000);
  s.auto_bus_off_recovery = r.below(4) != 0;
  s.seed = seed;
  VirtualBus bus(s);
  const std::size_t node_count = 2 + r.below(9);
  std::vector<std::size_t> capacity;
  for (std::size_t i = 0; i < node_count; ++i) {
    NodeSettings ns;
    ns.tx_queue_capacity = 1 + r.below(16);
    ns.rx_queue_capacity = 1 + r.below(64);
    ns.receive_own_frames = r.below(5) == 0;
    if (r.below(4) == 0)
      ns.rx_filters = {RxFilter{static_cast<uint32_t>(r.below(0x800)), 0x700, false}};
    capacity.push_back(*ns.tx_queue_capacity);
    bus.attach("n" + std::to_string(i), ns);
  }
  std::vector<uint64_t> last_rx_time(node_count, 0);
  std::vector<std::multiset<uint64_t>> queued(node_count);  // queued frames per sender, by digest
  // A frame is counted whole when it completes, so the busy time of a window may exceed the
  // window by at most one longest frame (one that began before a statistics reset).
  BusSettings worst_settings = s;
  worst_settings.stuffing = Stuffing::worst_case;
  const VirtualBus worst(worst_settings);
  CanFrame longest;
  longest.extended = true;
  longest.fd = fd_bus;
  longest.length = fd_bus ? 64 : 8;
  const uint64_t slack_ns = worst.frame_time_ns(longest) + kErrorFrameBits * 2'000;
  for (int op = 0; op < 4000; ++op) {
    const NodeId n = static_cast<NodeId>(r.below(node_count));
    switch (r.below(12)) {
      case 0:
      case 1:
      case 2: {
        const CanFrame f = random_frame(r, fd_bus);
        const SendStatus st = bus.send(n, f);
        if (!protocol::is_well_formed(f)) {
          EXPECT_EQ(st, SendStatus::malformed_frame);
        }
        if (st == SendStatus::queued) queued[n].insert(frame_digest(f));
        break;
      }
      case 3: {
        const CanFrame f = random_frame(r, fd_bus);
        if (bus.send_at(n, f, bus.now_ns() + r.below(500'000)) == SendStatus::queued)
          queued[n].insert(frame_digest(f));
        break;
      }
      case 4:
      case 5:
        bus.advance_to(bus.now_ns() + r.below(300'000));
        break;
      case 6: {
        RxFrame rx;
        while (bus.receive(n, rx)) {
          EXPECT_GE(rx.time_ns, last_rx_time[n]);
          EXPECT_LE(rx.time_ns, bus.now_ns());
          EXPECT_LE(rx.bus_end_ns, rx.time_ns);
          EXPECT_TRUE(protocol::is_well_formed(rx.frame));
          ASSERT_LT(rx.sender, node_count);
          EXPECT_GT(queued[rx.sender].count(frame_digest(rx.frame)), 0u)
              << "a frame its sender never queued";
          last_rx_time[n] = rx.time_ns;
        }
        break;
      }
      case 7: {
        FaultRule rule;
        rule.action = static_cast<FaultAction>(r.below(3));
        rule.probability = static_cast<double>(r.below(101)) / 100.0;
        if (rule.action == FaultAction::delay) rule.delay_ns = 1 + r.below(200'000);
        if (r.below(2)) rule.sender = static_cast<NodeId>(r.below(node_count));
        if (rule.action != FaultAction::corrupt && r.below(3) == 0)
          rule.receiver = static_cast<NodeId>(r.below(node_count));
        if (r.below(3) == 0) rule.nth = 1 + r.below(5);
        rule.max_fires = 1 + r.below(40);
        bus.add_fault_rule(rule);
        break;
      }
      case 8:
        if (r.below(8) == 0) bus.force_bus_off(n);
        break;
      case 9:
        if (r.below(2) == 0) bus.recover(n);
        if (r.below(10) == 0) bus.clear_fault_rules();
        break;
      case 10:
        if (r.below(20) == 0) bus.reset_statistics();
        break;
      default:
        // Everything due before now has been done.
        EXPECT_GE(bus.next_event_ns(), bus.now_ns());
        break;
    }
    // Invariants after every operation.
    const BusStatistics& st = bus.statistics();
    ASSERT_LE(st.busy_ns, st.window_end_ns - st.window_start_ns + slack_ns)
        << "seed " << seed << " op " << op;
    uint64_t sent = 0;
    for (NodeId i = 0; i < node_count; ++i) {
      ASSERT_LE(bus.tx_pending(i), capacity[i]);
      sent += bus.node_statistics(i).frames_sent;
      if (bus.error_state(i) == ErrorState::bus_off) {
        ASSERT_EQ(bus.tx_pending(i), 0u);
      }
      ASSERT_LE(bus.transmit_error_count(i), 255u + 8u);
    }
    ASSERT_EQ(sent, st.frames);
  }
  // Everything queued drains once faults stop and nodes are back.
  bus.clear_fault_rules();
  for (NodeId i = 0; i < node_count; ++i) bus.recover(i);
  bus.advance_to(bus.now_ns() + 1'000'000'000);
  for (NodeId i = 0; i < node_count; ++i) EXPECT_EQ(bus.tx_pending(i), 0u) << "seed " << seed;
}

TEST(SimCanRandomOps, InvariantsHoldFd) {
  for (uint64_t seed = 1; seed <= 12; ++seed) run_random(seed, true);
}

TEST(SimCanRandomOps, InvariantsHoldClassic) {
  for (uint64_t seed = 100; seed <= 108; ++seed) run_random(seed, false);
}

}  // namespace
}  // namespace ltp::sim::can
