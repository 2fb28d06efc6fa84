// Prescaler and auto-reload of a 16-bit timer for an exact tick rate (TIM6 on this board:
// update event every (PSC + 1) * (ARR + 1) timer clocks, RM0440 basic timers).
#pragma once

#include <cstdint>

namespace ltp::board::stm32g474 {

struct TimerDivider {
  uint16_t prescaler = 0;    // PSC register value (divides by PSC + 1)
  uint16_t auto_reload = 0;  // ARR register value (period ARR + 1 counts)
};

// The smallest prescaler giving an exact rate (finest resolution of the counter, which the
// tick's timing checks read). False if no exact 16-bit pair exists.
constexpr bool timer_divider_for_rate(uint32_t timer_clock_hz, uint32_t rate_hz,
                                      TimerDivider& out) {
  if (rate_hz == 0 || timer_clock_hz % rate_hz != 0) return false;
  const uint32_t clocks = timer_clock_hz / rate_hz;
  for (uint32_t divide = 1; divide <= 65536; ++divide) {
    if (clocks % divide != 0) continue;
    const uint32_t period = clocks / divide;
    if (period < 2) return false;
    if (period > 65536) continue;
    out.prescaler = static_cast<uint16_t>(divide - 1);
    out.auto_reload = static_cast<uint16_t>(period - 1);
    return true;
  }
  return false;
}

}  // namespace ltp::board::stm32g474
