// Periodic joint/host traffic on the virtual bus, stepped like the simulator steps it: the
// shared load of the allocation test and the benchmark.
//   FD:      per cycle the host sends a sync (8 B) and ceil(joints / 8) reference frames of
//            64 B with bit-rate switching; every joint sends a 16 B state frame.
//   classic: per cycle the host sends a sync (8 B) and one 8 B reference frame per joint;
//            every joint sends an 8 B state frame.
// Every node drains its receive queue at every step. With joint_filters the joints take only
// the host's frames, as their controllers' acceptance filters would.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "ltp/sim/can/virtual_bus.hpp"

namespace ltp::sim::can::testing {

struct TrafficScenario {
  int joints = 7;
  uint32_t cycle_hz = 1000;
  bool fd = true;
  uint64_t step_ns = 100'000;  // a 10 kHz simulator
  bool joint_filters = false;  // joints accept only the host's frames (identifiers below 0x200)
};

class TrafficRunner {
 public:
  explicit TrafficRunner(TrafficScenario scenario, BusSettings settings = {})
      : scenario_(scenario), bus(settings) {
    host_ = bus.attach("host");
    NodeSettings joint;
    if (scenario.joint_filters) joint.rx_filters = {RxFilter{0x000, 0x600, false}};
    for (int i = 0; i < scenario.joints; ++i)
      joints_.push_back(bus.attach("joint" + std::to_string(i + 1), joint));
    period_ns_ = 1'000'000'000ull / scenario.cycle_hz;
  }

  // Steps from now for duration_ns; returns the frames all nodes received.
  uint64_t run_for(uint64_t duration_ns) {
    uint64_t received = 0;
    const uint64_t end = bus.now_ns() + duration_ns;
    while (t_ns_ < end) {
      bus.advance_to(t_ns_);
      if (t_ns_ >= next_cycle_ns_) {
        send_cycle();
        next_cycle_ns_ += period_ns_;
      }
      RxFrame rx;
      while (bus.receive(host_, rx)) ++received;
      for (NodeId j : joints_) {
        while (bus.receive(j, rx)) ++received;
      }
      t_ns_ += scenario_.step_ns;
    }
    return received;
  }

  uint64_t cycles() const { return cycles_; }

 private:
  static CanFrame frame(uint32_t id, bool fd, uint8_t length, uint8_t seed) {
    CanFrame f;
    f.id = id;
    f.fd = fd;
    f.bit_rate_switch = fd;
    f.length = length;
    for (uint8_t i = 0; i < length; ++i) f.data[i] = static_cast<uint8_t>(seed * 31 + i * 7);
    return f;
  }

  void send_cycle() {
    const uint8_t c = static_cast<uint8_t>(cycles_++);
    bus.send(host_, frame(0x080, scenario_.fd, 8, c));
    if (scenario_.fd) {
      const int ref_frames = (scenario_.joints + 7) / 8;
      for (int r = 0; r < ref_frames; ++r)
        bus.send(host_, frame(0x100u + static_cast<uint32_t>(r), true, 64, c));
    } else {
      for (int j = 0; j < scenario_.joints; ++j)
        bus.send(host_, frame(0x100u + static_cast<uint32_t>(j), false, 8, c));
    }
    for (std::size_t j = 0; j < joints_.size(); ++j) {
      bus.send(joints_[j],
               frame(0x200u + static_cast<uint32_t>(j), scenario_.fd, scenario_.fd ? 16 : 8, c));
    }
  }

  TrafficScenario scenario_;
  uint64_t period_ns_ = 0;
  uint64_t t_ns_ = 0;
  uint64_t next_cycle_ns_ = 0;
  uint64_t cycles_ = 0;
  NodeId host_ = 0;
  std::vector<NodeId> joints_;

 public:
  VirtualBus bus;
};

}  // namespace ltp::sim::can::testing
