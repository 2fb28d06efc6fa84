// NVIC helpers (ARMv7-M architecture manual: NVIC_ISER, NVIC_IPR).
#pragma once

#include <cstdint>

#include "registers.hpp"

namespace ltp::board::stm32g474::target {

inline void nvic_enable(uint32_t irq, uint32_t priority) {
  // IPR: one byte per interrupt, the implemented 4 bits at the top; written as its word.
  auto&& ipr = hw::reg(hw::nvic::kIpr, 4 * (irq / 4));
  const uint32_t shift = 8 * (irq % 4);
  ipr =
      (ipr & ~(0xFFu << shift)) | (((priority << (8 - hw::nvic::kPriorityBits)) & 0xFFu) << shift);
  hw::reg(hw::nvic::kIcpr, 4 * (irq / 32)) = 1u << (irq % 32);
  hw::reg(hw::nvic::kIser, 4 * (irq / 32)) = 1u << (irq % 32);
}

}  // namespace ltp::board::stm32g474::target
