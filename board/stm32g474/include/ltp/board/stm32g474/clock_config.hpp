// System clock of the STM32G474: the main PLL's dividers for a SYSCLK from HSI16 or an HSE
// crystal, the flash wait states and the core voltage mode (RM0440 "Reset and clock control"
// PLL section and RCC_PLLCFGR; "Embedded flash memory" read access latency table; "Power
// control" dynamic voltage scaling). Pure arithmetic, tested on the host against those tables;
// target/clock.cpp writes the results.
//
//   f_VCO    = f_source / M * N      M 1..16, N 8..127
//   f_SYSCLK = f_VCO / R             R 2, 4, 6, 8 (the PLL's R output drives SYSCLK)
// with f_source / M within 2.66..16 MHz and f_VCO within 96..344 MHz (datasheet DS12288 PLL
// characteristics). SYSCLK above 150 MHz needs range 1 boost mode (PWR_CR5.R1MODE = 0).
#pragma once

#include <cstdint>

namespace ltp::board::stm32g474 {

inline constexpr uint32_t kHsi16Hz = 16'000'000;
inline constexpr uint32_t kHseMinHz = 4'000'000;  // HSE crystal / resonator range
inline constexpr uint32_t kHseMaxHz = 48'000'000;
inline constexpr uint32_t kPllInputMinHz = 2'660'000;
inline constexpr uint32_t kPllInputMaxHz = 16'000'000;
inline constexpr uint32_t kVcoMinHz = 96'000'000;
inline constexpr uint32_t kVcoMaxHz = 344'000'000;
inline constexpr uint32_t kSysclkMaxHz = 170'000'000;
inline constexpr uint32_t kBoostThresholdHz = 150'000'000;  // above: range 1 boost mode

enum class ClockSource : uint8_t { kHsi16, kHse };

struct PllConfig {
  uint32_t m = 0;  // input divider 1..16 (PLLM field holds m - 1)
  uint32_t n = 0;  // VCO multiplier 8..127 (PLLN field holds n)
  uint32_t r = 0;  // SYSCLK divider 2, 4, 6 or 8 (PLLR field holds r / 2 - 1)
  uint32_t vco_input_hz = 0;
  uint32_t vco_hz = 0;
  uint32_t sysclk_hz = 0;
};

enum class ClockStatus : uint8_t {
  kOk,
  kSourceOutOfRange,  // HSE outside 4..48 MHz (or HSI16 other than 16 MHz)
  kSysclkOutOfRange,  // 0 or above 170 MHz
  kNotExact,          // no M, N, R gives exactly the requested SYSCLK within the ranges
};

// The exact PLL setting for `sysclk_hz`. Among exact settings the smallest M wins (highest
// phase-detector frequency: least jitter), then the smallest R (the lowest VCO that works).
constexpr ClockStatus pll_for_sysclk(ClockSource source, uint32_t source_hz, uint32_t sysclk_hz,
                                     PllConfig& out) {
  if (source == ClockSource::kHsi16 ? source_hz != kHsi16Hz
                                    : (source_hz < kHseMinHz || source_hz > kHseMaxHz)) {
    return ClockStatus::kSourceOutOfRange;
  }
  if (sysclk_hz == 0 || sysclk_hz > kSysclkMaxHz) return ClockStatus::kSysclkOutOfRange;
  for (uint32_t m = 1; m <= 16; ++m) {
    if (source_hz % m != 0) continue;  // keep the arithmetic exact
    const uint32_t input_hz = source_hz / m;
    if (input_hz < kPllInputMinHz || input_hz > kPllInputMaxHz) continue;
    for (uint32_t r = 2; r <= 8; r += 2) {
      const uint64_t vco = uint64_t{sysclk_hz} * r;
      if (vco < kVcoMinHz || vco > kVcoMaxHz || vco % input_hz != 0) continue;
      const uint64_t n = vco / input_hz;
      if (n < 8 || n > 127) continue;
      out = PllConfig{m,        static_cast<uint32_t>(n),   r,
                      input_hz, static_cast<uint32_t>(vco), sysclk_hz};
      return ClockStatus::kOk;
    }
  }
  return ClockStatus::kNotExact;
}

// RCC_PLLCFGR image: PLLSRC 1:0 (10 HSI16, 11 HSE), PLLM 7:4, PLLN 14:8, PLLREN 24, PLLR 26:25.
// P and Q outputs stay disabled.
constexpr uint32_t pllcfgr_register(ClockSource source, const PllConfig& pll) {
  const uint32_t src = source == ClockSource::kHsi16 ? 0x2u : 0x3u;
  return src | ((pll.m - 1) << 4) | (pll.n << 8) | (1u << 24) | ((pll.r / 2 - 1) << 25);
}

// Flash read latency (wait states, FLASH_ACR.LATENCY) for an HCLK: RM0440's table, range 1
// boost mode: 34, 68, 102, 136, 170 MHz steps; range 1 normal mode: 30, 60, 90, 120, 150 MHz.
// Returns -1 if HCLK is beyond what the mode allows.
constexpr int32_t flash_wait_states(uint32_t hclk_hz, bool boost_mode) {
  const uint32_t step_hz = boost_mode ? 34'000'000u : 30'000'000u;
  const uint32_t max_hz = boost_mode ? kSysclkMaxHz : kBoostThresholdHz;
  if (hclk_hz > max_hz) return -1;
  if (hclk_hz == 0) return 0;
  return static_cast<int32_t>((hclk_hz - 1) / step_hz);
}

constexpr bool needs_boost_mode(uint32_t hclk_hz) {
  return hclk_hz > kBoostThresholdHz;
}

}  // namespace ltp::board::stm32g474
