// The STM32G474xE flash in dual-bank mode (RM0440 "Embedded flash memory": 2 x 256 KiB,
// 2 KiB pages, bank 2 at 0x08040000) and where this board keeps its parameter pages. The
// linker script (target/stm32g474.ld, PARAMS region) places the same two pages; ctest
// board.stm32g474.image_size checks the image's symbols against these constants.
#pragma once

#include <cstdint>

namespace ltp::board::stm32g474::flash {

inline constexpr uint32_t kBase = 0x08000000;
inline constexpr uint32_t kBankBytes = 256 * 1024;
inline constexpr uint32_t kPageBytes = 2048;
inline constexpr uint32_t kPagesPerBank = kBankBytes / kPageBytes;  // 128: PNB 7 bits
inline constexpr uint32_t kBank2Base = kBase + kBankBytes;

// The last two pages of bank 2: never in the code's bank, so erasing them does not stall it.
inline constexpr uint32_t kParameterPageA = kBank2Base + (kPagesPerBank - 2) * kPageBytes;
inline constexpr uint32_t kParameterPageB = kBank2Base + (kPagesPerBank - 1) * kPageBytes;
static_assert(kParameterPageA == 0x0807F000 && kParameterPageB == 0x0807F800);

struct PageAddress {
  uint32_t bank = 0;  // 1 or 2 (FLASH_CR.BKER = bank - 1)
  uint32_t page = 0;  // 0..127 within the bank (FLASH_CR.PNB)
};

// The bank and page of a page's start address; false if not page-aligned or outside flash.
constexpr bool page_of(uint32_t address, PageAddress& out) {
  if (address < kBase || address >= kBase + 2 * kBankBytes || (address - kBase) % kPageBytes != 0)
    return false;
  const uint32_t offset = address - kBase;
  out.bank = offset < kBankBytes ? 1u : 2u;
  out.page = (offset % kBankBytes) / kPageBytes;
  return true;
}

// ---- ECC -------------------------------------------------------------------------------------
// Every flash double word carries ECC. A power loss while a double word is being programmed
// can leave it with two or more bad bits; reading it then raises a double ECC error
// (FLASH_ECCR.ECCD), which is an NMI. Left alone, the boot that reads the parameter pages
// would fault, be reset by the watchdog, and read them again: a board that never starts.
// So the NMI handler asks this function whether the error lies in the parameter pages; if
// so it clears the flag and returns, the read yields wrong data, the record's CRC fails and
// the store falls back to the other copy (or the defaults), as for any torn record.
//
// FLASH_ECCR (RM0440): ADDR_ECC 18:0 (the failing double word's address within its bank),
// BK_ECC bit 21 (1: bank 2), SYSF_ECC bit 22 (system flash), ECCC bit 30 (corrected single
// error), ECCD bit 31 (double error detected).
inline constexpr uint32_t kEccrAddressMask = 0x7FFFFu;
inline constexpr uint32_t kEccrBank2 = 1u << 21;
inline constexpr uint32_t kEccrSystemFlash = 1u << 22;
inline constexpr uint32_t kEccrDoubleError = 1u << 31;

constexpr bool ecc_double_error_in_parameter_pages(uint32_t eccr) {
  if ((eccr & kEccrDoubleError) == 0 || (eccr & kEccrSystemFlash) != 0 || (eccr & kEccrBank2) == 0)
    return false;
  // Offset within bank 2 (the field is 19 bits wide; in dual-bank mode only the low 18 are
  // within a bank).
  const uint32_t offset = (eccr & kEccrAddressMask) % kBankBytes;
  return offset >= kParameterPageA - kBank2Base &&
         offset < kParameterPageB + kPageBytes - kBank2Base;
}

}  // namespace ltp::board::stm32g474::flash
