// A tiny check-and-report framework for firmware test programs that run both on the host and
// on the Cortex-M4 target: no heap, no stdio, no exceptions (GoogleTest cannot run there).
//
// Output protocol, one line each:
//   PLATFORM <name>                     where the program ran
//   OUT <label> <count> <hex digest>    a result stream, compared host vs target bit for bit
//   INFO <text>                         anything else worth reading in the log
//   FAIL <file>:<line> <expression>     a failed check
//   RESULT <passed|failed> checks=<n> failures=<n>
#pragma once

#include <cstdint>

namespace ltp::test {

// FNV-1a 64-bit digest of a stream of integers: equal streams give equal digests, and any
// differing bit changes it with overwhelming probability.
class Digest {
 public:
  void add_u32(uint32_t v) {
    for (int byte = 0; byte < 4; ++byte) {
      hash_ ^= (v >> (8 * byte)) & 0xFFu;
      hash_ *= 0x100000001B3ull;
    }
    ++count_;
  }
  void add_i32(int32_t v) { add_u32(static_cast<uint32_t>(v)); }
  uint64_t value() const { return hash_; }
  uint32_t count() const { return count_; }

 private:
  uint64_t hash_ = 0xCBF29CE484222325ull;
  uint32_t count_ = 0;
};

// SplitMix64: a small deterministic generator, identical on every platform.
class SplitMix64 {
 public:
  explicit SplitMix64(uint64_t seed) : state_(seed) {}
  uint64_t next_u64() {
    uint64_t z = (state_ += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  uint32_t next_u32() { return static_cast<uint32_t>(next_u64() >> 32); }
  // A 32-bit value with a log-uniform magnitude: every bit width is equally likely, so small,
  // medium and near-saturation operands are all exercised; occasionally an extreme value.
  int32_t next_raw_log_uniform();

 private:
  uint64_t state_;
};

class Report {
 public:
  Report();  // prints the PLATFORM line
  void check(bool ok, const char* expression, const char* file, int line);
  void out(const char* label, const Digest& digest);
  void info(const char* text);
  void info_value(const char* label, int64_t value);
  // Prints RESULT and returns the process status: 0 when every check passed.
  int finish();

 private:
  uint32_t checks_ = 0;
  uint32_t failures_ = 0;
};

// Benchmarks: keeps a value alive so the compiler cannot drop the computation that made it.
template <class T>
inline void keep(T v) {
  asm volatile("" : : "r"(v) : "memory");
}

// Prints "BENCH <label> instructions_per_call=<x100 / 100>.<two decimals>", the line
// cmake/RunTargetBenchmark.cmake compares between runs and writes to build/<tree>/bench/.
void print_bench(const char* label, uint64_t instructions_x100);

// Formatting without stdio.
void print(const char* text);
void print_u64(uint64_t v);
void print_i64(int64_t v);
void print_hex64(uint64_t v);

}  // namespace ltp::test

#define LTP_CHECK(report, expr) (report).check(static_cast<bool>(expr), #expr, __FILE__, __LINE__)
