#include "peripherals.hpp"

#include "board_config.hpp"
#include "clock.hpp"
#include "gpio.hpp"
#include "ltp/board/stm32g474/flash_layout.hpp"
#include "nvic.hpp"
#include "registers.hpp"

namespace ltp::board::stm32g474::target {

namespace {

// A poll that never sees its flag: a hardware fault; the caller reports it, never hangs.
constexpr uint32_t kSpiPolls = 1'000;  // a 16-bit frame at 5.3 MHz takes ~520 core clocks
constexpr uint32_t kAdcPolls = 2'000;  // a conversion takes ~100 core clocks

// AS5047P: CSn high time >= 350 ns between frames, and 350 ns from CSn low to the first edge.
constexpr uint32_t kCsDelayCycles = kSysclkHz / 1'000'000 * 350 / 1000 + 1;

decltype(auto) spi_dr16() {
  return hw::reg16(hw::spi1::kBase, hw::spi1::kDr);
}

bool spi_frame(uint16_t command, uint16_t& response) {
  gpio_write(kEncoderCs, false);
  delay_cycles(kCsDelayCycles);
  spi_dr16() = command;
  bool done = false;
  for (uint32_t i = 0; i < kSpiPolls && !done; ++i)
    done = (hw::reg(hw::spi1::kBase, hw::spi1::kSr) & hw::spi1::kSrRxne) != 0;
  if (done) response = static_cast<uint16_t>(spi_dr16());
  for (uint32_t i = 0;
       i < kSpiPolls && (hw::reg(hw::spi1::kBase, hw::spi1::kSr) & hw::spi1::kSrBsy) != 0; ++i) {
  }
  gpio_write(kEncoderCs, true);
  delay_cycles(kCsDelayCycles);
  return done;
}

}  // namespace

void encoder_init() {
  hw::reg(hw::rcc::kBase, hw::rcc::kAhb2enr) |= hw::rcc::kAhb2GpioA;
  hw::reg(hw::rcc::kBase, hw::rcc::kApb2enr) |= hw::rcc::kApb2Spi1;
  hw::read_back(hw::rcc::kBase, hw::rcc::kApb2enr);
  gpio_output(kEncoderCs, true);
  gpio_alternate(kSpiSck, true);
  gpio_alternate(kSpiMiso, true);
  gpio_alternate(kSpiMosi, true);
  // 16-bit frames (DS = 15), RXNE on a whole frame (FRXTH = 0).
  hw::reg(hw::spi1::kBase, hw::spi1::kCr2) = 15u << hw::spi1::kCr2DsShift;
  // Master, mode 1 (CPOL 0, CPHA 1), f_PCLK2 / 32 = 5.3 MHz (BR = 4; the AS5047P takes 10),
  // software slave select (the CS pin is a GPIO).
  hw::reg(hw::spi1::kBase, hw::spi1::kCr1) = hw::spi1::kCr1Mstr | hw::spi1::kCr1Cpha |
                                             (4u << hw::spi1::kCr1BrShift) | hw::spi1::kCr1Ssm |
                                             hw::spi1::kCr1Ssi;
  hw::reg(hw::spi1::kBase, hw::spi1::kCr1) |= hw::spi1::kCr1Spe;
}

EncoderSample encoder_read() {
  EncoderSample sample;
  uint16_t first = 0;
  uint16_t second = 0;
  const bool ok_first = spi_frame(as5047p::read_command(as5047p::kRegisterAngleCompensated), first);
  const bool ok_second = spi_frame(as5047p::read_command(as5047p::kRegisterDiaagc), second);
  const as5047p::Response diagnostics = as5047p::decode_response(first);
  const as5047p::Response angle = as5047p::decode_response(second);
  sample.diaagc = diagnostics.data;
  sample.diagnostics_valid = ok_first && diagnostics.status == as5047p::FrameStatus::kOk;
  sample.angle_counts = angle.data;
  sample.angle_valid = ok_second && angle.status == as5047p::FrameStatus::kOk;
  return sample;
}

void adc_init() {
  hw::reg(hw::rcc::kBase, hw::rcc::kAhb2enr) |= hw::rcc::kAhb2Adc12 | hw::rcc::kAhb2GpioA;
  hw::read_back(hw::rcc::kBase, hw::rcc::kAhb2enr);
  gpio_mode(kCurrentSense, hw::gpio::kModeAnalog);
  // Kernel clock selection SYSCLK (CCIPR ADC12SEL = 10), and the conversion clock synchronous
  // from HCLK / 4 = 42.5 MHz (CKMODE = 11; the ADC takes up to 60 MHz).
  auto&& ccipr = hw::reg(hw::rcc::kBase, hw::rcc::kCcipr);
  ccipr = (ccipr & ~(0x3u << hw::rcc::kCciprAdc12SelShift)) |
          (hw::rcc::kAdc12SelSysclk << hw::rcc::kCciprAdc12SelShift);
  hw::reg(hw::adc1::kCommon, hw::adc1::kCommonCcr) = 0x3u << hw::adc1::kCcrCkmodeShift;
  auto&& cr = hw::reg(hw::adc1::kBase, hw::adc1::kCr);
  cr &= ~hw::adc1::kCrDeeppwd;
  cr |= hw::adc1::kCrAdvregen;
  delay_cycles(kSysclkHz / 1'000'000 * 20);  // regulator start-up, t_ADCVREG_STUP = 20 us
  cr |= hw::adc1::kCrAdcal;                  // single-ended calibration
  for (uint32_t i = 0; i < 1'000'000 && (cr & hw::adc1::kCrAdcal) != 0; ++i) {
  }
  // ADEN written less than 4 ADC clocks after ADCAL clears is reset by the calibration logic
  // (RM0440, ADC on-off control; ST's HAL sets it again until ADRDY): set it until the ADC
  // reports ready, not once.
  hw::reg(hw::adc1::kBase, hw::adc1::kIsr) = hw::adc1::kIsrAdrdy;
  for (uint32_t i = 0;
       i < 1'000'000 && (hw::reg(hw::adc1::kBase, hw::adc1::kIsr) & hw::adc1::kIsrAdrdy) == 0;
       ++i) {
    if ((cr & hw::adc1::kCrAden) == 0) cr |= hw::adc1::kCrAden;
  }
  // One conversion of the current channel; overrun keeps the newest sample.
  hw::reg(hw::adc1::kBase, hw::adc1::kCfgr) |= hw::adc1::kCfgrOvrmod;  // other fields: reset values
  hw::reg(hw::adc1::kBase, hw::adc1::kSqr1) = kCurrentSenseChannel << hw::adc1::kSqr1Sq1Shift;
  // Channel 1 sampling time 12.5 ADC clocks (SMP1 = 010, bits 5:3): 0.3 us, enough for the
  // low-impedance output of a current-sense amplifier.
  hw::reg(hw::adc1::kBase, hw::adc1::kSmpr1) = 0x2u << (3 * kCurrentSenseChannel);
}

bool adc_read(uint16_t& raw) {
  hw::reg(hw::adc1::kBase, hw::adc1::kCr) |= hw::adc1::kCrAdstart;
  for (uint32_t i = 0; i < kAdcPolls; ++i) {
    if ((hw::reg(hw::adc1::kBase, hw::adc1::kIsr) & hw::adc1::kIsrEoc) != 0) {
      raw = static_cast<uint16_t>(hw::reg(hw::adc1::kBase, hw::adc1::kDr) &
                                  0x0FFFu);  // read clears EOC
      return true;
    }
  }
  return false;
}

void tick_timer_start(const TimerDivider& divider) {
  hw::reg(hw::rcc::kBase, hw::rcc::kApb1enr1) |= hw::rcc::kApb1Tim6;
  hw::read_back(hw::rcc::kBase, hw::rcc::kApb1enr1);
  hw::reg(hw::tim6::kBase, hw::tim6::kPsc) = divider.prescaler;
  hw::reg(hw::tim6::kBase, hw::tim6::kArr) = divider.auto_reload;
  hw::reg(hw::tim6::kBase, hw::tim6::kCr1) = hw::tim6::kCr1Urs | hw::tim6::kCr1Arpe;
  hw::reg(hw::tim6::kBase, hw::tim6::kEgr) = hw::tim6::kEgrUg;  // load PSC and ARR now
  hw::reg(hw::tim6::kBase, hw::tim6::kSr) = 0;
  hw::reg(hw::tim6::kBase, hw::tim6::kDier) = hw::tim6::kDierUie;
  nvic_enable(hw::irq::kTim6Dac, kPriorityTick);
  hw::reg(hw::tim6::kBase, hw::tim6::kCr1) |= hw::tim6::kCr1Cen;
}

void watchdog_start(const IwdgConfig& config) {
  hw::reg(hw::iwdg::kBase, hw::iwdg::kKr) = hw::iwdg::kKeyStart;  // starts the LSI too
  hw::reg(hw::iwdg::kBase, hw::iwdg::kKr) = hw::iwdg::kKeyAccess;
  hw::reg(hw::iwdg::kBase, hw::iwdg::kPr) = config.prescaler_code;
  hw::reg(hw::iwdg::kBase, hw::iwdg::kRlr) = config.reload;
  for (uint32_t i = 0;
       i < 1'000'000 && (hw::reg(hw::iwdg::kBase, hw::iwdg::kSr) & hw::iwdg::kSrBusy) != 0; ++i) {
  }
  hw::reg(hw::iwdg::kBase, hw::iwdg::kKr) = hw::iwdg::kKeyReload;
}

void watchdog_refresh() {
  hw::reg(hw::iwdg::kBase, hw::iwdg::kKr) = hw::iwdg::kKeyReload;
}

// ---- flash ------------------------------------------------------------------------------------

namespace {

constexpr uint32_t kAcrDcrst = 1u << 12;
constexpr uint32_t kFlashPolls = 10'000'000;  // page erase: 22 ms typical, 40 ms max at 170 MHz

bool flash_wait_idle() {
  for (uint32_t i = 0; i < kFlashPolls; ++i) {
    if ((hw::reg(hw::flash::kBase, hw::flash::kSr) & hw::flash::kSrBsy) == 0) return true;
  }
  return false;
}

bool flash_unlock() {
  auto&& cr = hw::reg(hw::flash::kBase, hw::flash::kCr);
  if ((cr & hw::flash::kCrLock) != 0) {
    hw::reg(hw::flash::kBase, hw::flash::kKeyr) = hw::flash::kKey1;
    hw::reg(hw::flash::kBase, hw::flash::kKeyr) = hw::flash::kKey2;
  }
  hw::reg(hw::flash::kBase, hw::flash::kSr) =
      hw::flash::kSrErrors | hw::flash::kSrEop;  // stale flags
  return (cr & hw::flash::kCrLock) == 0;
}

void flash_lock() {
  hw::reg(hw::flash::kBase, hw::flash::kCr) = hw::flash::kCrLock;
}

bool flash_finish(uint32_t operation_bit) {
  const bool idle = flash_wait_idle();
  const uint32_t sr = hw::reg(hw::flash::kBase, hw::flash::kSr);
  hw::reg(hw::flash::kBase, hw::flash::kSr) = sr & (hw::flash::kSrErrors | hw::flash::kSrEop);
  hw::reg(hw::flash::kBase, hw::flash::kCr) &= ~operation_bit;
  return idle && (sr & hw::flash::kSrErrors) == 0;
}

// The pages are flash_layout.hpp's; the linker script reserves the same two (its PARAMS
// region), which ctest board.stm32g474.image_size checks from the image's symbols.
bool in_parameter_pages(uint32_t address, uint32_t bytes) {
  return address >= flash::kParameterPageA && bytes <= 2 * BoardFlash::kPageBytes &&
         address - flash::kParameterPageA <= 2 * BoardFlash::kPageBytes - bytes;
}

}  // namespace

uint32_t parameter_page_a() {
  return flash::kParameterPageA;
}
uint32_t parameter_page_b() {
  return flash::kParameterPageB;
}

bool BoardFlash::erase_page(uint32_t page_address) {
  // Only the parameter pages, only in dual-bank mode (2 KiB pages, bank 2 != code bank).
  if (!in_parameter_pages(page_address, kPageBytes) || page_address % kPageBytes != 0) return false;
  if ((hw::reg(hw::flash::kBase, hw::flash::kOptr) & hw::flash::kOptrDbank) == 0) return false;
  if (!flash_wait_idle() || !flash_unlock()) return false;
  flash::PageAddress where;
  if (!flash::page_of(page_address, where)) return false;
  const uint32_t bank_bit = where.bank == 2 ? hw::flash::kCrBker : 0u;
  hw::reg(hw::flash::kBase, hw::flash::kCr) =
      hw::flash::kCrPer | bank_bit | (where.page << hw::flash::kCrPnbShift);
  hw::reg(hw::flash::kBase, hw::flash::kCr) |= hw::flash::kCrStrt;
  const bool ok = flash_finish(hw::flash::kCrPer | hw::flash::kCrBker | hw::flash::kCrPnbMask);
  // The data cache may hold the page's old contents: reset it (RM0440, flash data cache).
  auto&& acr = hw::reg(hw::flash::kBase, hw::flash::kAcr);
  acr &= ~hw::flash::kAcrDcen;
  acr |= kAcrDcrst;
  acr &= ~kAcrDcrst;
  acr |= hw::flash::kAcrDcen;
  flash_lock();
  return ok;
}

bool BoardFlash::program_double_word(uint32_t address, uint64_t value) {
  if (!in_parameter_pages(address, 8) || address % 8 != 0) return false;
  if ((hw::reg(hw::flash::kBase, hw::flash::kOptr) & hw::flash::kOptrDbank) == 0) return false;
  if (!flash_wait_idle() || !flash_unlock()) return false;
  hw::reg(hw::flash::kBase, hw::flash::kCr) = hw::flash::kCrPg;
  // Two 32-bit writes, low word first, start the programming of the double word.
  hw::reg(address, 0) = static_cast<uint32_t>(value);
  hw::reg(address, 4) = static_cast<uint32_t>(value >> 32);
  const bool ok = flash_finish(hw::flash::kCrPg);
  flash_lock();
  return ok;
}

void BoardFlash::read(uint32_t address, uint8_t* out, uint32_t bytes) const {
  if (!in_parameter_pages(address, bytes)) {
    for (uint32_t i = 0; i < bytes; ++i) out[i] = 0xFF;  // outside: reads as erased, never valid
    return;
  }
  // Word reads (one ECC check per double word either way), bytes taken little-endian.
  for (uint32_t i = 0; i < bytes; ++i) {
    const uint32_t at = address + i;
    out[i] = static_cast<uint8_t>(hw::read(at & ~3u) >> (8 * (at & 3u)));
  }
}

}  // namespace ltp::board::stm32g474::target
