// System clock and watchdog arithmetic (board/stm32g474 clock_config.hpp, iwdg_config.hpp)
// against RM0440's formulas and the datasheet ranges; every computed setting is re-checked by
// an independent brute-force search over all divider values.
#include <gtest/gtest.h>

#include <cstdint>

#include "ltp/board/stm32g474/clock_config.hpp"
#include "ltp/board/stm32g474/iwdg_config.hpp"

namespace bs = ltp::board::stm32g474;

namespace {

// Any M (1..16), N (8..127), R (2,4,6,8) with the input and VCO in range giving exactly f?
bool exact_setting_exists(uint32_t source_hz, uint32_t sysclk_hz) {
  for (uint64_t m = 1; m <= 16; ++m) {
    for (uint64_t n = 8; n <= 127; ++n) {
      for (uint64_t r = 2; r <= 8; r += 2) {
        // f = source / m * n / r exactly, in integers: source * n == sysclk * m * r.
        if (uint64_t{source_hz} * n != uint64_t{sysclk_hz} * m * r) continue;
        const double input = static_cast<double>(source_hz) / static_cast<double>(m);
        const double vco = input * static_cast<double>(n);
        if (input >= 2.66e6 && input <= 16e6 && vco >= 96e6 && vco <= 344e6) return true;
      }
    }
  }
  return false;
}

}  // namespace

TEST(ClockConfig, Hsi16To170MHz) {
  bs::PllConfig pll;
  ASSERT_EQ(bs::pll_for_sysclk(bs::ClockSource::kHsi16, 16'000'000, 170'000'000, pll),
            bs::ClockStatus::kOk);
  EXPECT_EQ(pll.m, 4u);
  EXPECT_EQ(pll.n, 85u);
  EXPECT_EQ(pll.r, 2u);
  EXPECT_EQ(pll.vco_input_hz, 4'000'000u);
  EXPECT_EQ(pll.vco_hz, 340'000'000u);
  // RCC_PLLCFGR: PLLSRC 10 (HSI16), PLLM = 3 in 7:4, PLLN = 85 in 14:8, PLLREN bit 24, PLLR 00.
  EXPECT_EQ(bs::pllcfgr_register(bs::ClockSource::kHsi16, pll),
            0x2u | (3u << 4) | (85u << 8) | (1u << 24));
}

TEST(ClockConfig, CommonCrystals) {
  struct Case {
    uint32_t hse_hz, m, n, r;
  };
  for (const Case c :
       {Case{8'000'000, 2, 85, 2}, Case{12'000'000, 3, 85, 2}, Case{16'000'000, 4, 85, 2},
        Case{24'000'000, 6, 85, 2}, Case{25'000'000, 5, 68, 2}}) {
    bs::PllConfig pll;
    ASSERT_EQ(bs::pll_for_sysclk(bs::ClockSource::kHse, c.hse_hz, 170'000'000, pll),
              bs::ClockStatus::kOk)
        << c.hse_hz;
    EXPECT_EQ(pll.m, c.m) << c.hse_hz;
    EXPECT_EQ(pll.n, c.n) << c.hse_hz;
    EXPECT_EQ(pll.r, c.r) << c.hse_hz;
    EXPECT_EQ(bs::pllcfgr_register(bs::ClockSource::kHse, pll) & 0x3u, 0x3u);  // PLLSRC = HSE
  }
}

TEST(ClockConfig, EverySettingObeysTheRangesAndFailuresAreReal) {
  for (uint32_t hse = 4'000'000; hse <= 48'000'000; hse += 250'000) {
    for (uint32_t sysclk : {170'000'000u, 160'000'000u, 150'000'000u, 100'000'000u, 48'000'000u}) {
      bs::PllConfig pll;
      const bs::ClockStatus status = bs::pll_for_sysclk(bs::ClockSource::kHse, hse, sysclk, pll);
      if (status != bs::ClockStatus::kOk) {
        ASSERT_EQ(status, bs::ClockStatus::kNotExact);
        ASSERT_FALSE(exact_setting_exists(hse, sysclk)) << hse << " -> " << sysclk;
        continue;
      }
      ASSERT_GE(pll.m, 1u);
      ASSERT_LE(pll.m, 16u);
      ASSERT_GE(pll.n, 8u);
      ASSERT_LE(pll.n, 127u);
      ASSERT_TRUE(pll.r == 2 || pll.r == 4 || pll.r == 6 || pll.r == 8);
      ASSERT_EQ(uint64_t{hse} * pll.n, uint64_t{sysclk} * pll.m * pll.r) << hse;  // exact
      ASSERT_GE(pll.vco_input_hz, bs::kPllInputMinHz);
      ASSERT_LE(pll.vco_input_hz, bs::kPllInputMaxHz);
      ASSERT_GE(pll.vco_hz, bs::kVcoMinHz);
      ASSERT_LE(pll.vco_hz, bs::kVcoMaxHz);
    }
  }
}

TEST(ClockConfig, OutOfRangeRequestsAreRefused) {
  bs::PllConfig pll;
  pll.m = 99;
  EXPECT_EQ(bs::pll_for_sysclk(bs::ClockSource::kHse, 3'000'000, 170'000'000, pll),
            bs::ClockStatus::kSourceOutOfRange);
  EXPECT_EQ(bs::pll_for_sysclk(bs::ClockSource::kHse, 49'000'000, 170'000'000, pll),
            bs::ClockStatus::kSourceOutOfRange);
  EXPECT_EQ(bs::pll_for_sysclk(bs::ClockSource::kHsi16, 8'000'000, 170'000'000, pll),
            bs::ClockStatus::kSourceOutOfRange);
  EXPECT_EQ(bs::pll_for_sysclk(bs::ClockSource::kHse, 8'000'000, 171'000'000, pll),
            bs::ClockStatus::kSysclkOutOfRange);
  EXPECT_EQ(bs::pll_for_sysclk(bs::ClockSource::kHse, 8'000'000, 0, pll),
            bs::ClockStatus::kSysclkOutOfRange);
  EXPECT_EQ(pll.m, 99u);  // untouched
}

TEST(ClockConfig, FlashWaitStatesFollowTheTable) {
  // Range 1 boost: 0 WS up to 34 MHz, then one more each 34 MHz; 170 MHz needs 4.
  EXPECT_EQ(bs::flash_wait_states(34'000'000, true), 0);
  EXPECT_EQ(bs::flash_wait_states(34'000'001, true), 1);
  EXPECT_EQ(bs::flash_wait_states(136'000'000, true), 3);
  EXPECT_EQ(bs::flash_wait_states(136'000'001, true), 4);
  EXPECT_EQ(bs::flash_wait_states(170'000'000, true), 4);
  EXPECT_EQ(bs::flash_wait_states(170'000'001, true), -1);
  // Range 1 normal: 30 MHz steps, at most 150 MHz.
  EXPECT_EQ(bs::flash_wait_states(30'000'000, false), 0);
  EXPECT_EQ(bs::flash_wait_states(90'000'001, false), 3);
  EXPECT_EQ(bs::flash_wait_states(150'000'000, false), 4);
  EXPECT_EQ(bs::flash_wait_states(150'000'001, false), -1);
  EXPECT_TRUE(bs::needs_boost_mode(170'000'000));
  EXPECT_FALSE(bs::needs_boost_mode(150'000'000));
}

TEST(IwdgConfig, HundredMillisecondsNeverEarly) {
  bs::IwdgConfig c;
  ASSERT_TRUE(bs::iwdg_for_timeout(100'000, c));
  // At 34 kHz: 100 ms = 3400 LSI clocks = prescaler 4 (code 0) x 850 (RLR 849).
  EXPECT_EQ(c.prescaler_code, 0u);
  EXPECT_EQ(c.reload, 849u);
  EXPECT_EQ(c.min_timeout_us, 100'000u);
  EXPECT_EQ(c.max_timeout_us, 115'255u);  // 3400 / 29.5 kHz, rounded up
}

TEST(IwdgConfig, EveryTimeoutIsAtLeastTheRequestAndTheFinestFit) {
  for (uint32_t t_us = 200; t_us <= 30'000'000; t_us = t_us * 3 / 2 + 7) {
    bs::IwdgConfig c;
    ASSERT_TRUE(bs::iwdg_for_timeout(t_us, c)) << t_us;
    const uint64_t divider = uint64_t{4} << c.prescaler_code;
    const double shortest_s = static_cast<double>(divider * (c.reload + 1)) / bs::kLsiMaxHz;
    ASSERT_GE(shortest_s * 1e6, static_cast<double>(t_us)) << t_us;
    ASSERT_LE(c.reload, 4095u);
    if (c.prescaler_code > 0) {
      // A finer prescaler would have needed more than 4096 counts.
      const double counts_finer =
          static_cast<double>(t_us) * 1e-6 * bs::kLsiMaxHz / static_cast<double>(divider / 2);
      ASSERT_GT(counts_finer, 4096.0) << t_us;
    }
  }
}

TEST(IwdgConfig, BeyondTheRangeIsRefused) {
  bs::IwdgConfig c;
  EXPECT_FALSE(bs::iwdg_for_timeout(0, c));
  EXPECT_FALSE(bs::iwdg_for_timeout(31'000'000, c));  // 4096 * 256 / 34 kHz = 30.8 s
}
