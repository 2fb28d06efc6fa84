// RM0440 "Dynamic voltage scaling management", going from range 1 normal mode to range 1
// boost mode: halve HCLK with the AHB prescaler, clear PWR_CR5.R1MODE, set the flash wait
// states of the target frequency, switch SYSCLK to the PLL, wait at least 1 us, then restore
// the AHB prescaler. The halving keeps the current step of the switch within what the
// regulator absorbs.
#include "clock.hpp"

#include "board_config.hpp"
#include "fault.hpp"
#include "ltp/board/stm32g474/clock_config.hpp"
#include "registers.hpp"

namespace ltp::board::stm32g474::target {

namespace {

// A ready flag not set after this many polls (several ms at 16 MHz; HSE start-up is
// typically 2 ms) means the oscillator or PLL does not start.
constexpr uint32_t kReadyPolls = 200'000;

bool wait_set(uintptr_t base, uint32_t offset, uint32_t mask) {
  for (uint32_t i = 0; i < kReadyPolls; ++i) {
    if ((hw::reg(base, offset) & mask) == mask) return true;
  }
  return false;
}

constexpr PllConfig pll_setting() {
  PllConfig pll;
  pll_for_sysclk(kClockSource, kSourceHz, kSysclkHz, pll);
  return pll;
}
constexpr PllConfig kPll = pll_setting();
constexpr int32_t kWaitStates = flash_wait_states(kHclkHz, needs_boost_mode(kHclkHz));
static_assert(kWaitStates >= 0, "HCLK beyond the flash's range");

}  // namespace

void clock_init() {
  // Cycle counter for delays and tick timing.
  hw::reg(hw::dwt::kDemcr, 0) |= hw::dwt::kDemcrTrcEna;
  hw::reg(hw::dwt::kBase, hw::dwt::kCyccnt) = 0;
  hw::reg(hw::dwt::kBase, hw::dwt::kCtrl) |= hw::dwt::kCtrlCycCntEna;

  hw::reg(hw::rcc::kBase, hw::rcc::kApb1enr1) |= hw::rcc::kApb1Pwr;
  hw::read_back(hw::rcc::kBase, hw::rcc::kApb1enr1);  // read back: the clock is on before use

  if constexpr (kClockSource == ClockSource::kHse) {
    hw::reg(hw::rcc::kBase, hw::rcc::kCr) |= hw::rcc::kCrHseOn;
    if (!wait_set(hw::rcc::kBase, hw::rcc::kCr, hw::rcc::kCrHseRdy))
      enter_fault(FaultKind::kClockFailure, 0);
    // Clock security system: a failing crystal raises the NMI (a fault), never a silent
    // fallback to a clock the CAN bit timing was not computed for.
    hw::reg(hw::rcc::kBase, hw::rcc::kCr) |= hw::rcc::kCrCssOn;
  }

  // PLL (off after reset): program, start, wait for lock.
  hw::reg(hw::rcc::kBase, hw::rcc::kPllcfgr) = pllcfgr_register(kClockSource, kPll);
  hw::reg(hw::rcc::kBase, hw::rcc::kCr) |= hw::rcc::kCrPllOn;
  if (!wait_set(hw::rcc::kBase, hw::rcc::kCr, hw::rcc::kCrPllRdy))
    enter_fault(FaultKind::kClockFailure, 0);

  // Boost mode sequence.
  auto&& cfgr = hw::reg(hw::rcc::kBase, hw::rcc::kCfgr);
  cfgr = (cfgr & ~hw::rcc::kCfgrHpreMask) | hw::rcc::kCfgrHpreDiv2;
  if constexpr (needs_boost_mode(kHclkHz)) {
    hw::reg(hw::pwr::kBase, hw::pwr::kCr5) &= ~hw::pwr::kCr5R1Mode;
  }
  auto&& acr = hw::reg(hw::flash::kBase, hw::flash::kAcr);
  acr = (acr & ~hw::flash::kAcrLatencyMask) | static_cast<uint32_t>(kWaitStates) |
        hw::flash::kAcrPrften | hw::flash::kAcrIcen | hw::flash::kAcrDcen;
  // The new latency must be in effect before the clock rises (RM0440: read it back).
  while ((hw::reg(hw::flash::kBase, hw::flash::kAcr) & hw::flash::kAcrLatencyMask) !=
         static_cast<uint32_t>(kWaitStates)) {
  }
  // APB1 and APB2 at /1 (PPRE fields 0), then SYSCLK from the PLL.
  cfgr = (cfgr & ~(hw::rcc::kCfgrPpre1Mask | hw::rcc::kCfgrPpre2Mask | hw::rcc::kCfgrSwMask)) |
         hw::rcc::kCfgrSwPll;
  for (uint32_t i = 0;; ++i) {
    if (((cfgr >> hw::rcc::kCfgrSwsShift) & 0x3u) == hw::rcc::kCfgrSwPll) break;
    if (i == kReadyPolls) enter_fault(FaultKind::kClockFailure, 0);
  }
  delay_cycles(kSysclkHz / 2 / 1'000'000 + 1);  // >= 1 us at HCLK = SYSCLK / 2
  cfgr &= ~hw::rcc::kCfgrHpreMask;              // AHB /1: HCLK = 170 MHz
}

void delay_cycles(uint32_t cycles) {
  const uint32_t start = hw::reg(hw::dwt::kBase, hw::dwt::kCyccnt);
  while (hw::reg(hw::dwt::kBase, hw::dwt::kCyccnt) - start < cycles) {
  }
}

}  // namespace ltp::board::stm32g474::target
