// Speed of the virtual bus itself (Google Benchmark): simulated joint/host traffic stepped at
// 10 kHz, and the pieces of one frame. items_per_second = frames carried per second of
// wall-clock time; "sim_s_per_s" = simulated seconds per wall-clock second.
#include <benchmark/benchmark.h>

#include "ltp/protocol/bit_timing.hpp"
#include "traffic_scenario.hpp"

namespace ltp::sim::can {
namespace {

// Args: joints, cycle rate (Hz), FD (1) or classic (0), joints filter to host frames (1) or
// receive everything (0).
void BM_BusTraffic(benchmark::State& state) {
  testing::TrafficScenario scenario;
  scenario.joints = static_cast<int>(state.range(0));
  scenario.cycle_hz = static_cast<uint32_t>(state.range(1));
  scenario.fd = state.range(2) != 0;
  scenario.joint_filters = state.range(3) != 0;
  testing::TrafficRunner runner(scenario);
  runner.run_for(10'000'000);
  const uint64_t frames0 = runner.bus.statistics().frames;
  constexpr uint64_t kChunkNs = 10'000'000;  // 10 ms of bus time per iteration
  for (auto _ : state) {
    benchmark::DoNotOptimize(runner.run_for(kChunkNs));
  }
  const auto frames = static_cast<double>(runner.bus.statistics().frames - frames0);
  state.SetItemsProcessed(static_cast<int64_t>(frames));
  state.counters["sim_s_per_s"] = benchmark::Counter(static_cast<double>(state.iterations()) * 0.01,
                                                     benchmark::Counter::kIsRate);
  state.counters["load"] = runner.bus.statistics().load();
}
BENCHMARK(BM_BusTraffic)
    ->Args({7, 1000, 1, 0})
    ->Args({7, 1000, 1, 1})
    ->Args({14, 500, 1, 0})
    ->Args({14, 500, 1, 1})
    ->Args({7, 250, 0, 0})
    ->Unit(benchmark::kMicrosecond);

// One frame through an otherwise idle two-node bus: send, arbitrate, deliver, receive.
void BM_OneFrame(benchmark::State& state) {
  VirtualBus bus;
  const NodeId a = bus.attach("a");
  const NodeId b = bus.attach("b");
  CanFrame f;
  f.id = 0x123;
  f.fd = state.range(0) != 0;
  f.bit_rate_switch = f.fd;
  f.length = f.fd ? 64 : 8;
  for (uint8_t i = 0; i < f.length; ++i) f.data[i] = static_cast<uint8_t>(i * 13);
  uint64_t t = 0;
  RxFrame rx;
  for (auto _ : state) {
    bus.send(a, f);
    t += 1'000'000;
    bus.advance_to(t);
    benchmark::DoNotOptimize(bus.receive(b, rx));
  }
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations()));
}
BENCHMARK(BM_OneFrame)->Arg(0)->Arg(1);

// The exact bit count (protocol/bit_timing) that send() computes once per frame.
void BM_ExactFrameBits(benchmark::State& state) {
  CanFrame f;
  f.id = 0x123;
  f.fd = state.range(0) != 0;
  f.bit_rate_switch = f.fd;
  f.length = f.fd ? 64 : 8;
  for (uint8_t i = 0; i < f.length; ++i) f.data[i] = static_cast<uint8_t>(i * 13);
  for (auto _ : state) {
    benchmark::DoNotOptimize(protocol::exact_frame_bits(f));
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_ExactFrameBits)->Arg(0)->Arg(1);

}  // namespace
}  // namespace ltp::sim::can

BENCHMARK_MAIN();
