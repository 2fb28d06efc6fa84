// The virtual bus allocates nothing per frame once warmed up: every operator new of this
// program is counted while a measured window runs (frames sent, arbitrated, delivered,
// received, with fault rules firing).
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>

#include "traffic_scenario.hpp"

namespace {
std::atomic<bool> g_counting{false};
std::atomic<uint64_t> g_allocations{0};
}  // namespace

void* operator new(std::size_t size) {
  if (g_counting.load(std::memory_order_relaxed))
    g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t size) {
  return ::operator new(size);
}
void operator delete(void* p) noexcept {
  std::free(p);
}
void operator delete[](void* p) noexcept {
  std::free(p);
}
void operator delete(void* p, std::size_t) noexcept {
  std::free(p);
}
void operator delete[](void* p, std::size_t) noexcept {
  std::free(p);
}

namespace ltp::sim::can {
namespace {

uint64_t allocations_in_steady_state(testing::TrafficScenario scenario, bool with_faults,
                                     uint64_t& frames_out) {
  testing::TrafficRunner runner(scenario);
  if (with_faults) {
    FaultRule drop;
    drop.action = FaultAction::drop;
    drop.probability = 0.05;
    runner.bus.add_fault_rule(drop);
    FaultRule corrupt;
    corrupt.action = FaultAction::corrupt;
    corrupt.probability = 0.005;
    runner.bus.add_fault_rule(corrupt);
    FaultRule delay;
    delay.action = FaultAction::delay;
    delay.probability = 0.05;
    delay.delay_ns = 250'000;
    runner.bus.add_fault_rule(delay);
  }
  runner.run_for(
      200'000'000);  // warm-up: 0.2 s, every identifier seen, pools at their high-water mark
  const uint64_t frames_before = runner.bus.statistics().frames;
  g_allocations = 0;
  g_counting = true;
  runner.run_for(1'000'000'000);  // 1 s of bus time at 10 kHz steps
  g_counting = false;
  frames_out = runner.bus.statistics().frames - frames_before;
  return g_allocations.load();
}

TEST(SimCanAllocation, NoHeapPerFrameInSteadyStateFd14Joints) {
  uint64_t frames = 0;
  EXPECT_EQ(allocations_in_steady_state({14, 500, true}, false, frames), 0u);
  EXPECT_EQ(frames, 500u * (1 + 2 + 14));
}

TEST(SimCanAllocation, NoHeapPerFrameWithFaultInjection) {
  uint64_t frames = 0;
  EXPECT_EQ(allocations_in_steady_state({7, 1000, true}, true, frames), 0u);
  EXPECT_GT(frames, 1000u * 8 * 95 / 100);
}

TEST(SimCanAllocation, NoHeapPerFrameClassic) {
  uint64_t frames = 0;
  EXPECT_EQ(allocations_in_steady_state({7, 250, false}, false, frames), 0u);
  EXPECT_EQ(frames, 250u * (1 + 7 + 7));
}

TEST(SimCanAllocation, CounterSeesAllocations) {
  // The counting operator new is in effect: a vector allocation in a window is seen.
  g_allocations = 0;
  g_counting = true;
  auto* p = new std::vector<int>(100);
  g_counting = false;
  delete p;
  EXPECT_GE(g_allocations.load(), 2u);
}

}  // namespace
}  // namespace ltp::sim::can
