// STM32G474 registers used by this board, written from the reference manual RM0440 (memory
// map 2.2.2, and each peripheral's register map) and the ARMv7-M Architecture Reference
// Manual for the core's system registers. Only what the drivers use; no vendor header.
//
// Access goes through reg(base, offset), a volatile 32-bit reference; each driver keeps its
// accesses in small functions so the logic around them stays testable on the host.
#pragma once

#include <cstdint>

namespace ltp::board::stm32g474::hw {

#if defined(LTP_STM32_FAKE_REGISTERS)
// Host tests of the drivers (tests/board/fdcan_driver_test.cpp): every register access goes
// to a model of the peripherals the test provides, which sees each read and write (write-1-
// to-clear flags, FIFO indices that advance on acknowledge, ...). The driver code is the same;
// it only binds register references with auto&&.
uint32_t fake_register_read(uintptr_t address);
void fake_register_write(uintptr_t address, uint32_t value);

class RegisterRef {
 public:
  explicit RegisterRef(uintptr_t address) : address_(address) {}
  operator uint32_t() const {
    return fake_register_read(address_);
  }  // NOLINT: a register reads as its value
  RegisterRef& operator=(uint32_t value) {
    fake_register_write(address_, value);
    return *this;
  }
  RegisterRef& operator|=(uint32_t bits) { return *this = fake_register_read(address_) | bits; }
  RegisterRef& operator&=(uint32_t bits) { return *this = fake_register_read(address_) & bits; }

 private:
  uintptr_t address_;
};

inline RegisterRef reg(uintptr_t base, uint32_t offset) {
  return RegisterRef(base + offset);
}

// 16-bit accesses (SPI_DR with 16-bit frames) reach the model as their own kind of access.
uint16_t fake_register_read16(uintptr_t address);
void fake_register_write16(uintptr_t address, uint16_t value);
class RegisterRef16 {
 public:
  explicit RegisterRef16(uintptr_t address) : address_(address) {}
  operator uint16_t() const {
    return fake_register_read16(address_);
  }  // NOLINT: reads as its value
  RegisterRef16& operator=(uint16_t value) {
    fake_register_write16(address_, value);
    return *this;
  }

 private:
  uintptr_t address_;
};
inline RegisterRef16 reg16(uintptr_t base, uint32_t offset) {
  return RegisterRef16(base + offset);
}
#else
inline volatile uint32_t& reg(uintptr_t base, uint32_t offset) {
  return *reinterpret_cast<volatile uint32_t*>(base + offset);
}
// A 16-bit access: SPI_DR with 16-bit frames must be written and read as a half-word (a
// 32-bit access would queue two frames in the FIFO).
inline volatile uint16_t& reg16(uintptr_t base, uint32_t offset) {
  return *reinterpret_cast<volatile uint16_t*>(base + offset);
}
#endif

// A 32-bit read of any address (a register, or flash memory).
inline uint32_t read(uintptr_t address) {
  return reg(address, 0);
}

// One read of a register whose value is not needed: after enabling a peripheral's clock, a
// read back makes sure the enable has reached the bus before the peripheral is touched.
inline void read_back(uintptr_t base, uint32_t offset) {
  const uint32_t value = reg(base, offset);
  asm volatile("" : : "r"(value));
}

// ---- core (ARMv7-M) ----------------------------------------------------------------------
namespace scb {
inline constexpr uintptr_t kBase = 0xE000ED00;
inline constexpr uint32_t kVtor = 0x08;
inline constexpr uint32_t kAircr = 0x0C;
inline constexpr uint32_t kCcr = 0x14;
inline constexpr uint32_t kShcsr = 0x24;
inline constexpr uint32_t kCpacr = 0x88;
inline constexpr uint32_t kAircrVectKey = 0x05FAu << 16;
inline constexpr uint32_t kAircrSysResetReq = 1u << 2;
inline constexpr uint32_t kAircrPriGroupShift = 8;
inline constexpr uint32_t kCcrDiv0Trap = 1u << 4;
inline constexpr uint32_t kCcrUnalignTrap = 1u << 3;
inline constexpr uint32_t kShcsrUsgFaultEna = 1u << 18;
inline constexpr uint32_t kShcsrBusFaultEna = 1u << 17;
inline constexpr uint32_t kShcsrMemFaultEna = 1u << 16;
}  // namespace scb

namespace nvic {
inline constexpr uintptr_t kIser = 0xE000E100;  // set-enable, one bit per IRQ, 32 per word
inline constexpr uintptr_t kIcpr = 0xE000E280;  // clear-pending
inline constexpr uintptr_t kIpr = 0xE000E400;   // priority, one byte per IRQ
inline constexpr uint32_t kPriorityBits = 4;    // the G4 implements the upper 4 bits
}  // namespace nvic

namespace dwt {
inline constexpr uintptr_t kDemcr = 0xE000EDFC;
inline constexpr uint32_t kDemcrTrcEna = 1u << 24;
inline constexpr uintptr_t kBase = 0xE0001000;
inline constexpr uint32_t kCtrl = 0x00;
inline constexpr uint32_t kCyccnt = 0x04;
inline constexpr uint32_t kCtrlCycCntEna = 1u << 0;
}  // namespace dwt

// Interrupt numbers (RM0440, vector table of the NVIC chapter).
namespace irq {
inline constexpr uint32_t kFdcan1It0 = 21;
inline constexpr uint32_t kFdcan1It1 = 22;
inline constexpr uint32_t kTim6Dac = 54;
inline constexpr uint32_t kCount = 102;
}  // namespace irq

// ---- RCC ----------------------------------------------------------------------
namespace rcc {
inline constexpr uintptr_t kBase = 0x40021000;
inline constexpr uint32_t kCr = 0x00;
inline constexpr uint32_t kCfgr = 0x08;
inline constexpr uint32_t kPllcfgr = 0x0C;
inline constexpr uint32_t kAhb1enr = 0x48;
inline constexpr uint32_t kAhb2enr = 0x4C;
inline constexpr uint32_t kApb1enr1 = 0x58;
inline constexpr uint32_t kApb2enr = 0x60;
inline constexpr uint32_t kCcipr = 0x88;
inline constexpr uint32_t kCsr = 0x94;

inline constexpr uint32_t kCrHsiOn = 1u << 8;
inline constexpr uint32_t kCrHsiRdy = 1u << 10;
inline constexpr uint32_t kCrHseOn = 1u << 16;
inline constexpr uint32_t kCrHseRdy = 1u << 17;
inline constexpr uint32_t kCrHseByp = 1u << 18;
inline constexpr uint32_t kCrCssOn = 1u << 19;
inline constexpr uint32_t kCrPllOn = 1u << 24;
inline constexpr uint32_t kCrPllRdy = 1u << 25;

inline constexpr uint32_t kCfgrSwMask = 0x3u;  // SW 1:0
inline constexpr uint32_t kCfgrSwPll = 0x3u;
inline constexpr uint32_t kCfgrSwsShift = 2;          // SWS 3:2
inline constexpr uint32_t kCfgrHpreMask = 0xFu << 4;  // HPRE 7:4
inline constexpr uint32_t kCfgrHpreDiv2 = 0x8u << 4;
inline constexpr uint32_t kCfgrPpre1Mask = 0x7u << 8;
inline constexpr uint32_t kCfgrPpre2Mask = 0x7u << 11;

// RCC_PLLCFGR fields: clock_config.hpp's pllcfgr_register() (host-tested) builds the image.

inline constexpr uint32_t kAhb2GpioA = 1u << 0;
inline constexpr uint32_t kAhb2GpioB = 1u << 1;
inline constexpr uint32_t kAhb2GpioC = 1u << 2;
inline constexpr uint32_t kAhb2Adc12 = 1u << 13;
inline constexpr uint32_t kApb1Tim6 = 1u << 4;
inline constexpr uint32_t kApb1Fdcan = 1u << 25;
inline constexpr uint32_t kApb1Pwr = 1u << 28;
inline constexpr uint32_t kApb2Spi1 = 1u << 12;

inline constexpr uint32_t kCciprFdcanSelShift = 24;  // FDCANSEL 25:24
inline constexpr uint32_t kFdcanSelPclk1 = 0x2u;
inline constexpr uint32_t kCciprAdc12SelShift = 28;  // ADC12SEL 29:28
inline constexpr uint32_t kAdc12SelSysclk = 0x2u;

inline constexpr uint32_t kCsrLsiOn = 1u << 0;
inline constexpr uint32_t kCsrLsiRdy = 1u << 1;
inline constexpr uint32_t kCsrRmvf = 1u << 23;
inline constexpr uint32_t kCsrIwdgRstf = 1u << 29;
}  // namespace rcc

// ---- PWR ----------------------------------------------------------------------
namespace pwr {
inline constexpr uintptr_t kBase = 0x40007000;
inline constexpr uint32_t kCr1 = 0x00;
inline constexpr uint32_t kSr2 = 0x14;
inline constexpr uint32_t kCr5 = 0x80;
inline constexpr uint32_t kCr1VosMask = 0x3u << 9;  // VOS 10:9
inline constexpr uint32_t kCr1VosRange1 = 0x1u << 9;
inline constexpr uint32_t kSr2Vosf = 1u << 10;
inline constexpr uint32_t kCr5R1Mode = 1u << 8;  // 1: range 1 normal, 0: range 1 boost
}  // namespace pwr

// ---- FLASH --------------------------------------------------------------------
namespace flash {
inline constexpr uintptr_t kBase = 0x40022000;
inline constexpr uint32_t kAcr = 0x00;
inline constexpr uint32_t kKeyr = 0x08;
inline constexpr uint32_t kSr = 0x10;
inline constexpr uint32_t kCr = 0x14;
inline constexpr uint32_t kEccr = 0x18;
inline constexpr uint32_t kOptr = 0x20;
inline constexpr uint32_t kKey1 = 0x45670123u;
inline constexpr uint32_t kKey2 = 0xCDEF89ABu;

inline constexpr uint32_t kAcrLatencyMask = 0xFu;
inline constexpr uint32_t kAcrPrften = 1u << 8;
inline constexpr uint32_t kAcrIcen = 1u << 9;
inline constexpr uint32_t kAcrDcen = 1u << 10;

inline constexpr uint32_t kSrEop = 1u << 0;
inline constexpr uint32_t kSrErrors = (1u << 1) | (1u << 3) | (1u << 4) | (1u << 5) | (1u << 6) |
                                      (1u << 7) | (1u << 8) | (1u << 9) | (1u << 14) | (1u << 15);
inline constexpr uint32_t kSrBsy = 1u << 16;

inline constexpr uint32_t kCrPg = 1u << 0;
inline constexpr uint32_t kCrPer = 1u << 1;
inline constexpr uint32_t kCrPnbShift = 3;  // PNB 9:3, page number within the bank
inline constexpr uint32_t kCrPnbMask = 0x7Fu << 3;
inline constexpr uint32_t kCrBker = 1u << 11;  // 1: bank 2
inline constexpr uint32_t kCrStrt = 1u << 16;
inline constexpr uint32_t kCrLock = 1u << 31;

inline constexpr uint32_t kOptrDbank = 1u << 22;  // 1: dual bank, 2 KiB pages

// Bank and page layout: ltp/board/stm32g474/flash_layout.hpp (host-tested).
}  // namespace flash

// ---- GPIO ---------------------------------------------------------------------
namespace gpio {
inline constexpr uintptr_t kPortA = 0x48000000;
inline constexpr uintptr_t kPortB = 0x48000400;
inline constexpr uintptr_t kPortC = 0x48000800;
inline constexpr uint32_t kModer = 0x00;
inline constexpr uint32_t kOtyper = 0x04;
inline constexpr uint32_t kOspeedr = 0x08;
inline constexpr uint32_t kPupdr = 0x0C;
inline constexpr uint32_t kIdr = 0x10;
inline constexpr uint32_t kBsrr = 0x18;
inline constexpr uint32_t kAfrl = 0x20;
inline constexpr uint32_t kAfrh = 0x24;
inline constexpr uint32_t kModeInput = 0;
inline constexpr uint32_t kModeOutput = 1;
inline constexpr uint32_t kModeAlternate = 2;
inline constexpr uint32_t kModeAnalog = 3;
}  // namespace gpio

// ---- TIM6 basic timer --------------------------------------------------------
namespace tim6 {
inline constexpr uintptr_t kBase = 0x40001000;
inline constexpr uint32_t kCr1 = 0x00;
inline constexpr uint32_t kDier = 0x0C;
inline constexpr uint32_t kSr = 0x10;
inline constexpr uint32_t kEgr = 0x14;
inline constexpr uint32_t kCnt = 0x24;
inline constexpr uint32_t kPsc = 0x28;
inline constexpr uint32_t kArr = 0x2C;
inline constexpr uint32_t kCr1Cen = 1u << 0;
inline constexpr uint32_t kCr1Urs = 1u << 2;  // only counter overflow raises the interrupt
inline constexpr uint32_t kCr1Arpe = 1u << 7;
inline constexpr uint32_t kDierUie = 1u << 0;
inline constexpr uint32_t kSrUif = 1u << 0;
inline constexpr uint32_t kEgrUg = 1u << 0;
}  // namespace tim6

// ---- SPI1 --------------------------------------------------------------------
namespace spi1 {
inline constexpr uintptr_t kBase = 0x40013000;
inline constexpr uint32_t kCr1 = 0x00;
inline constexpr uint32_t kCr2 = 0x04;
inline constexpr uint32_t kSr = 0x08;
inline constexpr uint32_t kDr = 0x0C;
inline constexpr uint32_t kCr1Cpha = 1u << 0;
inline constexpr uint32_t kCr1Cpol = 1u << 1;
inline constexpr uint32_t kCr1Mstr = 1u << 2;
inline constexpr uint32_t kCr1BrShift = 3;  // BR 5:3: fPCLK / 2^(BR+1)
inline constexpr uint32_t kCr1Spe = 1u << 6;
inline constexpr uint32_t kCr1Ssi = 1u << 8;
inline constexpr uint32_t kCr1Ssm = 1u << 9;
inline constexpr uint32_t kCr2DsShift = 8;       // DS 11:8, data size - 1
inline constexpr uint32_t kCr2Frxth = 1u << 12;  // RXNE at 8 bits: off for 16-bit frames
inline constexpr uint32_t kSrRxne = 1u << 0;
inline constexpr uint32_t kSrTxe = 1u << 1;
inline constexpr uint32_t kSrBsy = 1u << 7;
}  // namespace spi1

// ---- ADC1 --------------------------------------------------------------------
namespace adc1 {
inline constexpr uintptr_t kBase = 0x50000000;
inline constexpr uintptr_t kCommon = 0x50000300;  // ADC12 common registers
inline constexpr uint32_t kIsr = 0x00;
inline constexpr uint32_t kCr = 0x08;
inline constexpr uint32_t kCfgr = 0x0C;
inline constexpr uint32_t kSmpr1 = 0x14;
inline constexpr uint32_t kSqr1 = 0x30;
inline constexpr uint32_t kDr = 0x40;
inline constexpr uint32_t kCommonCcr = 0x08;
inline constexpr uint32_t kIsrAdrdy = 1u << 0;
inline constexpr uint32_t kIsrEoc = 1u << 2;
inline constexpr uint32_t kCrAden = 1u << 0;
inline constexpr uint32_t kCrAdstart = 1u << 2;
inline constexpr uint32_t kCrAdvregen = 1u << 28;
inline constexpr uint32_t kCrDeeppwd = 1u << 29;
inline constexpr uint32_t kCrAdcal = 1u << 31;
inline constexpr uint32_t kCcrCkmodeShift = 16;  // CKMODE 17:16: 11 = HCLK / 4
inline constexpr uint32_t kSqr1Sq1Shift = 6;     // SQ1 10:6 (L 3:0 = 0: one conversion)
inline constexpr uint32_t kCrAddis = 1u << 1;
inline constexpr uint32_t kIsrEos = 1u << 3;
inline constexpr uint32_t kIsrOvr = 1u << 4;
inline constexpr uint32_t kCfgrOvrmod = 1u << 12;  // overrun: keep the newest sample
}  // namespace adc1

// ---- IWDG --------------------------------------------------------------------
namespace iwdg {
inline constexpr uintptr_t kBase = 0x40003000;
inline constexpr uint32_t kKr = 0x00;
inline constexpr uint32_t kPr = 0x04;
inline constexpr uint32_t kRlr = 0x08;
inline constexpr uint32_t kSr = 0x0C;
inline constexpr uint32_t kKeyStart = 0xCCCC;
inline constexpr uint32_t kKeyAccess = 0x5555;
inline constexpr uint32_t kKeyReload = 0xAAAA;
inline constexpr uint32_t kSrBusy = 0x7u;  // PVU, RVU, WVU
}  // namespace iwdg

// ---- FDCAN1 ------------------------------------------------------------------
namespace fdcan1 {
inline constexpr uintptr_t kBase = 0x40006400;
inline constexpr uintptr_t kMessageRam = 0x4000A400;  // SRAMCAN, FDCAN1's 0x350 bytes
inline constexpr uint32_t kDbtp = 0x00C;
inline constexpr uint32_t kTest = 0x010;
inline constexpr uint32_t kCccr = 0x018;
inline constexpr uint32_t kNbtp = 0x01C;
inline constexpr uint32_t kTscc = 0x020;
inline constexpr uint32_t kEcr = 0x040;
inline constexpr uint32_t kPsr = 0x044;
inline constexpr uint32_t kTdcr = 0x048;
inline constexpr uint32_t kIr = 0x050;
inline constexpr uint32_t kIe = 0x054;
inline constexpr uint32_t kIls = 0x058;
inline constexpr uint32_t kIle = 0x05C;
inline constexpr uint32_t kRxgfc = 0x080;
inline constexpr uint32_t kXidam = 0x084;
inline constexpr uint32_t kRxf0s = 0x090;
inline constexpr uint32_t kRxf0a = 0x094;
inline constexpr uint32_t kTxbc = 0x0C0;
inline constexpr uint32_t kTxfqs = 0x0C4;
inline constexpr uint32_t kTxbar = 0x0CC;

inline constexpr uint32_t kCccrInit = 1u << 0;
inline constexpr uint32_t kCccrCce = 1u << 1;
inline constexpr uint32_t kCccrDar = 1u << 6;   // no automatic retransmission
inline constexpr uint32_t kCccrTxp = 1u << 14;  // pause between transmissions

inline constexpr uint32_t kPsrLecMask = 0x7u;
inline constexpr uint32_t kPsrEp = 1u << 5;
inline constexpr uint32_t kPsrEw = 1u << 6;
inline constexpr uint32_t kPsrBo = 1u << 7;

inline constexpr uint32_t kIrRf0n = 1u << 0;    // Rx FIFO 0 new message
inline constexpr uint32_t kIrRf0l = 1u << 2;    // Rx FIFO 0 message lost
inline constexpr uint32_t kIrTc = 1u << 7;      // transmission completed
inline constexpr uint32_t kIrEp = 1u << 17;     // error passive changed
inline constexpr uint32_t kIrEw = 1u << 18;     // warning status changed
inline constexpr uint32_t kIrBo = 1u << 19;     // bus-off status changed
inline constexpr uint32_t kIrPea = 1u << 21;    // protocol error, arbitration phase
inline constexpr uint32_t kEcrTecMask = 0xFFu;  // TEC 7:0
inline constexpr uint32_t kEcrRecShift = 8;     // REC 14:8
inline constexpr uint32_t kIrPed = 1u << 22;    // protocol error, data phase

// CCCR (FD mode bits), RXGFC, ILS, ILE, TXBC images: fdcan_config.hpp's plan_fdcan()
// (host-tested) computes them; the driver writes them whole.

inline constexpr uint32_t kRxf1s = 0x098;
inline constexpr uint32_t kRxf1a = 0x09C;
inline constexpr uint32_t kIrRf1n = 1u << 3;      // Rx FIFO 1 new message
inline constexpr uint32_t kIrRf1l = 1u << 5;      // Rx FIFO 1 message lost
inline constexpr uint32_t kRxf0sFillMask = 0xFu;  // F0FL 3:0
inline constexpr uint32_t kRxf0sGetShift = 8;     // F0GI 9:8
inline constexpr uint32_t kTxfqsPutShift = 16;    // TFQPI 17:16
inline constexpr uint32_t kTxfqsFull = 1u << 21;  // TFQF
}  // namespace fdcan1

}  // namespace ltp::board::stm32g474::hw
