// The peripheral drivers of board/stm32g474/target/peripherals.cpp on the host: the parameter
// flash driver (BoardFlash), the IWDG and the TIM6 tick,
// against a model of the FLASH interface and the flash array (LTP_STM32_FAKE_REGISTERS): the
// unlock keys, page erase by bank and page number, double-word programming of erased words
// only, re-locking, and dual-bank mode; then the two-copy ParameterStore end to end through
// the driver, as main.cpp uses it.
#include <gtest/gtest.h>

#include <array>
#include <cstdint>
#include <stdexcept>
#include <unordered_map>
#include <utility>
#include <vector>

#include "fault.hpp"
#include "ltp/board/stm32g474/flash_layout.hpp"
#include "ltp/board/stm32g474/parameter_store.hpp"
#include "peripherals.hpp"
#include "registers.hpp"

namespace bs = ltp::board::stm32g474;
namespace fl = ltp::board::stm32g474::flash;
namespace hw = ltp::board::stm32g474::hw;
namespace target = ltp::board::stm32g474::target;

namespace {

struct FakeFlash {
  std::unordered_map<uintptr_t, uint32_t> regs;
  std::unordered_map<uintptr_t, uint32_t> memory;  // flash words; absent = erased
  bool locked = true;
  uint32_t key_state = 0;
  uint32_t erases = 0;
  uint32_t erased_bank = 0, erased_page = 0;
  uint32_t programs = 0;
  uint32_t pending_low_address = 0;
  bool have_low = false;
  std::vector<std::pair<uintptr_t, uint32_t>> log;  // every register write, in order

  // SPI1 with an AS5047P on it: each 16-bit frame returns the answer to the previous command.
  uint16_t angle_counts = 0;
  uint16_t diaagc = 0;
  uint16_t next_answer = 0;  // what the encoder shifts out in the next frame
  uint16_t spi_rx = 0;
  bool rxne = false;
  bool spi_dead = false;       // no clock / no encoder: RXNE never comes
  bool corrupt_angle = false;  // flip a data bit of the next angle answer (parity error)
  bool cs_low_during_frame = true;
  std::vector<uint16_t> commands;

  // ADC1's enable sequence (RM0440): calibration runs for a few polls of CR after ADCAL is set;
  // ADEN written within 4 ADC clocks after ADCAL clears (16 HCLK cycles at HCLK / 4; here: the
  // next six ADC register accesses) is dropped by the calibration logic; an accepted ADEN sets
  // ADRDY two ISR reads later.
  int adc_calibration_polls = 0;
  int adc_after_calibration = 0;
  int adc_ready_in = -1;
  int aden_writes = 0;
  int aden_dropped = 0;
  static bool is_adc(uintptr_t a) { return a >= hw::adc1::kBase && a < hw::adc1::kBase + 0x100; }

  static uintptr_t at(uint32_t offset) { return hw::flash::kBase + offset; }
  static bool in_flash(uintptr_t a) { return a >= fl::kBase && a < fl::kBase + 2 * fl::kBankBytes; }

  uint32_t read(uintptr_t a) {
    if (in_flash(a)) {
      auto it = memory.find(a);
      return it == memory.end() ? 0xFFFFFFFFu : it->second;
    }
    if (a == at(hw::flash::kCr)) return regs[a] | (locked ? hw::flash::kCrLock : 0u);
    if (a == at(hw::flash::kSr)) return regs[a] & ~hw::flash::kSrBsy;  // operations finish at once
    if (a == hw::spi1::kBase + hw::spi1::kSr) return rxne ? hw::spi1::kSrRxne : 0u;
    if (a == hw::dwt::kBase + hw::dwt::kCyccnt) return regs[a] += 5;  // the core keeps running
    if (is_adc(a)) return adc_read(a);
    return regs[a];
  }

  uint32_t adc_read(uintptr_t a) {
    if (adc_after_calibration > 0) --adc_after_calibration;
    const uintptr_t cr = hw::adc1::kBase + hw::adc1::kCr, isr = hw::adc1::kBase + hw::adc1::kIsr;
    if (a == cr && adc_calibration_polls > 0 && --adc_calibration_polls == 0) {
      regs[cr] &= ~hw::adc1::kCrAdcal;
      adc_after_calibration = 6;
    }
    if (a == isr && adc_ready_in > 0 && --adc_ready_in == 0) regs[isr] |= hw::adc1::kIsrAdrdy;
    return regs[a];
  }

  void adc_write(uintptr_t a, uint32_t v) {
    const uintptr_t cr = hw::adc1::kBase + hw::adc1::kCr, isr = hw::adc1::kBase + hw::adc1::kIsr;
    const bool window = adc_after_calibration > 0;
    if (adc_after_calibration > 0) --adc_after_calibration;
    if (a == isr) {
      regs[a] &= ~v;  // write 1 to clear
      return;
    }
    if (a == cr) {
      const uint32_t before = regs[a];
      uint32_t now = v;
      if ((v & hw::adc1::kCrAdcal) != 0 && (before & hw::adc1::kCrAdcal) == 0)
        adc_calibration_polls = 3;
      if ((v & hw::adc1::kCrAden) != 0 && (before & hw::adc1::kCrAden) == 0) {
        ++aden_writes;
        if (window || (before & hw::adc1::kCrAdcal) != 0) {
          now &= ~hw::adc1::kCrAden;  // reset by the calibration logic
          ++aden_dropped;
        } else {
          adc_ready_in = 2;
        }
      }
      regs[a] = now;
      return;
    }
    regs[a] = v;
  }

  void write(uintptr_t a, uint32_t v) {
    log.emplace_back(a, v);
    if (is_adc(a)) {
      adc_write(a, v);
      return;
    }
    if (in_flash(a)) {
      program_word(a, v);
      return;
    }
    if (a == at(hw::flash::kKeyr)) {
      key_state = (key_state == 0 && v == hw::flash::kKey1)
                      ? 1
                      : (key_state == 1 && v == hw::flash::kKey2 ? 2 : 0);
      if (key_state == 2) locked = false;
      return;
    }
    if (a == at(hw::flash::kSr)) {
      regs[a] &= ~v;  // write 1 to clear
      return;
    }
    if (a == at(hw::flash::kCr)) {
      if ((v & hw::flash::kCrLock) != 0) {
        locked = true;
        key_state = 0;
      }
      if (locked) return;  // a locked CR ignores writes
      regs[a] = v & ~hw::flash::kCrLock;
      if ((v & hw::flash::kCrStrt) != 0 && (v & hw::flash::kCrPer) != 0) erase(v);
      return;
    }
    regs[a] = v;
  }

  void erase(uint32_t cr) {
    const bool dual = (regs[at(hw::flash::kOptr)] & hw::flash::kOptrDbank) != 0;
    ASSERT_TRUE(dual);
    erased_bank = (cr & hw::flash::kCrBker) != 0 ? 2 : 1;
    erased_page = (cr & hw::flash::kCrPnbMask) >> hw::flash::kCrPnbShift;
    const uintptr_t start =
        fl::kBase + (erased_bank - 1) * fl::kBankBytes + erased_page * fl::kPageBytes;
    for (uintptr_t w = start; w < start + fl::kPageBytes; w += 4) memory.erase(w);
    ++erases;
  }

  void program_word(uintptr_t a, uint32_t v) {
    const bool pg = !locked && (regs[at(hw::flash::kCr)] & hw::flash::kCrPg) != 0;
    if (!pg) {
      regs[at(hw::flash::kSr)] |= 1u << 7;  // PGSERR: programming sequence error
      return;
    }
    if (!have_low) {
      if (a % 8 != 0) regs[at(hw::flash::kSr)] |= 1u << 5;  // PGAERR
      pending_low_address = static_cast<uint32_t>(a);
      have_low = true;
    } else {
      have_low = false;
      if (a != pending_low_address + 4u) regs[at(hw::flash::kSr)] |= 1u << 5;
    }
    if (read(a) != 0xFFFFFFFFu) {
      regs[at(hw::flash::kSr)] |= 1u << 3;  // PROGERR: target not erased
      return;
    }
    memory[a] = v;
    if (!have_low) ++programs;
  }
};

FakeFlash g_flash;

uint16_t with_parity(uint16_t frame) {
  return static_cast<uint16_t>(frame | bs::as5047p::even_parity_bit(frame));
}

uint16_t spi_frame(uint16_t command) {
  // CSn is PA4: its BSRR reset bit (20) must be the last write to it before the frame.
  bool cs_low = false;
  for (const auto& w : g_flash.log) {
    if (w.first != hw::gpio::kPortA + hw::gpio::kBsrr) continue;
    if ((w.second & (1u << 20)) != 0) cs_low = true;
    if ((w.second & (1u << 4)) != 0) cs_low = false;
  }
  if (!cs_low) g_flash.cs_low_during_frame = false;
  g_flash.commands.push_back(command);
  const uint16_t out = g_flash.next_answer;
  const uint16_t address = static_cast<uint16_t>(command & 0x3FFFu);
  uint16_t data = 0;
  if (address == bs::as5047p::kRegisterAngleCompensated) data = g_flash.angle_counts;
  if (address == bs::as5047p::kRegisterDiaagc) data = g_flash.diaagc;
  g_flash.next_answer = with_parity(static_cast<uint16_t>(data & 0x3FFFu));
  if (address == bs::as5047p::kRegisterAngleCompensated && g_flash.corrupt_angle) {
    g_flash.next_answer = static_cast<uint16_t>(g_flash.next_answer ^ 0x0001u);
  }
  return out;
}

void dual_bank() {
  g_flash.regs[FakeFlash::at(hw::flash::kOptr)] = hw::flash::kOptrDbank;
}

}  // namespace

namespace ltp::board::stm32g474::hw {
uint32_t fake_register_read(uintptr_t address) {
  return g_flash.read(address);
}
void fake_register_write(uintptr_t address, uint32_t value) {
  g_flash.write(address, value);
}
uint16_t fake_register_read16(uintptr_t address) {
  if (address == hw::spi1::kBase + hw::spi1::kDr) {
    g_flash.rxne = false;
    return g_flash.spi_rx;
  }
  return static_cast<uint16_t>(g_flash.read(address));
}
void fake_register_write16(uintptr_t address, uint16_t value) {
  if (address == hw::spi1::kBase + hw::spi1::kDr) {
    const uint16_t answer = spi_frame(value);
    if (!g_flash.spi_dead) {
      g_flash.spi_rx = answer;
      g_flash.rxne = true;
    }
    return;
  }
  g_flash.write(address, value);
}
}  // namespace ltp::board::stm32g474::hw

namespace ltp::board::stm32g474::target {
[[noreturn]] void enter_fault(FaultKind, uint32_t) {
  throw std::runtime_error("fault");
}
}  // namespace ltp::board::stm32g474::target

TEST(FlashDriver, ErasesTheParameterPageInBank2AndRelocks) {
  g_flash = FakeFlash{};
  dual_bank();
  g_flash.memory[fl::kParameterPageB + 16] = 0x12345678u;
  target::BoardFlash flash;
  ASSERT_TRUE(flash.erase_page(fl::kParameterPageB));
  EXPECT_EQ(g_flash.erases, 1u);
  EXPECT_EQ(g_flash.erased_bank, 2u);
  EXPECT_EQ(g_flash.erased_page, 127u);
  EXPECT_EQ(g_flash.read(fl::kParameterPageB + 16), 0xFFFFFFFFu);
  EXPECT_TRUE(g_flash.locked);
}

TEST(FlashDriver, RefusesPagesOutsideTheParameterPagesAndSingleBankMode) {
  g_flash = FakeFlash{};
  dual_bank();
  target::BoardFlash flash;
  EXPECT_FALSE(flash.erase_page(fl::kBase));  // the code
  EXPECT_FALSE(flash.erase_page(fl::kParameterPageA - fl::kPageBytes));
  EXPECT_FALSE(flash.erase_page(fl::kParameterPageA + 8));  // not a page start
  EXPECT_FALSE(flash.program_double_word(fl::kBase, 0));
  EXPECT_FALSE(flash.program_double_word(fl::kParameterPageA + 4, 0));  // not double-word aligned
  EXPECT_EQ(g_flash.erases, 0u);
  EXPECT_EQ(g_flash.programs, 0u);
  g_flash.regs[FakeFlash::at(hw::flash::kOptr)] = 0;  // single bank: 4 KiB pages, other numbering
  EXPECT_FALSE(flash.erase_page(fl::kParameterPageA));
  EXPECT_FALSE(flash.program_double_word(fl::kParameterPageA, 0));
  EXPECT_EQ(g_flash.erases, 0u);
}

TEST(FlashDriver, ProgramsADoubleWordAndReportsAWordThatWasNotErased) {
  g_flash = FakeFlash{};
  dual_bank();
  target::BoardFlash flash;
  ASSERT_TRUE(flash.program_double_word(fl::kParameterPageA + 8, 0x1122334455667788ull));
  EXPECT_EQ(g_flash.read(fl::kParameterPageA + 8), 0x55667788u);
  EXPECT_EQ(g_flash.read(fl::kParameterPageA + 12), 0x11223344u);
  EXPECT_TRUE(g_flash.locked);
  uint8_t bytes[8] = {};
  flash.read(fl::kParameterPageA + 8, bytes, 8);
  EXPECT_EQ(bytes[0], 0x88);
  EXPECT_EQ(bytes[7], 0x11);
  EXPECT_FALSE(flash.program_double_word(fl::kParameterPageA + 8, 0));  // PROGERR
  // The error flags were cleared for the next operation, which succeeds.
  EXPECT_TRUE(flash.program_double_word(fl::kParameterPageA + 16, 42));
}

TEST(FlashDriver, TwoCopyStoreEndToEndThroughTheDriver) {
  g_flash = FakeFlash{};
  dual_bank();
  target::BoardFlash flash;
  bs::ParameterStore<target::BoardFlash> store(flash, target::parameter_page_a(),
                                               target::parameter_page_b(), 0x0201);
  std::array<uint8_t, 300> block{};
  EXPECT_EQ(store.load(block.data(), static_cast<uint16_t>(block.size())),
            bs::LoadStatus::kNoValidCopy);
  for (uint32_t round = 0; round < 5; ++round) {
    for (uint32_t i = 0; i < block.size(); ++i) block[i] = static_cast<uint8_t>(i * 7 + round);
    ASSERT_EQ(store.save(block.data(), static_cast<uint16_t>(block.size())), bs::SaveStatus::kSaved)
        << round;
    bs::ParameterStore<target::BoardFlash> reboot(flash, target::parameter_page_a(),
                                                  target::parameter_page_b(), 0x0201);
    std::array<uint8_t, 300> loaded{};
    ASSERT_EQ(reboot.load(loaded.data(), static_cast<uint16_t>(loaded.size())),
              bs::LoadStatus::kLoaded);
    EXPECT_EQ(loaded, block) << round;
    EXPECT_EQ(reboot.generation(), round);
  }
  EXPECT_EQ(g_flash.erases, 5u);
  // Saves alternate: the last one (generation 4) went to page A (generations 0, 2, 4).
  EXPECT_EQ(g_flash.erased_page, 126u);
}

// IWDG (RM0440): start key first (it also starts the LSI), then the access key, prescaler and
// reload, wait for the update, then the first refresh.
// issue 16's board audit: ADEN set right after calibration is dropped by the ADC (RM0440); the
// driver must set it again until ADRDY, else every current read fails on a real board.
TEST(PeripheralDriver, TheAdcIsEnabledAfterCalibrationThoughItsFirstAdenIsDropped) {
  g_flash = FakeFlash{};
  target::adc_init();
  const uintptr_t cr = hw::adc1::kBase + hw::adc1::kCr, isr = hw::adc1::kBase + hw::adc1::kIsr;
  EXPECT_EQ(g_flash.regs[cr] & hw::adc1::kCrAdcal, 0u);  // calibration finished
  EXPECT_GE(g_flash.aden_dropped, 1);                    // the model dropped the first ADEN
  EXPECT_NE(g_flash.regs[cr] & hw::adc1::kCrAden, 0u);   // and the driver set it again
  EXPECT_NE(g_flash.regs[isr] & hw::adc1::kIsrAdrdy, 0u);
  EXPECT_EQ(g_flash.aden_writes, g_flash.aden_dropped + 1);
}

TEST(PeripheralDriver, WatchdogStartSequence) {
  g_flash = FakeFlash{};
  bs::IwdgConfig config;
  ASSERT_TRUE(bs::iwdg_for_timeout(100'000, config));
  target::watchdog_start(config);
  const uintptr_t kr = hw::iwdg::kBase + hw::iwdg::kKr;
  std::vector<std::pair<uintptr_t, uint32_t>> want = {
      {kr, hw::iwdg::kKeyStart},
      {kr, hw::iwdg::kKeyAccess},
      {hw::iwdg::kBase + hw::iwdg::kPr, config.prescaler_code},
      {hw::iwdg::kBase + hw::iwdg::kRlr, config.reload},
      {kr, hw::iwdg::kKeyReload}};
  EXPECT_EQ(g_flash.log, want);
  g_flash.log.clear();
  target::watchdog_refresh();
  ASSERT_EQ(g_flash.log.size(), 1u);
  EXPECT_EQ(g_flash.log[0].second, hw::iwdg::kKeyReload);
}

// TIM6: divider loaded by an update event before the counter starts, interrupt on overflow
// only, enabled in the NVIC at the tick's priority.
TEST(PeripheralDriver, TickTimerStartsAtTheExactRate) {
  g_flash = FakeFlash{};
  bs::TimerDivider divider;
  ASSERT_TRUE(bs::timer_divider_for_rate(170'000'000, 4'000, divider));
  target::tick_timer_start(divider);
  const auto& r = g_flash.regs;
  EXPECT_EQ(r.at(hw::tim6::kBase + hw::tim6::kPsc), divider.prescaler);
  EXPECT_EQ(r.at(hw::tim6::kBase + hw::tim6::kArr), divider.auto_reload);
  EXPECT_EQ((divider.prescaler + 1u) * (divider.auto_reload + 1u), 170'000'000u / 4'000u);
  EXPECT_EQ(r.at(hw::tim6::kBase + hw::tim6::kDier), hw::tim6::kDierUie);
  const uint32_t cr1 = r.at(hw::tim6::kBase + hw::tim6::kCr1);
  EXPECT_NE(cr1 & hw::tim6::kCr1Cen, 0u);
  EXPECT_NE(cr1 & hw::tim6::kCr1Urs, 0u);
  int update = -1, enable = -1;
  for (size_t i = 0; i < g_flash.log.size(); ++i) {
    if (g_flash.log[i].first == hw::tim6::kBase + hw::tim6::kEgr && update < 0)
      update = static_cast<int>(i);
    if (g_flash.log[i].first == hw::tim6::kBase + hw::tim6::kCr1 &&
        (g_flash.log[i].second & hw::tim6::kCr1Cen) != 0) {
      enable = static_cast<int>(i);
    }
  }
  ASSERT_GE(update, 0);
  EXPECT_LT(update, enable);
  EXPECT_NE(r.at(hw::nvic::kIser + 4 * (hw::irq::kTim6Dac / 32)) & (1u << (hw::irq::kTim6Dac % 32)),
            0u);
}

// The AS5047P on SPI1: mode 1, 16-bit frames, CSn low around each frame; the angle comes
// back in the second frame of a read, the diagnostics of the previous read in the first.
TEST(PeripheralDriver, EncoderReadsAngleAndDiagnosticsOneFrameLate) {
  g_flash = FakeFlash{};
  target::encoder_init();
  const uint32_t cr1 = g_flash.regs[hw::spi1::kBase + hw::spi1::kCr1];
  EXPECT_NE(cr1 & hw::spi1::kCr1Mstr, 0u);
  EXPECT_NE(cr1 & hw::spi1::kCr1Cpha, 0u);
  EXPECT_EQ(cr1 & hw::spi1::kCr1Cpol, 0u);
  EXPECT_EQ((cr1 >> hw::spi1::kCr1BrShift) & 0x7u, 4u);  // 170 MHz / 32 = 5.3 MHz <= 10 MHz
  EXPECT_NE(cr1 & hw::spi1::kCr1Spe, 0u);
  EXPECT_EQ((g_flash.regs[hw::spi1::kBase + hw::spi1::kCr2] >> hw::spi1::kCr2DsShift) & 0xFu, 15u);

  g_flash.angle_counts = 0x1234;
  g_flash.diaagc = bs::as5047p::kDiaLoopFinished;
  const target::EncoderSample first = target::encoder_read();
  EXPECT_TRUE(first.angle_valid);
  EXPECT_EQ(first.angle_counts, 0x1234u);
  const target::EncoderSample second = target::encoder_read();
  EXPECT_TRUE(second.diagnostics_valid);
  EXPECT_EQ(second.diaagc, bs::as5047p::kDiaLoopFinished);
  EXPECT_TRUE(bs::as5047p::diagnostics_healthy(second.diaagc));
  ASSERT_EQ(g_flash.commands.size(), 4u);
  EXPECT_EQ(g_flash.commands[0], bs::as5047p::read_command(bs::as5047p::kRegisterAngleCompensated));
  EXPECT_EQ(g_flash.commands[1], bs::as5047p::read_command(bs::as5047p::kRegisterDiaagc));
  EXPECT_TRUE(g_flash.cs_low_during_frame);
  // CSn is high again after the transfer.
  EXPECT_NE(g_flash.log.back().second & (1u << 4), 0u);
}

TEST(PeripheralDriver, EncoderParityErrorAndDeadBusAreReportedNotHidden) {
  g_flash = FakeFlash{};
  target::encoder_init();
  g_flash.angle_counts = 100;
  g_flash.corrupt_angle = true;
  EXPECT_FALSE(target::encoder_read().angle_valid);
  g_flash.corrupt_angle = false;
  EXPECT_TRUE(target::encoder_read().angle_valid);
  g_flash.spi_dead = true;  // RXNE never comes: bounded wait, invalid sample, CSn released
  const target::EncoderSample dead = target::encoder_read();
  EXPECT_FALSE(dead.angle_valid);
  EXPECT_FALSE(dead.diagnostics_valid);
  EXPECT_NE(g_flash.log.back().second & (1u << 4), 0u);
}
