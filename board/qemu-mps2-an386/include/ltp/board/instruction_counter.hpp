// Instruction counter of the Cortex-M4 test target.
//
// Method (measured, see ../shared/reference/facts.md of the project): QEMU run with
// `-icount shift=0` executes one instruction per nanosecond of virtual time, and SysTick,
// clocked from the 25 MHz processor clock of mps2-an386, then counts once per 40 instructions.
// So counts * 40 is the number of instructions executed, deterministic from run to run and
// independent of the host's load. Resolution is 40 instructions, so per-call figures average
// over many calls. instruction_counter_calibrate() checks the factor against a loop of known
// length; a benchmark prints the calibration result with its figures.
//
// Without -icount the counter still runs but measures nothing meaningful; benchmarks are
// registered in ctest with the right QEMU options (cmake/LtpTargetTests.cmake).
#pragma once

#include <cstdint>

namespace ltp::board {

inline constexpr uint32_t kInstructionsPerSysTickCount = 40;

// Starts SysTick free-running from the processor clock, with overflow counting.
void instruction_counter_start();

// Instructions executed since instruction_counter_start(), with 40-instruction resolution.
uint64_t instructions_now();

// Runs a loop of exactly `iterations` * 2 instructions and returns what the counter measured
// for it, so a caller can check the method (expected: 2 * iterations within 40).
uint64_t instruction_counter_calibrate(uint32_t iterations);

// Average instructions per call of fn(i) for i in [0, calls), times 100 (two decimals), with
// the cost of an empty loop of the same shape subtracted.
template <class Fn>
uint64_t instructions_per_call_x100(Fn&& fn, uint32_t calls) {
  const uint64_t t0 = instructions_now();
  for (uint32_t i = 0; i < calls; ++i) {
    asm volatile("" : : "r"(i) : "memory");
    fn(i);
  }
  const uint64_t t1 = instructions_now();
  for (uint32_t i = 0; i < calls; ++i) {
    asm volatile("" : : "r"(i) : "memory");
  }
  const uint64_t t2 = instructions_now();
  const uint64_t with_fn = t1 - t0;
  const uint64_t empty = t2 - t1;
  const uint64_t net = with_fn > empty ? with_fn - empty : 0;
  return (net * 100 + calls / 2) / calls;
}

}  // namespace ltp::board
