// Instructions per fixed-point operation on the Cortex-M4 (QEMU, -icount shift=0).
// The operands come from a table so that the compiler cannot fold the operations away, and
// each result goes through an empty asm so that it is really computed.
#include "ltp/board/instruction_counter.hpp"
#include "ltp/fx/q.hpp"
#include "support/report.hpp"

namespace {

using namespace ltp::fx;
using ltp::board::instructions_per_call_x100;

constexpr uint32_t kCalls = 20000;
constexpr uint32_t kTable = 64;
int32_t g_a[kTable];
int32_t g_b[kTable];

}  // namespace

int main() {
  ltp::test::Report report;
  ltp::test::SplitMix64 rng(42);
  for (uint32_t i = 0; i < kTable; ++i) {
    g_a[i] = rng.next_raw_log_uniform();
    g_b[i] = rng.next_raw_log_uniform();
  }
  ltp::board::instruction_counter_start();

  // Check the method: a loop of exactly 2 * n instructions.
  constexpr uint32_t kCalibrationIterations = 100000;
  const uint64_t measured = ltp::board::instruction_counter_calibrate(kCalibrationIterations);
  report.info_value("calibration_expected_instructions", 2 * kCalibrationIterations);
  report.info_value("calibration_measured_instructions", static_cast<int64_t>(measured));
  const uint64_t expected = 2 * kCalibrationIterations;
  // A few instructions of call overhead around the loop, plus the 40-instruction resolution.
  LTP_CHECK(report, measured + 80 >= expected && measured <= expected + 80);

  ltp::test::print_bench(
      "add_q16",
      instructions_per_call_x100(
          [](uint32_t i) {
            ltp::test::keep(
                add(Q16::from_raw(g_a[i % kTable]), Q16::from_raw(g_b[i % kTable])).raw());
          },
          kCalls));
  ltp::test::print_bench(
      "mul_q16",
      instructions_per_call_x100(
          [](uint32_t i) {
            ltp::test::keep(
                mul(Q16::from_raw(g_a[i % kTable]), Q16::from_raw(g_b[i % kTable])).raw());
          },
          kCalls));
  ltp::test::print_bench(
      "mul_q24_q16_to_q16",
      instructions_per_call_x100(
          [](uint32_t i) {
            ltp::test::keep(
                mul<16>(Q24::from_raw(g_a[i % kTable]), Q16::from_raw(g_b[i % kTable])).raw());
          },
          kCalls));
  ltp::test::print_bench(
      "mac_q16_q24_q16",
      instructions_per_call_x100(
          [](uint32_t i) {
            ltp::test::keep(mac<16>(Q16::from_raw(g_b[(i + 1) % kTable]),
                                    Q24::from_raw(g_a[i % kTable]), Q16::from_raw(g_b[i % kTable]))
                                .raw());
          },
          kCalls));
  ltp::test::print_bench(
      "convert_q30_to_q16",
      instructions_per_call_x100(
          [](uint32_t i) { ltp::test::keep(convert<16>(Q30::from_raw(g_a[i % kTable])).raw()); },
          kCalls));
  return report.finish();
}
