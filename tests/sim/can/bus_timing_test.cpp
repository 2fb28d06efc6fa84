// Timing, arbitration, latency and statistics of the virtual CAN bus (sim/can).
//
// Frame lengths are checked against a bit-level frame builder written here from ISO 11898-1
// (independent of firmware/protocol's bit_timing.cpp), and against the worst-case figures in
// shared/reference/facts.md.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <stdexcept>
#include <vector>

#include "ltp/sim/can/virtual_bus.hpp"

namespace ltp::sim::can {
namespace {

CanFrame classic(uint32_t id, std::vector<uint8_t> data, bool extended = false) {
  CanFrame f;
  f.id = id;
  f.extended = extended;
  f.length = static_cast<uint8_t>(data.size());
  for (std::size_t i = 0; i < data.size(); ++i) f.data[i] = data[i];
  return f;
}

CanFrame fd(uint32_t id, uint8_t length, uint8_t fill, bool brs = true) {
  CanFrame f;
  f.id = id;
  f.fd = true;
  f.bit_rate_switch = brs;
  f.length = length;
  for (uint8_t i = 0; i < length; ++i) f.data[i] = static_cast<uint8_t>(fill + 7 * i);
  return f;
}

// --- An independent bit-level count of a frame (test oracle) --------------------------------

struct Bits {
  std::vector<int> v;
  void put(uint32_t value, int width) {
    for (int i = width - 1; i >= 0; --i) v.push_back(static_cast<int>((value >> i) & 1u));
  }
};

int stuff_count(const std::vector<int>& bits, std::size_t begin, std::size_t end,
                std::size_t* before = nullptr, std::size_t split = 0) {
  // Sender's rule: after five equal bits in a row insert the complement; the inserted bit
  // counts for the next run.
  int count = 0;
  int run = 0;
  int last = -1;
  for (std::size_t i = begin; i < end; ++i) {
    if (bits[i] == last) {
      ++run;
    } else {
      last = bits[i];
      run = 1;
    }
    if (run == 5) {
      ++count;
      if (before != nullptr && i < split) ++*before;
      last = 1 - last;
      run = 1;
    }
  }
  return count;
}

uint32_t crc15(const std::vector<int>& bits) {
  uint32_t crc = 0;
  for (int b : bits) {
    const uint32_t top = ((crc >> 14) ^ static_cast<uint32_t>(b)) & 1u;
    crc = (crc << 1) & 0x7FFF;
    if (top) crc ^= 0x4599;
  }
  return crc;
}

// Classic data frame, standard or extended: total bits including 3-bit intermission.
uint32_t oracle_classic_bits(const CanFrame& f) {
  Bits b;
  b.put(0, 1);  // SOF
  if (f.extended) {
    b.put(f.id >> 18, 11);
    b.put(1, 1);  // SRR
    b.put(1, 1);  // IDE
    b.put(f.id & 0x3FFFF, 18);
    b.put(0, 1);  // RTR
    b.put(0, 1);  // r1
    b.put(0, 1);  // r0
  } else {
    b.put(f.id, 11);
    b.put(0, 1);  // RTR
    b.put(0, 1);  // IDE
    b.put(0, 1);  // r0
  }
  b.put(f.length, 4);
  for (int i = 0; i < f.length; ++i) b.put(f.data[i], 8);
  b.put(crc15(b.v), 15);
  const int stuff = stuff_count(b.v, 0, b.v.size());
  // CRC delimiter, ACK slot, ACK delimiter, EOF 7, intermission 3.
  return static_cast<uint32_t>(b.v.size()) + static_cast<uint32_t>(stuff) + 1 + 1 + 1 + 7 + 3;
}

// FD frame (standard id): bits at the nominal rate and at the data rate when BRS is set.
std::pair<uint32_t, uint32_t> oracle_fd_bits(const CanFrame& f) {
  Bits b;
  b.put(0, 1);
  b.put(f.id, 11);
  b.put(0, 1);  // RRS
  b.put(0, 1);  // IDE
  b.put(1, 1);  // FDF
  b.put(0, 1);  // res
  b.put(f.bit_rate_switch ? 1 : 0, 1);
  const std::size_t arbitration = b.v.size();  // 17: SOF .. BRS
  b.put(0, 1);                                 // ESI
  const int dlc = protocol::fd_dlc_for_length(f.length);
  b.put(static_cast<uint32_t>(dlc), 4);
  for (int i = 0; i < f.length; ++i) b.put(f.data[i], 8);
  std::size_t stuff_before_brs_end = 0;
  // A stuff bit that follows BRS (index arbitration-1) is sent in the data phase.
  const int stuff = stuff_count(b.v, 0, b.v.size(), &stuff_before_brs_end, arbitration - 1);
  const uint32_t crc_bits = f.length <= 16 ? 17 : 21;
  const uint32_t fixed_stuff = f.length <= 16 ? 6 : 7;  // before the stuff count, then every 4 bits
  const uint32_t data_phase =
      static_cast<uint32_t>(b.v.size() - arbitration) + static_cast<uint32_t>(stuff) -
      static_cast<uint32_t>(stuff_before_brs_end) + 4 + crc_bits + fixed_stuff + 1;
  const uint32_t nominal =
      static_cast<uint32_t>(arbitration + stuff_before_brs_end) + 1 + 1 + 7 + 3;
  if (f.bit_rate_switch) return {nominal, data_phase};
  return {nominal + data_phase, 0};
}

// Send one frame on an idle bus and return the time its receiver sees it end.
uint64_t single_frame_eof_ns(BusSettings settings, const CanFrame& frame) {
  VirtualBus bus(settings);
  const NodeId a = bus.attach("a");
  const NodeId b = bus.attach("b");
  bus.advance_to(1000);
  EXPECT_EQ(bus.send(a, frame), SendStatus::queued);
  bus.advance_to(10'000'000);
  RxFrame rx;
  EXPECT_TRUE(bus.receive(b, rx));
  EXPECT_EQ(rx.sender, a);
  EXPECT_FALSE(bus.receive(b, rx));
  return rx.bus_end_ns - 1000;
}

// --- Single-frame timing ---------------------------------------------------------------------

TEST(SimCanTiming, ClassicFrameTakesItsExactBitLength) {
  for (const CanFrame& f :
       {classic(0x123, {0x11, 0x22, 0x33, 0x44, 0x55, 0x66, 0x77, 0x88}),
        classic(0x000, {0, 0, 0, 0, 0, 0, 0, 0}), classic(0x7FF, {0xFF, 0xFF}),
        classic(0x1ABCDE01, {0xDE, 0xAD, 0xBE, 0xEF}, true), classic(0x555, {})}) {
    for (uint32_t rate : {125'000u, 500'000u, 1'000'000u}) {
      BusSettings s;
      s.nominal_bit_s = rate;
      const uint32_t bits = oracle_classic_bits(f);
      const uint64_t bit_ns = 1'000'000'000ull / rate;
      // The receiver has the frame at its last EOF bit: the 3-bit intermission follows.
      EXPECT_EQ(single_frame_eof_ns(s, f), (bits - 3) * bit_ns)
          << "id " << f.id << " rate " << rate;
      VirtualBus bus(s);
      EXPECT_EQ(bus.frame_time_ns(f), bits * bit_ns);
    }
  }
}

TEST(SimCanTiming, AllZeroClassicFrameNeedsStuffBits) {
  // Sanity of the oracle itself: 8 zero bytes give long dominant runs, so stuffing adds bits
  // and the frame is longer than the 111 unstuffed bits of facts.md, yet within the 135-bit
  // worst case.
  const uint32_t bits = oracle_classic_bits(classic(0x000, {0, 0, 0, 0, 0, 0, 0, 0}));
  EXPECT_GT(bits, 111u);
  EXPECT_LE(bits, 135u);
}

TEST(SimCanTiming, FdFrameTakesNominalAndDataPhaseAtTheirRates) {
  for (uint8_t length : {uint8_t{0}, uint8_t{8}, uint8_t{16}, uint8_t{20}, uint8_t{64}}) {
    for (bool brs : {true, false}) {
      for (uint32_t data_rate : {2'000'000u, 5'000'000u, 8'000'000u}) {
        const CanFrame f = fd(0x2A5, length, 0x3C, brs);
        BusSettings s;
        s.nominal_bit_s = 1'000'000;
        s.data_bit_s = data_rate;
        const auto [nominal, data] = oracle_fd_bits(f);
        const uint64_t data_bit_ns = 1'000'000'000ull / data_rate;
        EXPECT_EQ(single_frame_eof_ns(s, f), (nominal - 3) * 1000ull + data * data_bit_ns)
            << "length " << int{length} << " brs " << brs << " data rate " << data_rate;
        VirtualBus bus(s);
        EXPECT_EQ(bus.frame_time_ns(f), nominal * 1000ull + data * data_bit_ns);
      }
    }
  }
}

TEST(SimCanTiming, WorstCaseStuffingMatchesReferenceFigures) {
  // shared/reference/facts.md: classic 11-bit 8 B at 1 Mbit/s 135 bits, 29-bit 160 bits;
  // FD 1/5 Mbit/s 11-bit 8 B 55.8 us, 16 B 71.8 us, 64 B 168.8 us.
  BusSettings s;
  s.stuffing = Stuffing::worst_case;
  VirtualBus bus(s);
  EXPECT_EQ(bus.frame_time_ns(classic(0x100, {1, 2, 3, 4, 5, 6, 7, 8})), 135'000u);
  EXPECT_EQ(bus.frame_time_ns(classic(0x100, {1, 2, 3, 4, 5, 6, 7, 8}, true)), 160'000u);
  EXPECT_EQ(bus.frame_time_ns(fd(0x100, 8, 0)), 55'800u);
  EXPECT_EQ(bus.frame_time_ns(fd(0x100, 16, 0)), 71'800u);
  EXPECT_EQ(bus.frame_time_ns(fd(0x100, 64, 0)), 168'800u);
}

// --- Arbitration --------------------------------------------------------------------------------

TEST(SimCanArbitration, SimultaneousSendersGoInIdentifierOrderBackToBack) {
  VirtualBus bus;
  const NodeId n1 = bus.attach("n1");
  const NodeId n2 = bus.attach("n2");
  const NodeId n3 = bus.attach("n3");
  const NodeId n4 = bus.attach("n4");
  const NodeId host = bus.attach("host");
  std::vector<BusEvent> events;  // frame pointers are only valid inside the callback
  std::vector<uint32_t> ids;
  std::vector<uint64_t> lengths_ns;
  bus.add_observer([&](const BusEvent& e) {
    events.push_back(e);
    ids.push_back(VirtualBus::id_key(*e.frame));
    lengths_ns.push_back(bus.frame_time_ns(*e.frame));
  });
  // Extended 0x04000000 has base identifier 0x100: it loses to the standard 0x100 (its SRR
  // is recessive where the standard frame's RTR is dominant) but beats the standard 0x200.
  ASSERT_EQ(bus.send(n1, classic(0x300, {1})), SendStatus::queued);
  ASSERT_EQ(bus.send(n2, classic(0x04000000, {2}, true)), SendStatus::queued);
  ASSERT_EQ(bus.send(n3, classic(0x200, {3})), SendStatus::queued);
  ASSERT_EQ(bus.send(n4, classic(0x100, {4})), SendStatus::queued);
  ASSERT_EQ(bus.send(n4, classic(0x7F0, {5})), SendStatus::queued);
  ASSERT_EQ(bus.send(n1, classic(0x050, {6})), SendStatus::queued);  // its own queue reorders too
  bus.advance_to(5'000'000);
  const std::vector<uint32_t> expected = {0x050, 0x100, 0x04000000u | 0x80000000u,
                                          0x200, 0x300, 0x7F0};
  EXPECT_EQ(ids, expected);
  ASSERT_EQ(events.size(), expected.size());
  uint64_t t = 0;
  for (std::size_t i = 0; i < events.size(); ++i) {
    EXPECT_EQ(events[i].start_ns, t) << "frame starts when the previous one's intermission ends";
    EXPECT_EQ(events[i].time_ns, t + lengths_ns[i] - 3'000)
        << "end of frame before the intermission";
    t = events[i].start_ns + lengths_ns[i];
  }
  EXPECT_EQ(bus.rx_pending(host), 6u);
  EXPECT_EQ(bus.statistics().arbitration_ties, 0u);
  // The last frame waited for all five before it.
  EXPECT_EQ(bus.statistics().max_queueing_delay_ns, events.back().start_ns);
}

TEST(SimCanArbitration, ArbitrationKeyOrdersStandardBeforeExtendedOfSameBase) {
  EXPECT_LT(VirtualBus::arbitration_key(classic(0x100, {})),
            VirtualBus::arbitration_key(classic(0x04000000, {}, true)));
  EXPECT_LT(VirtualBus::arbitration_key(classic(0x03FFFFFF, {}, true)),
            VirtualBus::arbitration_key(classic(0x100, {})));
  EXPECT_LT(VirtualBus::arbitration_key(classic(0x04000000, {}, true)),
            VirtualBus::arbitration_key(classic(0x04000001, {}, true)));
  EXPECT_LT(VirtualBus::arbitration_key(classic(0x000, {})),
            VirtualBus::arbitration_key(classic(0x001, {})));
}

TEST(SimCanArbitration, FrameQueuedWhileBusIsBusyWaitsAndHighPriorityOvertakes) {
  VirtualBus bus;
  const NodeId a = bus.attach("a");
  const NodeId b = bus.attach("b");
  const NodeId c = bus.attach("c");
  std::vector<uint32_t> ids;
  std::vector<uint64_t> starts;
  bus.add_observer([&](const BusEvent& e) {
    ids.push_back(e.frame->id);
    starts.push_back(e.start_ns);
  });
  ASSERT_EQ(bus.send(a, classic(0x400, {1, 2, 3, 4, 5, 6, 7, 8})), SendStatus::queued);
  bus.advance_to(10'000);  // a's frame is on the bus now
  ASSERT_EQ(bus.send(b, classic(0x500, {1})), SendStatus::queued);
  bus.advance_to(20'000);
  ASSERT_EQ(bus.send(c, classic(0x010, {1})), SendStatus::queued);  // later but higher priority
  bus.advance_to(1'000'000);
  ASSERT_EQ(ids, (std::vector<uint32_t>{0x400, 0x010, 0x500}));
  const uint64_t first_len = bus.frame_time_ns(classic(0x400, {1, 2, 3, 4, 5, 6, 7, 8}));
  EXPECT_EQ(starts[1], first_len);
  EXPECT_EQ(bus.node_statistics(c).max_queueing_delay_ns, first_len - 20'000);
  EXPECT_EQ(bus.node_statistics(b).max_queueing_delay_ns, starts[2] - 10'000);
}

TEST(SimCanArbitration, FifoNodeOffersItsOldestFramePriorityNodeItsHighest) {
  const auto order = [](TxOrder mode) {
    VirtualBus bus;
    NodeSettings ns;
    ns.tx_order = mode;
    ns.tx_queue_capacity = 3;  // board/stm32g474's Tx FIFO depth
    const NodeId joint = bus.attach("joint", ns);
    const NodeId other = bus.attach("other");
    std::vector<uint32_t> ids;
    bus.add_observer([&](const BusEvent& e) { ids.push_back(e.frame->id); });
    EXPECT_EQ(bus.send(joint, classic(0x300, {1})), SendStatus::queued);
    EXPECT_EQ(bus.send(joint, classic(0x100, {2})), SendStatus::queued);
    EXPECT_EQ(bus.send_at(joint, classic(0x050, {3}), 1), SendStatus::queued);
    EXPECT_EQ(bus.send(joint, classic(0x040, {4})), SendStatus::queue_full);
    EXPECT_EQ(bus.send(other, classic(0x200, {5})), SendStatus::queued);
    bus.advance_to(2'000'000);
    return ids;
  };
  // Priority mode: 0x100 first; then 0x050 (due at 1 ns, while 0x100 is on the bus) beats 0x200.
  EXPECT_EQ(order(TxOrder::priority), (std::vector<uint32_t>{0x100, 0x050, 0x200, 0x300}));
  // FIFO: the joint offers 0x300 first, loses to 0x200, and its 0x100 and 0x050 wait behind it.
  EXPECT_EQ(order(TxOrder::fifo), (std::vector<uint32_t>{0x200, 0x300, 0x100, 0x050}));
}

TEST(SimCanArbitration, HigherPriorityFrameQueuedDuringOwnTransmissionDoesNotReplaceIt) {
  // The frame on the bus is the one delivered and removed from the queue, even though a frame
  // queued meanwhile by the same node now heads its queue (also with a retransmission).
  for (bool corrupt_first : {false, true}) {
    VirtualBus bus;
    const NodeId a = bus.attach("a");
    const NodeId b = bus.attach("b");
    if (corrupt_first) {
      FaultRule r;
      r.action = FaultAction::corrupt;
      r.nth = 1;
      bus.add_fault_rule(r);
    }
    const CanFrame low = classic(0x300, {0xAA, 0xBB, 0xCC});
    ASSERT_EQ(bus.send(a, low), SendStatus::queued);
    bus.advance_to(10'000);  // 0x300 is on the bus
    ASSERT_EQ(bus.send(a, classic(0x100, {0x11})), SendStatus::queued);
    bus.advance_to(2'000'000);
    std::vector<RxFrame> got;
    RxFrame rx;
    while (bus.receive(b, rx)) got.push_back(rx);
    ASSERT_EQ(got.size(), 2u);
    if (corrupt_first) {
      // The error frame ends the 0x300 attempt; the higher-priority 0x100 then wins.
      EXPECT_EQ(got[0].frame.id, 0x100u);
      EXPECT_EQ(got[1].frame.id, 0x300u);
    } else {
      EXPECT_EQ(got[0].frame.id, 0x300u);
      EXPECT_EQ(got[0].frame.data[2], 0xCC);
      EXPECT_EQ(got[0].bus_end_ns, bus.frame_time_ns(low) - 3'000);
      EXPECT_EQ(got[1].frame.id, 0x100u);
      EXPECT_EQ(got[1].frame.length, 1);
    }
    EXPECT_EQ(bus.tx_pending(a), 0u);
  }
}

TEST(SimCanArbitration, SameIdentifierFromTwoNodesIsCountedAsTie) {
  VirtualBus bus;
  const NodeId a = bus.attach("a");
  const NodeId b = bus.attach("b");
  ASSERT_EQ(bus.send(b, classic(0x123, {2})), SendStatus::queued);
  ASSERT_EQ(bus.send(a, classic(0x123, {1})), SendStatus::queued);
  bus.advance_to(1'000'000);
  EXPECT_EQ(bus.statistics().arbitration_ties, 1u);
  RxFrame rx;
  ASSERT_TRUE(bus.receive(b, rx));
  EXPECT_EQ(rx.sender, a);  // the model lets the lower node id win
}

TEST(SimCanArbitration, SendAtQueuesFromItsOwnTime) {
  VirtualBus bus;
  const NodeId a = bus.attach("a");
  const NodeId b = bus.attach("b");
  const NodeId c = bus.attach("c");
  const NodeId host = bus.attach("host");
  std::vector<uint32_t> ids;
  std::vector<uint64_t> starts;
  bus.add_observer([&](const BusEvent& e) {
    ids.push_back(e.frame->id);
    starts.push_back(e.start_ns);
  });
  ASSERT_EQ(bus.send_at(a, classic(0x300, {1}), 30'000), SendStatus::queued);
  ASSERT_EQ(bus.send_at(b, classic(0x100, {2}), 30'000), SendStatus::queued);
  ASSERT_EQ(bus.send_at(c, classic(0x050, {3}), 500'000), SendStatus::queued);
  ASSERT_EQ(bus.send(c, classic(0x700, {4})), SendStatus::queued);  // now: on the bus from 0
  EXPECT_EQ(bus.tx_pending(c), 2u);
  EXPECT_EQ(bus.send_at(a, classic(0x1, {}), 0), SendStatus::queued);
  bus.advance_to(10);
  EXPECT_EQ(bus.send_at(a, classic(0x2, {}), 9), SendStatus::in_the_past);
  bus.advance_to(2'000'000);
  // 0x001 (a) and 0x700 (c) are due at 0: 0x001 wins. It ends after 30 us, so the two due at
  // 30 us compete with 0x700 when it ends and, being lower, go first; 0x050 starts at its own
  // time on an idle bus.
  ASSERT_EQ(ids, (std::vector<uint32_t>{0x001, 0x100, 0x300, 0x700, 0x050}));
  EXPECT_EQ(starts[0], 0u);
  EXPECT_EQ(starts[4], 500'000u);
  EXPECT_EQ(bus.rx_pending(host), 5u);
  EXPECT_GT(starts[1], 30'000u);
  EXPECT_EQ(bus.node_statistics(b).max_queueing_delay_ns, starts[1] - 30'000);
}

TEST(SimCanArbitration, SendAtGivesTheSameTraceAsStepwiseSend) {
  // Frames produced at 250 us ticks: queued ahead with send_at on a coarse 1 ms step, or sent
  // at each tick with advance_to + send: identical bus traces.
  struct Item {
    uint64_t t;
    int node;
    uint32_t id;
  };
  std::vector<Item> items;
  for (uint64_t tick = 0; tick < 40; ++tick) {
    for (int n = 0; n < 4; ++n) {
      if ((tick + static_cast<uint64_t>(n)) % 3 != 0)
        items.push_back({tick * 250'000 + static_cast<uint64_t>(n) * 7'000, n,
                         0x200u + static_cast<uint32_t>(n * 16) + static_cast<uint32_t>(tick % 5)});
    }
  }
  const auto trace = [&](bool ahead) {
    VirtualBus bus;
    for (int n = 0; n < 4; ++n) bus.attach("n" + std::to_string(n));
    const NodeId host = bus.attach("host");
    std::size_t next = 0;
    std::vector<uint64_t> out;
    RxFrame rx;
    for (uint64_t step = 0; step <= 12; ++step) {
      const uint64_t step_end = step * 1'000'000;
      while (next < items.size() && items[next].t < step_end + 1'000'000) {
        const Item& it = items[next];
        if (ahead) {
          if (it.t < step_end) break;
          EXPECT_EQ(
              bus.send_at(static_cast<NodeId>(it.node), classic(it.id, {uint8_t(next)}), it.t),
              SendStatus::queued);
        } else {
          bus.advance_to(it.t);
          EXPECT_EQ(bus.send(static_cast<NodeId>(it.node), classic(it.id, {uint8_t(next)})),
                    SendStatus::queued);
        }
        ++next;
      }
      bus.advance_to(step_end + 1'000'000);
      while (bus.receive(host, rx)) {
        out.push_back(rx.time_ns);
        out.push_back(rx.frame.id);
      }
    }
    return out;
  };
  const auto stepwise = trace(false);
  EXPECT_EQ(stepwise.size(), 2 * items.size());
  EXPECT_EQ(trace(true), stepwise);
}

// --- Latency and delivery ----------------------------------------------------------------------

TEST(SimCanDelivery, EachReceiverGetsTheFrameAfterItsLatencyAndNotBefore) {
  BusSettings s;
  s.rx_latency_ns = 2'000;
  VirtualBus bus(s);
  const NodeId joint = bus.attach("joint");
  const NodeId fast = bus.attach("fast");
  NodeSettings host_settings;
  host_settings.rx_latency_ns = 150'000;  // a Linux host's receive path
  const NodeId host = bus.attach("host", host_settings);
  const CanFrame f = fd(0x080, 16, 0x10);
  ASSERT_EQ(bus.send(joint, f), SendStatus::queued);
  const uint64_t eof = bus.frame_time_ns(f) - 3'000;
  bus.advance_to(eof + 2'000 - 1);
  EXPECT_EQ(bus.rx_pending(fast), 0u);
  bus.advance_to(eof + 2'000);
  EXPECT_EQ(bus.rx_pending(fast), 1u);
  EXPECT_EQ(bus.rx_pending(host), 0u);
  EXPECT_EQ(bus.rx_pending(joint), 0u) << "a sender does not receive its own frame";
  bus.advance_to(eof + 150'000 - 1);
  EXPECT_EQ(bus.rx_pending(host), 0u);
  bus.advance_to(eof + 150'000);
  RxFrame rx;
  ASSERT_TRUE(bus.receive(host, rx));
  EXPECT_EQ(rx.time_ns, eof + 150'000);
  EXPECT_EQ(rx.bus_end_ns, eof);
  EXPECT_EQ(rx.frame.length, 16);
  EXPECT_EQ(rx.frame.data[3], f.data[3]);
  EXPECT_EQ(bus.next_event_ns(), kNever);
}

TEST(SimCanDelivery, NextEventTellsWhenSomethingHappens) {
  VirtualBus bus;
  const NodeId a = bus.attach("a");
  bus.attach("b");
  EXPECT_EQ(bus.next_event_ns(), kNever);
  bus.advance_to(500);
  const CanFrame f = classic(0x10, {1, 2});
  ASSERT_EQ(bus.send(a, f), SendStatus::queued);
  EXPECT_EQ(bus.next_event_ns(), 500u);  // the start of its transmission
  bus.advance_to(501);
  EXPECT_EQ(bus.next_event_ns(), 500 + bus.frame_time_ns(f) - 3'000);  // its end of frame
}

TEST(SimCanDelivery, FullReceiveQueueCountsOverflowsAndKeepsOldest) {
  VirtualBus bus;
  const NodeId a = bus.attach("a");
  NodeSettings small;
  small.rx_queue_capacity = 3;
  const NodeId b = bus.attach("b", small);
  for (uint8_t i = 0; i < 5; ++i)
    ASSERT_EQ(bus.send(a, classic(0x100u + i, {i})), SendStatus::queued);
  bus.advance_to(2'000'000);
  EXPECT_EQ(bus.rx_pending(b), 3u);
  EXPECT_EQ(bus.node_statistics(b).rx_overflows, 2u);
  RxFrame rx;
  ASSERT_TRUE(bus.receive(b, rx));
  EXPECT_EQ(rx.frame.id, 0x100u);
}

TEST(SimCanDelivery, AcceptanceFiltersAndOwnFrames) {
  VirtualBus bus;
  NodeSettings host_settings;
  host_settings.receive_own_frames = true;
  const NodeId host = bus.attach("host", host_settings);
  NodeSettings joint_settings;
  // Host frames only (0x000-0x0FF), standard format; and one extended identifier.
  joint_settings.rx_filters = {RxFilter{0x000, 0x700, false},
                               RxFilter{0x18DA0001, protocol::kMaxExtendedId, true}};
  const NodeId j1 = bus.attach("j1", joint_settings);
  const NodeId j2 = bus.attach("j2", joint_settings);
  ASSERT_EQ(bus.send(host, classic(0x080, {1})), SendStatus::queued);
  ASSERT_EQ(bus.send(j1, classic(0x201, {2})), SendStatus::queued);
  ASSERT_EQ(bus.send(host, classic(0x18DA0001, {3}, true)), SendStatus::queued);
  ASSERT_EQ(bus.send(host, classic(0x18DA0002, {4}, true)), SendStatus::queued);
  ASSERT_EQ(bus.send(host, classic(0x080, {5}, true)),
            SendStatus::queued);  // extended 0x80: filtered out
  bus.advance_to(2'000'000);
  std::vector<uint32_t> j2_ids;
  RxFrame rx;
  while (bus.receive(j2, rx)) j2_ids.push_back(VirtualBus::id_key(rx.frame));
  EXPECT_EQ(j2_ids, (std::vector<uint32_t>{0x080, 0x18DA0001u | 0x80000000u}));
  EXPECT_EQ(bus.rx_pending(j1), 2u);  // the same two; its own 0x201 is not echoed
  std::vector<NodeId> host_senders;
  while (bus.receive(host, rx)) host_senders.push_back(rx.sender);
  // All five frames: four of its own (confirmation) and j1's.
  EXPECT_EQ(host_senders.size(), 5u);
  EXPECT_EQ(std::count(host_senders.begin(), host_senders.end(), host), 4);
  bus.set_rx_filters(j2, {});
  ASSERT_EQ(bus.send(j1, classic(0x202, {6})), SendStatus::queued);
  bus.advance_to(3'000'000);
  EXPECT_EQ(bus.rx_pending(j2), 1u);
}

TEST(SimCanDelivery, FullTransmitQueueRejectsWithoutChange) {
  VirtualBus bus;
  NodeSettings small;
  small.tx_queue_capacity = 2;
  const NodeId a = bus.attach("a", small);
  bus.attach("b");
  EXPECT_EQ(bus.send(a, classic(0x1, {})), SendStatus::queued);
  EXPECT_EQ(bus.send(a, classic(0x2, {})), SendStatus::queued);
  EXPECT_EQ(bus.send(a, classic(0x3, {})), SendStatus::queue_full);
  EXPECT_EQ(bus.tx_pending(a), 2u);
  EXPECT_EQ(bus.node_statistics(a).send_rejected, 1u);
}

// --- Statistics ----------------------------------------------------------------------------------

TEST(SimCanStatistics, LoadOfPeriodicTrafficIsFrameTimeOverPeriod) {
  VirtualBus bus;
  std::vector<NodeId> joints;
  for (int i = 0; i < 7; ++i) joints.push_back(bus.attach("joint" + std::to_string(i)));
  const NodeId host = bus.attach("host");
  uint64_t cycle_bus_ns = 0;
  for (int i = 0; i < 7; ++i)
    cycle_bus_ns += bus.frame_time_ns(fd(0x100u + static_cast<uint32_t>(i), 16, 0x21));
  cycle_bus_ns += bus.frame_time_ns(fd(0x010, 64, 0x05));
  const uint64_t period = 1'000'000;  // 1 kHz
  for (uint64_t cycle = 0; cycle < 100; ++cycle) {
    bus.advance_to(cycle * period);
    ASSERT_EQ(bus.send(host, fd(0x010, 64, 0x05)), SendStatus::queued);
    for (int i = 0; i < 7; ++i)
      ASSERT_EQ(bus.send(joints[static_cast<std::size_t>(i)],
                         fd(0x100u + static_cast<uint32_t>(i), 16, 0x21)),
                SendStatus::queued);
  }
  bus.advance_to(100 * period);
  const BusStatistics& st = bus.statistics();
  EXPECT_EQ(st.frames, 800u);
  EXPECT_EQ(st.busy_ns, 100 * cycle_bus_ns);
  EXPECT_DOUBLE_EQ(st.load(), static_cast<double>(cycle_bus_ns) / static_cast<double>(period));
  EXPECT_EQ(bus.id_statistics().at(0x010).frames, 100u);
  EXPECT_EQ(bus.id_statistics().at(0x106).frames, 100u);
  // The lowest-priority joint frame waits for the host frame and six joint frames every cycle.
  EXPECT_EQ(bus.id_statistics().at(0x106).max_queueing_delay_ns,
            cycle_bus_ns - bus.frame_time_ns(fd(0x106, 16, 0x21)));
  bus.reset_statistics();
  EXPECT_EQ(bus.statistics().frames, 0u);
  EXPECT_EQ(bus.statistics().window_start_ns, 100 * period);
}

// --- Bad input -----------------------------------------------------------------------------------

TEST(SimCanBadInput, MalformedFramesAndUnknownNodesAreRejected) {
  BusSettings s;
  s.fd = false;
  VirtualBus bus(s);
  const NodeId a = bus.attach("a");
  CanFrame too_long = classic(0x1, {});
  too_long.length = 9;
  EXPECT_EQ(bus.send(a, too_long), SendStatus::malformed_frame);
  CanFrame wide = classic(0x800, {});
  EXPECT_EQ(bus.send(a, wide), SendStatus::malformed_frame);
  EXPECT_EQ(bus.send(a, fd(0x1, 8, 0)), SendStatus::malformed_frame) << "FD frame on a classic bus";
  EXPECT_EQ(bus.send(7, classic(0x1, {})), SendStatus::unknown_node);
  EXPECT_EQ(bus.tx_pending(a), 0u);
  EXPECT_EQ(bus.node_statistics(a).send_rejected, 3u);
  EXPECT_EQ(bus.next_event_ns(), kNever);
}

TEST(SimCanBadInput, SettingsAndTimeErrorsThrowAndChangeNothing) {
  BusSettings zero;
  zero.nominal_bit_s = 0;
  EXPECT_THROW(VirtualBus{zero}, std::invalid_argument);
  BusSettings slow_data;
  slow_data.data_bit_s = 500'000;
  try {
    VirtualBus bus(slow_data);
    FAIL() << "expected an error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("data_bit_s"), std::string::npos) << e.what();
  }
  VirtualBus bus;
  bus.attach("a");
  EXPECT_THROW(bus.attach("a"), std::invalid_argument);
  EXPECT_THROW(bus.attach(""), std::invalid_argument);
  NodeSettings no_queue;
  no_queue.tx_queue_capacity = 0;
  EXPECT_THROW(bus.attach("b", no_queue), std::invalid_argument);
  EXPECT_EQ(bus.node_count(), 1u);
  bus.advance_to(1000);
  EXPECT_THROW(bus.advance_to(999), std::invalid_argument);
  EXPECT_EQ(bus.now_ns(), 1000u);
  EXPECT_THROW(bus.node_name(3), std::out_of_range);
  RxFrame rx;
  EXPECT_THROW(bus.receive(3, rx), std::out_of_range);
}

TEST(SimCanBadInput, FullCapacityOfNodes) {
  VirtualBus bus;
  for (std::size_t i = 0; i < kMaxNodes; ++i) bus.attach("n" + std::to_string(i));
  EXPECT_THROW(bus.attach("one-too-many"), std::invalid_argument);
}

}  // namespace
}  // namespace ltp::sim::can
