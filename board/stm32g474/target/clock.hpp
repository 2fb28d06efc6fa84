// System clock start-up: 170 MHz SYSCLK from HSI16 or the HSE crystal (board_config.hpp).
#pragma once

#include <cstdint>

namespace ltp::board::stm32g474::target {

// Runs once from reset (HSI16 16 MHz, range 1 normal mode, 0 wait states). On a clock that
// does not start it enters the fault state (FaultKind::kClockFailure).
void clock_init();

// Busy wait of at least `cycles` core clocks (DWT cycle counter, enabled by clock_init()).
void delay_cycles(uint32_t cycles);

}  // namespace ltp::board::stm32g474::target
