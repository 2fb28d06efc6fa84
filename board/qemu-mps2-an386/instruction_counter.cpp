#include "ltp/board/instruction_counter.hpp"

namespace {

// SysTick registers (ARMv7-M Architecture Reference Manual, B3.3).
volatile uint32_t& systick_ctrl() {
  return *reinterpret_cast<volatile uint32_t*>(0xE000E010u);
}
volatile uint32_t& systick_load() {
  return *reinterpret_cast<volatile uint32_t*>(0xE000E014u);
}
volatile uint32_t& systick_val() {
  return *reinterpret_cast<volatile uint32_t*>(0xE000E018u);
}

constexpr uint32_t kCtrlEnable = 1u << 0;
constexpr uint32_t kCtrlTickInt = 1u << 1;
constexpr uint32_t kCtrlProcessorClock = 1u << 2;
constexpr uint32_t kReload = 0x00FFFFFFu;  // 24-bit down-counter

volatile uint32_t g_overflows = 0;

}  // namespace

extern "C" void systick_handler() {
  g_overflows = g_overflows + 1;
}

namespace ltp::board {

void instruction_counter_start() {
  systick_ctrl() = 0;
  systick_load() = kReload;
  systick_val() = 0;  // any write clears the counter
  g_overflows = 0;
  systick_ctrl() = kCtrlEnable | kCtrlTickInt | kCtrlProcessorClock;
  // The cleared counter reads 0 until its first clock reloads it; wait for that, so the first
  // reading is not taken as a full period.
  while (systick_val() == 0) {
  }
  g_overflows = 0;
}

uint64_t instructions_now() {
  uint32_t high = 0;
  uint32_t value = 0;
  // Re-read if an overflow was counted while reading, so high and value belong together.
  do {
    high = g_overflows;
    value = systick_val();
  } while (high != g_overflows);
  const uint64_t counts = (uint64_t{high} << 24) + (kReload - value);
  return counts * kInstructionsPerSysTickCount;
}

uint64_t instruction_counter_calibrate(uint32_t iterations) {
  const uint64_t t0 = instructions_now();
  uint32_t n = iterations;
  // Two instructions per iteration: subs and a taken branch.
  asm volatile(
      "1: subs %0, %0, #1\n"
      "   bne 1b\n"
      : "+r"(n)
      :
      : "cc");
  const uint64_t t1 = instructions_now();
  return t1 - t0;
}

}  // namespace ltp::board
