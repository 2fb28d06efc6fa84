// Independent watchdog (IWDG) timing: the prescaler and reload for a timeout, clocked by the
// LSI RC oscillator (RM0440 "Independent watchdog": t = 4 * 2^PR * (RLR + 1) / f_LSI, PR 0..6,
// RLR 0..4095). The LSI is an RC oscillator: DS12288 gives 29.5..34 kHz. The board asks for a
// timeout that must never fire early, so the setting is computed at the fastest LSI; the
// slowest LSI gives the longest time a hung board can stay unreset, reported for the docs.
#pragma once

#include <cstdint>

namespace ltp::board::stm32g474 {

inline constexpr uint32_t kLsiMinHz = 29'500;
inline constexpr uint32_t kLsiNominalHz = 32'000;
inline constexpr uint32_t kLsiMaxHz = 34'000;

struct IwdgConfig {
  uint32_t prescaler_code = 0;  // IWDG_PR: divider 4 << code
  uint32_t reload = 0;          // IWDG_RLR
  uint32_t min_timeout_us = 0;  // at the fastest LSI
  uint32_t max_timeout_us = 0;  // at the slowest LSI
};

// The finest setting whose shortest timeout is at least `min_timeout_us`. False if that is
// beyond the watchdog's range (about 32 s) or zero.
constexpr bool iwdg_for_timeout(uint32_t min_timeout_us, IwdgConfig& out) {
  if (min_timeout_us == 0) return false;
  for (uint32_t code = 0; code <= 6; ++code) {
    const uint64_t divider = uint64_t{4} << code;
    // Smallest count with count * divider / f_max >= t: count = ceil(t * f_max / (1e6 * divider)).
    const uint64_t numerator = uint64_t{min_timeout_us} * kLsiMaxHz;
    const uint64_t denominator = 1'000'000ull * divider;
    const uint64_t count = (numerator + denominator - 1) / denominator;
    if (count == 0 || count > 4096) continue;
    out.prescaler_code = code;
    out.reload = static_cast<uint32_t>(count - 1);
    out.min_timeout_us = static_cast<uint32_t>(count * divider * 1'000'000ull / kLsiMaxHz);
    out.max_timeout_us =
        static_cast<uint32_t>((count * divider * 1'000'000ull + kLsiMinHz - 1) / kLsiMinHz);
    return true;
  }
  return false;
}

}  // namespace ltp::board::stm32g474
