// The protocol's own periodic frames (Sync, references, joint states from the encoder in
// firmware/protocol) carried by the virtual bus for the three configurations of the bus
// budget floors. With worst-case stuffing the bus's measured busy time per cycle equals
// `compute_bus_budget` (two independent sums of the same frames: one by the budget, one by
// timing every transmission on the bus); with exact stuffing it is lower, and every frame of a
// cycle is through before the next cycle starts.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <vector>

#include "ltp/protocol/bus_budget.hpp"
#include "ltp/protocol/messages.hpp"
#include "ltp/sim/can/virtual_bus.hpp"

namespace ltp::sim::can {
namespace {

using protocol::Profile;

struct Result {
  uint64_t busy_per_cycle_ns = 0;
  uint64_t max_queueing_ns = 0;
  uint64_t frames = 0;
  double load = 0.0;
  uint64_t host_received = 0;
};

Result run_cycles(const protocol::BusConfig& config, Stuffing stuffing, int cycles) {
  BusSettings s;
  s.nominal_bit_s = config.rates.nominal_bit_s;
  s.data_bit_s = config.rates.data_bit_s;
  s.fd = config.profile == Profile::fd;
  s.stuffing = stuffing;
  VirtualBus bus(s);
  const NodeId host = bus.attach("host");
  std::vector<NodeId> joints;
  for (uint8_t j = 1; j <= config.joint_count; ++j)
    joints.push_back(bus.attach("joint" + std::to_string(j)));
  const uint64_t period_ns = 1'000'000'000ull / config.cycle_rate_hz;
  Result r;
  for (int c = 0; c < cycles; ++c) {
    bus.advance_to(static_cast<uint64_t>(c) * period_ns);
    RxFrame rx;
    while (bus.receive(host, rx)) ++r.host_received;
    const uint8_t seq = static_cast<uint8_t>(c);
    EXPECT_EQ(bus.send(host, protocol::encode(config.profile, protocol::Sync{seq})),
              SendStatus::queued);
    protocol::JointReference refs[protocol::kMaxJoints];
    for (uint8_t j = 0; j < config.joint_count; ++j) {
      const double phase = 0.01 * c + 0.7 * j;
      refs[j].q_ref_rad = fx::Q16::from_double_saturating(std::sin(phase));
      refs[j].qd_ref_rad_s = fx::Q16::from_double_saturating(0.3 * std::cos(phase));
      refs[j].gravity_torque_nm = fx::Q16::from_double_saturating(12.0 * std::cos(phase));
      refs[j].model_torque_nm = fx::Q16::from_double_saturating(1.5 * std::sin(2 * phase));
      refs[j].inertia_kgm2 = fx::Q<26>::from_double_saturating(0.4 + 0.01 * j);
      refs[j].coupled_momentum_nms = fx::Q24::from_double_saturating(0.05 * std::sin(phase));
    }
    protocol::CanFrame frames[protocol::kClassicReferenceChunks];
    const uint8_t n =
        protocol::encode_references(config.profile, seq, refs, config.joint_count, frames);
    EXPECT_GT(n, 0);
    for (uint8_t i = 0; i < n; ++i) EXPECT_EQ(bus.send(host, frames[i]), SendStatus::queued);
    for (uint8_t j = 0; j < config.joint_count; ++j) {
      protocol::JointState st;
      st.joint = static_cast<uint8_t>(j + 1);
      st.q_rad = refs[j].q_ref_rad;
      st.qd_rad_s = refs[j].qd_ref_rad_s;
      st.motor_torque_nm = refs[j].gravity_torque_nm;
      st.tau_ext_nm = fx::Q16::from_double_saturating(0.1 * j);
      st.sequence_echo = static_cast<uint8_t>(seq & 3);
      st.joint_counter = static_cast<uint8_t>(c & 3);
      EXPECT_EQ(bus.send(joints[j], protocol::encode(config.profile, st)), SendStatus::queued);
    }
  }
  bus.advance_to(static_cast<uint64_t>(cycles) * period_ns);
  RxFrame rx;
  while (bus.receive(host, rx)) ++r.host_received;
  const BusStatistics& st = bus.statistics();
  r.busy_per_cycle_ns = st.busy_ns / static_cast<uint64_t>(cycles);
  EXPECT_EQ(st.busy_ns % static_cast<uint64_t>(cycles), 0u)
      << "worst case: every cycle takes the same time";
  r.max_queueing_ns = st.max_queueing_delay_ns;
  r.frames = st.frames;
  r.load = st.load();
  EXPECT_EQ(r.host_received, bus.node_statistics(host).frames_received);
  return r;
}

void check(const protocol::BusConfig& config, double floor) {
  protocol::BusBudget budget;
  ASSERT_EQ(protocol::compute_bus_budget(config, budget), protocol::BudgetError::none);
  constexpr int kCycles = 50;
  const Result worst = run_cycles(config, Stuffing::worst_case, kCycles);
  EXPECT_EQ(worst.busy_per_cycle_ns, budget.cycle_bus_time_ns);
  EXPECT_EQ(worst.frames,
            static_cast<uint64_t>(budget.frames_per_second / config.cycle_rate_hz) * kCycles);
  EXPECT_LT(worst.max_queueing_ns, budget.cycle_period_ns)
      << "a cycle's frames all go before the next cycle";
  EXPECT_LE(worst.load, floor);
  const Result exact = run_cycles(config, Stuffing::exact, kCycles);
  EXPECT_LT(exact.load, worst.load);
  EXPECT_GT(exact.load, 0.8 * worst.load);
  EXPECT_EQ(exact.host_received, static_cast<uint64_t>(config.joint_count) * kCycles);
  std::printf(
      "joints %u rate %u Hz %s: budget %.2f %%, bus worst case %.2f %%, exact stuffing %.2f %%, "
      "max queueing %.1f us\n",
      unsigned{config.joint_count}, config.cycle_rate_hz,
      config.profile == Profile::fd ? "FD" : "classic", budget.load_centipercent / 100.0,
      100.0 * worst.load, 100.0 * exact.load, exact.max_queueing_ns / 1000.0);
}

TEST(SimCanProtocolTraffic, SevenJointsAt1kHzFd) {
  protocol::BusConfig c;
  c.joint_count = 7;
  c.cycle_rate_hz = 1000;
  c.profile = Profile::fd;
  check(c, 0.70);
}

TEST(SimCanProtocolTraffic, FourteenJointsAt500HzFd) {
  protocol::BusConfig c;
  c.joint_count = 14;
  c.cycle_rate_hz = 500;
  c.profile = Profile::fd;
  check(c, 0.70);
}

TEST(SimCanProtocolTraffic, SevenJointsAt250HzClassic) {
  protocol::BusConfig c;
  c.joint_count = 7;
  c.cycle_rate_hz = 250;
  c.profile = Profile::classic;
  c.rates.data_bit_s = c.rates.nominal_bit_s;
  check(c, 0.60);
}

}  // namespace
}  // namespace ltp::sim::can
