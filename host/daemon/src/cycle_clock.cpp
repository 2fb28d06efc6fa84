#include "ltp/daemon/cycle_clock.hpp"

#include <algorithm>
#include <cerrno>
#include <ctime>
#include <stdexcept>

namespace ltp::daemon {

int64_t monotonic_ns() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<int64_t>(ts.tv_sec) * 1000000000 + ts.tv_nsec;
}

void LatencyHistogram::add(int64_t value_ns) {
  value_ns = std::max<int64_t>(value_ns, 0);
  const int64_t bin = std::min<int64_t>(value_ns / 1000, kBins);
  ++bins_[static_cast<std::size_t>(bin)];
  if (count_ == 0 || value_ns < min_ns_) min_ns_ = value_ns;
  if (count_ == 0 || value_ns > max_ns_) max_ns_ = value_ns;
  sum_ns_ += static_cast<double>(value_ns);
  ++count_;
}

double LatencyHistogram::min_us() const {
  return count_ ? static_cast<double>(min_ns_) / 1e3 : 0;
}
double LatencyHistogram::max_us() const {
  return count_ ? static_cast<double>(max_ns_) / 1e3 : 0;
}
double LatencyHistogram::mean_us() const {
  return count_ ? sum_ns_ / static_cast<double>(count_) / 1e3 : 0;
}

double LatencyHistogram::percentile_us(double fraction) const {
  if (count_ == 0) return 0;
  const double wanted = fraction * static_cast<double>(count_);
  uint64_t seen = 0;
  for (int b = 0; b < kBins; ++b) {
    seen += bins_[static_cast<std::size_t>(b)];
    if (static_cast<double>(seen) >= wanted) return std::min(static_cast<double>(b + 1), max_us());
  }
  return max_us();
}

void LatencyHistogram::reset() {
  *this = LatencyHistogram{};
}

CycleClock::CycleClock(int64_t period_ns) : period_ns_(period_ns) {
  if (period_ns < 10000) throw std::invalid_argument("cycle period below 10 us");
}

void CycleClock::start() {
  start_ns_ = monotonic_ns();
  deadline_ns_ = start_ns_;
  woke_ns_ = start_ns_;
  running_ = true;
}

double CycleClock::wait_next() {
  if (!running_) start();
  const int64_t now = monotonic_ns();
  if (cycles_ > 0) work_.add(now - woke_ns_);
  int64_t next = deadline_ns_ + period_ns_;
  if (now > next) {
    // The work overran the next deadline: those cycles are lost, count each.
    const int64_t behind = (now - next) / period_ns_ + 1;
    misses_ += static_cast<uint64_t>(behind);
    next += behind * period_ns_;
  }
  timespec ts{static_cast<time_t>(next / 1000000000), static_cast<long>(next % 1000000000)};
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
  }
  woke_ns_ = monotonic_ns();
  latency_.add(woke_ns_ - next);
  deadline_ns_ = next;
  ++cycles_;
  return static_cast<double>(next - start_ns_) * 1e-9;
}

CycleStatistics CycleClock::statistics() const {
  CycleStatistics s;
  s.cycles = cycles_;
  s.deadline_misses = misses_;
  s.period_s = static_cast<double>(period_ns_) * 1e-9;
  s.latency_min_us = latency_.min_us();
  s.latency_mean_us = latency_.mean_us();
  s.latency_max_us = latency_.max_us();
  s.latency_p99_us = latency_.percentile_us(0.99);
  s.work_mean_us = work_.mean_us();
  s.work_max_us = work_.max_us();
  s.work_p99_us = work_.percentile_us(0.99);
  return s;
}

void CycleClock::reset_statistics() {
  cycles_ = 0;
  misses_ = 0;
  latency_.reset();
  work_.reset();
}

}  // namespace ltp::daemon
