// GPIO configuration helpers (RM0440 GPIO registers). Header-only: each call is a few
// register writes at start-up, or one BSRR write for an output.
#pragma once

#include <cstdint>

#include "board_config.hpp"
#include "registers.hpp"

namespace ltp::board::stm32g474::target {

inline void gpio_mode(const Pin& pin, uint32_t mode) {
  auto&& moder = hw::reg(pin.port, hw::gpio::kModer);
  moder = (moder & ~(0x3u << (2 * pin.number))) | (mode << (2 * pin.number));
}

inline void gpio_alternate(const Pin& pin, bool high_speed) {
  const uint32_t offset = pin.number < 8 ? hw::gpio::kAfrl : hw::gpio::kAfrh;
  const uint32_t shift = 4 * (pin.number % 8);
  auto&& afr = hw::reg(pin.port, offset);
  afr = (afr & ~(0xFu << shift)) | (pin.alternate << shift);
  if (high_speed) hw::reg(pin.port, hw::gpio::kOspeedr) |= 0x3u << (2 * pin.number);
  gpio_mode(pin, hw::gpio::kModeAlternate);
}

// BSRR: bits 15:0 set, 31:16 reset; one write, atomic against interrupts.
inline void gpio_write(const Pin& pin, bool high) {
  hw::reg(pin.port, hw::gpio::kBsrr) = high ? (1u << pin.number) : (1u << (pin.number + 16));
}

inline void gpio_output(const Pin& pin, bool initial_high) {
  gpio_write(pin, initial_high);  // level first, then the driver: no glitch
  gpio_mode(pin, hw::gpio::kModeOutput);
}

}  // namespace ltp::board::stm32g474::target
