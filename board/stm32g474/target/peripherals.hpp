// The board's simple peripherals: AS5047P encoder on SPI1, motor current on ADC1, TIM6
// control tick, IWDG, parameter flash. Each has one implementation (peripherals.cpp); the
// bit-level logic they use is portable and host-tested (as5047p.hpp, phase_current.hpp,
// tick_divider.hpp, iwdg_config.hpp, parameter_store.hpp).
#pragma once

#include <cstdint>

#include "ltp/board/stm32g474/as5047p.hpp"
#include "ltp/board/stm32g474/iwdg_config.hpp"
#include "ltp/board/stm32g474/tick_divider.hpp"

namespace ltp::board::stm32g474::target {

// ---- AS5047P on SPI1 (mode 1, 16-bit frames, 5.3 MHz) --------------------------------------
void encoder_init();

struct EncoderSample {
  uint16_t angle_counts = 0;  // this tick's ANGLECOM, 14 bits
  uint16_t diaagc = 0;        // the previous tick's DIAAGC
  bool angle_valid = false;   // parity fine, no error flag, transfer completed
  bool diagnostics_valid = false;
};

// Two frames, about 7 us: "read ANGLECOM" then "read DIAAGC"; the second answer is this
// tick's angle, the first the previous tick's diagnostics (the AS5047P answers one frame late).
EncoderSample encoder_read();

// ---- ADC1: the motor current channel, one software-started conversion per tick -------------
void adc_init();
// One conversion, about 0.6 us; returns the 12-bit sample, or false if it did not finish.
bool adc_read(uint16_t& raw);

// ---- TIM6: the control tick -----------------------------------------------------------------
// Starts the update interrupt at timer_clock / ((PSC + 1) (ARR + 1)).
void tick_timer_start(const TimerDivider& divider);

// ---- IWDG -------------------------------------------------------------------------------------
void watchdog_start(const IwdgConfig& config);
void watchdog_refresh();

// ---- flash: the two parameter pages (linker script PARAMS region, bank 2) ----------------
// The ParameterStore's Flash interface (parameter_store.hpp). Only in dual-bank mode (the
// factory default) are the pages 2 KiB and in the other bank than the code; otherwise
// erase_page() refuses and the board runs on its defaults.
struct BoardFlash {
  static constexpr uint32_t kPageBytes = 2048;  // flash_layout.hpp's flash::kPageBytes
  bool erase_page(uint32_t page_address);
  bool program_double_word(uint32_t address, uint64_t value);
  void read(uint32_t address, uint8_t* out, uint32_t bytes) const;
};
uint32_t parameter_page_a();
uint32_t parameter_page_b();

}  // namespace ltp::board::stm32g474::target
