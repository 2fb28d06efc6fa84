// The clock start-up (board/stm32g474/target/clock.cpp) on the host against a model of the
// RCC, PWR, FLASH and DWT registers (LTP_STM32_FAKE_REGISTERS): the register writes come in
// the order RM0440's "range 1 normal to range 1 boost" procedure prescribes, with the PLL
// setting clock_config.hpp computes; an oscillator that never becomes ready is a fault.
#include <gtest/gtest.h>

#include <cstdint>
#include <stdexcept>
#include <unordered_map>
#include <vector>

#include "clock.hpp"
#include "fault.hpp"
#include "ltp/board/stm32g474/clock_config.hpp"
#include "registers.hpp"

namespace bs = ltp::board::stm32g474;
namespace hw = ltp::board::stm32g474::hw;
namespace target = ltp::board::stm32g474::target;

namespace {

struct Write {
  uintptr_t address;
  uint32_t value;
};

struct FakeClockRegisters {
  std::unordered_map<uintptr_t, uint32_t> regs;
  std::vector<Write> writes;
  uint32_t cycles = 0;
  bool pll_locks = true;

  static uintptr_t rcc(uint32_t offset) { return hw::rcc::kBase + offset; }

  uint32_t read(uintptr_t a) {
    if (a == hw::dwt::kBase + hw::dwt::kCyccnt) return cycles += 7;  // the core keeps running
    if (a == rcc(hw::rcc::kCfgr)) {
      const uint32_t v = regs[a];
      return (v & ~(0x3u << hw::rcc::kCfgrSwsShift)) |
             ((v & hw::rcc::kCfgrSwMask) << hw::rcc::kCfgrSwsShift);
    }
    return regs[a];
  }
  void write(uintptr_t a, uint32_t v) {
    writes.push_back({a, v});
    if (a == rcc(hw::rcc::kCr)) {
      // Ready flags follow their enables (HSI16 is on from reset).
      v = (v & ~(hw::rcc::kCrPllRdy | hw::rcc::kCrHseRdy)) | hw::rcc::kCrHsiRdy;
      if ((v & hw::rcc::kCrPllOn) != 0 && pll_locks) v |= hw::rcc::kCrPllRdy;
      if ((v & hw::rcc::kCrHseOn) != 0) v |= hw::rcc::kCrHseRdy;
    }
    regs[a] = v;
  }
  // Index of the first write to `a` whose value satisfies `pred`, or -1.
  template <class Pred>
  int first(uintptr_t a, Pred pred) const {
    for (size_t i = 0; i < writes.size(); ++i) {
      if (writes[i].address == a && pred(writes[i].value)) return static_cast<int>(i);
    }
    return -1;
  }
};

FakeClockRegisters g_regs;

}  // namespace

namespace ltp::board::stm32g474::hw {
uint32_t fake_register_read(uintptr_t address) {
  return g_regs.read(address);
}
void fake_register_write(uintptr_t address, uint32_t value) {
  g_regs.write(address, value);
}
}  // namespace ltp::board::stm32g474::hw

// The fault path: on the board it never returns; here it throws so the test sees it.
namespace ltp::board::stm32g474::target {
[[noreturn]] void enter_fault(FaultKind kind, uint32_t) {
  throw std::runtime_error(kind == FaultKind::kClockFailure ? "clock failure" : "other fault");
}
}  // namespace ltp::board::stm32g474::target

TEST(ClockDriver, BoostSequenceInTheOrderOfTheReferenceManual) {
  g_regs = FakeClockRegisters{};
  g_regs.regs[FakeClockRegisters::rcc(hw::rcc::kCr)] =
      hw::rcc::kCrHsiOn | hw::rcc::kCrHsiRdy;                         // reset state
  g_regs.regs[hw::pwr::kBase + hw::pwr::kCr5] = hw::pwr::kCr5R1Mode;  // normal mode
  ASSERT_NO_THROW(target::clock_init());

  const uintptr_t cr = FakeClockRegisters::rcc(hw::rcc::kCr);
  const uintptr_t cfgr = FakeClockRegisters::rcc(hw::rcc::kCfgr);
  const uintptr_t acr = hw::flash::kBase + hw::flash::kAcr;
  const uintptr_t cr5 = hw::pwr::kBase + hw::pwr::kCr5;
  bs::PllConfig pll;
  ASSERT_EQ(bs::pll_for_sysclk(bs::ClockSource::kHsi16, 16'000'000, 170'000'000, pll),
            bs::ClockStatus::kOk);
  EXPECT_EQ(g_regs.regs[FakeClockRegisters::rcc(hw::rcc::kPllcfgr)],
            bs::pllcfgr_register(bs::ClockSource::kHsi16, pll));

  const int pll_on = g_regs.first(cr, [](uint32_t v) { return (v & hw::rcc::kCrPllOn) != 0; });
  const int ahb_half = g_regs.first(
      cfgr, [](uint32_t v) { return (v & hw::rcc::kCfgrHpreMask) == hw::rcc::kCfgrHpreDiv2; });
  const int boost = g_regs.first(cr5, [](uint32_t v) { return (v & hw::pwr::kCr5R1Mode) == 0; });
  const int latency =
      g_regs.first(acr, [](uint32_t v) { return (v & hw::flash::kAcrLatencyMask) == 4; });
  const int switch_pll = g_regs.first(
      cfgr, [](uint32_t v) { return (v & hw::rcc::kCfgrSwMask) == hw::rcc::kCfgrSwPll; });
  const int ahb_full = g_regs.first(cfgr, [](uint32_t v) {
    return (v & hw::rcc::kCfgrSwMask) == hw::rcc::kCfgrSwPll && (v & hw::rcc::kCfgrHpreMask) == 0;
  });
  ASSERT_GE(pll_on, 0);
  ASSERT_GE(ahb_half, 0);
  ASSERT_GE(boost, 0);
  ASSERT_GE(latency, 0);
  ASSERT_GE(switch_pll, 0);
  ASSERT_GE(ahb_full, 0);
  EXPECT_LT(pll_on, switch_pll);    // the PLL runs before SYSCLK uses it
  EXPECT_LT(ahb_half, boost);       // 1. HCLK halved, 2. boost mode,
  EXPECT_LT(boost, latency);        // 3. wait states,
  EXPECT_LT(latency, switch_pll);   // 4. switch to the PLL,
  EXPECT_LT(switch_pll, ahb_full);  // 5. then HCLK back to SYSCLK
  const uint32_t final_cfgr = g_regs.regs[cfgr];
  EXPECT_EQ(final_cfgr & hw::rcc::kCfgrHpreMask, 0u);
  EXPECT_EQ(final_cfgr & (hw::rcc::kCfgrPpre1Mask | hw::rcc::kCfgrPpre2Mask), 0u);  // APB1, APB2 /1
  EXPECT_EQ(g_regs.regs[acr] & hw::flash::kAcrLatencyMask, 4u);
  EXPECT_NE(g_regs.regs[acr] & hw::flash::kAcrPrften, 0u);
  EXPECT_EQ(g_regs.regs[cr5] & hw::pwr::kCr5R1Mode, 0u);
  EXPECT_NE(g_regs.regs[FakeClockRegisters::rcc(hw::rcc::kApb1enr1)] & hw::rcc::kApb1Pwr,
            0u);  // PWR clocked first
  EXPECT_LT(g_regs.first(FakeClockRegisters::rcc(hw::rcc::kApb1enr1),
                         [](uint32_t v) { return (v & hw::rcc::kApb1Pwr) != 0; }),
            boost);
}

TEST(ClockDriver, APllThatNeverLocksIsAFaultNotAHang) {
  g_regs = FakeClockRegisters{};
  g_regs.pll_locks = false;
  EXPECT_THROW(target::clock_init(), std::runtime_error);
  // SYSCLK was never switched to the unlocked PLL.
  EXPECT_EQ(
      g_regs.first(FakeClockRegisters::rcc(hw::rcc::kCfgr),
                   [](uint32_t v) { return (v & hw::rcc::kCfgrSwMask) == hw::rcc::kCfgrSwPll; }),
      -1);
}
