// The daemon's time base: a cycle on absolute deadlines (clock_nanosleep with TIMER_ABSTIME on
// CLOCK_MONOTONIC), so that the time a cycle takes never shifts the ones after it, and the
// statistics that show how well the machine kept them.
//
//   deadline k = start + k * period
//   wake-up latency = actual wake-up time - deadline (>= 0; what the scheduler adds: "jitter")
//   deadline miss   = the cycle's work ended after the next deadline. The clock then skips to
//                     the first deadline still ahead instead of running the missed cycles back
//                     to back (a burst of late references helps no joint); every skipped
//                     deadline counts as one miss.
//
// Statistics accumulate in fixed storage (a 1 us histogram up to 20 ms), so the per-cycle path
// allocates nothing; p99 comes from the histogram (resolution 1 us).
#pragma once

#include <array>
#include <cstdint>

namespace ltp::daemon {

// Nanoseconds of CLOCK_MONOTONIC.
int64_t monotonic_ns();

class LatencyHistogram {
 public:
  static constexpr int kBins = 20000;  // 1 us bins: 0 .. 20 ms, then one overflow bin
  void add(int64_t value_ns);
  uint64_t count() const { return count_; }
  double min_us() const;
  double max_us() const;
  double mean_us() const;
  // Smallest bin upper edge below which `fraction` of the values lie [us]; the overflow bin
  // reports the maximum.
  double percentile_us(double fraction) const;
  void reset();

 private:
  std::array<uint32_t, kBins + 1> bins_{};
  uint64_t count_ = 0;
  int64_t min_ns_ = 0;
  int64_t max_ns_ = 0;
  double sum_ns_ = 0;
};

struct CycleStatistics {
  uint64_t cycles = 0;
  uint64_t deadline_misses = 0;
  double period_s = 0;
  // Wake-up latency after the deadline [us].
  double latency_min_us = 0, latency_mean_us = 0, latency_max_us = 0, latency_p99_us = 0;
  // Work per cycle (from wake-up to the call that waits for the next deadline) [us].
  double work_mean_us = 0, work_max_us = 0, work_p99_us = 0;
};

class CycleClock {
 public:
  explicit CycleClock(int64_t period_ns);

  // Sets the first deadline one period from now.
  void start();
  // Ends the current cycle's work and sleeps until the next deadline (skipping missed ones).
  // Returns the time of that deadline in seconds since start(): the cycle's nominal time.
  double wait_next();

  int64_t period_ns() const { return period_ns_; }
  CycleStatistics statistics() const;
  void reset_statistics();

 private:
  int64_t period_ns_;
  int64_t start_ns_ = 0;
  int64_t deadline_ns_ = 0;  // of the cycle now running
  int64_t woke_ns_ = 0;
  bool running_ = false;
  uint64_t cycles_ = 0;
  uint64_t misses_ = 0;
  LatencyHistogram latency_;
  LatencyHistogram work_;
};

}  // namespace ltp::daemon
