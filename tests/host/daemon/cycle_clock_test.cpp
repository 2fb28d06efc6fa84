// The daemon's deadline clock and its statistics (host/daemon cycle_clock.hpp).
#include <gtest/gtest.h>

#include <cmath>
#include <ctime>

#include "ltp/daemon/cycle_clock.hpp"

namespace {

using ltp::daemon::CycleClock;
using ltp::daemon::LatencyHistogram;

void busy_for_ns(int64_t ns) {
  const int64_t end = ltp::daemon::monotonic_ns() + ns;
  while (ltp::daemon::monotonic_ns() < end) {
  }
}

TEST(LatencyHistogram, StatisticsOfKnownValues) {
  LatencyHistogram h;
  for (int i = 1; i <= 100; ++i) h.add(i * 1000LL);  // 1..100 us
  EXPECT_EQ(h.count(), 100u);
  EXPECT_DOUBLE_EQ(h.min_us(), 1.0);
  EXPECT_DOUBLE_EQ(h.max_us(), 100.0);
  EXPECT_DOUBLE_EQ(h.mean_us(), 50.5);
  // 99 of the 100 values are <= 99 us; 1 us bins report the bin's upper edge.
  EXPECT_NEAR(h.percentile_us(0.99), 100.0, 1.0);
  EXPECT_NEAR(h.percentile_us(0.5), 51.0, 1.0);
}

TEST(LatencyHistogram, OverflowAndNegativeValues) {
  LatencyHistogram h;
  h.add(-5);          // clock skew never gives negative latency: counted as 0
  h.add(50'000'000);  // 50 ms: beyond the bins
  EXPECT_DOUBLE_EQ(h.min_us(), 0.0);
  EXPECT_DOUBLE_EQ(h.max_us(), 50000.0);
  EXPECT_DOUBLE_EQ(h.percentile_us(1.0), 50000.0);
  h.reset();
  EXPECT_EQ(h.count(), 0u);
  EXPECT_DOUBLE_EQ(h.percentile_us(0.99), 0.0);
}

TEST(CycleClock, NominalTimesAreMultiplesOfThePeriod) {
  CycleClock clock(1'000'000);
  clock.start();
  const int64_t t0 = ltp::daemon::monotonic_ns();
  double previous = 0;
  for (int k = 1; k <= 30; ++k) {
    const double t = clock.wait_next();
    const double periods = t / 1e-3;
    EXPECT_NEAR(periods, std::round(periods), 1e-6);
    EXPECT_GT(t, previous);
    // Never woken before the deadline.
    EXPECT_GE(ltp::daemon::monotonic_ns() - t0, static_cast<int64_t>(std::llround(t * 1e9)));
    previous = t;
  }
  const auto s = clock.statistics();
  EXPECT_EQ(s.cycles, 30u);
  // On a loaded machine a cycle may be lost; then the clock skipped exactly that many.
  EXPECT_NEAR(previous / 1e-3, 30.0 + static_cast<double>(s.deadline_misses), 1e-6);
  EXPECT_GE(s.latency_min_us, 0.0);
  EXPECT_LE(s.latency_min_us, s.latency_mean_us);
  EXPECT_LE(s.latency_mean_us, s.latency_max_us);
  EXPECT_LE(s.latency_p99_us, s.latency_max_us + 1e-9);
}

TEST(CycleClock, AnOverrunSkipsAndCountsTheMissedDeadlines) {
  CycleClock clock(1'000'000);
  clock.start();
  clock.wait_next();       // t = 1 ms
  busy_for_ns(3'500'000);  // work until about 4.5 ms: deadlines 2, 3, 4 ms lost
  const double t = clock.wait_next();
  const auto s = clock.statistics();
  EXPECT_GE(s.deadline_misses, 3u);
  // (a preempted test process may lose more: the relation below holds whatever the count)
  EXPECT_NEAR(t, 1e-3 * (1.0 + static_cast<double>(s.deadline_misses) + 1.0), 1e-9);
  EXPECT_GE(s.work_max_us, 3500.0);
  clock.reset_statistics();
  EXPECT_EQ(clock.statistics().deadline_misses, 0u);
}

TEST(CycleClock, RejectsAbsurdPeriods) {
  EXPECT_THROW(CycleClock(100), std::invalid_argument);
}

}  // namespace
