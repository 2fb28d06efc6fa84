// The joint board's fixed choices: clock source, pins, interrupt priorities. One place, so
// docs/board.md's wiring table and the code cannot disagree silently (the doc cites this file).
#pragma once

#include <cstdint>

#include "ltp/board/stm32g474/clock_config.hpp"
#include "registers.hpp"

namespace ltp::board::stm32g474::target {

// ---- clock: LTP_STM32_HSE_HZ=0 (default) runs from HSI16, else from an HSE crystal of that
// frequency (build option LTP_STM32_HSE_HZ in board/stm32g474/CMakeLists.txt). CAN FD at
// 5 Mbit/s wants the crystal (HSI16 is +-1 % over temperature; CAN allows about 0.3 %...0.5 %
// at these rates); HSI16 is for bring-up without a crystal.
#ifndef LTP_STM32_HSE_HZ
#define LTP_STM32_HSE_HZ 0
#endif
inline constexpr uint32_t kHseHz = LTP_STM32_HSE_HZ;
inline constexpr ClockSource kClockSource = kHseHz == 0 ? ClockSource::kHsi16 : ClockSource::kHse;
inline constexpr uint32_t kSourceHz = kHseHz == 0 ? kHsi16Hz : kHseHz;
inline constexpr uint32_t kSysclkHz = 170'000'000;
inline constexpr uint32_t kHclkHz = kSysclkHz;   // AHB /1
inline constexpr uint32_t kPclk1Hz = kSysclkHz;  // APB1 /1: TIM6 and the FDCAN kernel clock
inline constexpr uint32_t kPclk2Hz = kSysclkHz;  // APB2 /1: SPI1
inline constexpr uint32_t kFdcanClockHz = kPclk1Hz;
inline constexpr uint32_t kTim6ClockHz = kPclk1Hz;  // APB prescaler 1: timer clock = PCLK1

constexpr bool clock_config_valid() {
  PllConfig pll;
  return pll_for_sysclk(kClockSource, kSourceHz, kSysclkHz, pll) == ClockStatus::kOk;
}
static_assert(clock_config_valid(),
              "LTP_STM32_HSE_HZ: no exact PLL setting for 170 MHz from this crystal");

// ---- joint number of a board without a parameter record (build option LTP_STM32_NODE_ID).
#ifndef LTP_STM32_NODE_ID
#define LTP_STM32_NODE_ID 1
#endif
inline constexpr uint8_t kDefaultNodeId = LTP_STM32_NODE_ID;
static_assert(kDefaultNodeId >= 1 && kDefaultNodeId <= 14,
              "LTP_STM32_NODE_ID: a joint number 1..14");

// ---- pins (port base, pin number, alternate function) -------------------------------------
struct Pin {
  uintptr_t port;
  uint32_t number;
  uint32_t alternate;  // AF number for alternate-function pins
};
inline constexpr Pin kCanRx{hw::gpio::kPortA, 11, 9};        // FDCAN1_RX, AF9
inline constexpr Pin kCanTx{hw::gpio::kPortA, 12, 9};        // FDCAN1_TX, AF9
inline constexpr Pin kCanStandby{hw::gpio::kPortB, 12, 0};   // transceiver STB: low = normal
inline constexpr Pin kSpiSck{hw::gpio::kPortA, 5, 5};        // SPI1_SCK, AF5
inline constexpr Pin kSpiMiso{hw::gpio::kPortA, 6, 5};       // SPI1_MISO, AF5
inline constexpr Pin kSpiMosi{hw::gpio::kPortA, 7, 5};       // SPI1_MOSI, AF5
inline constexpr Pin kEncoderCs{hw::gpio::kPortA, 4, 0};     // AS5047P CSn, GPIO
inline constexpr Pin kCurrentSense{hw::gpio::kPortA, 0, 0};  // ADC1_IN1, analog
inline constexpr uint32_t kCurrentSenseChannel = 1;
inline constexpr Pin kHealthy{hw::gpio::kPortB, 5, 0};  // fault output: high = healthy
// Gate driver enable, held low. PB14 is analog (floating) from reset until main() drives it,
// so an external pull-down keeps the bridge off through reset; not PB4, whose reset function
// (NJTRST) has an internal pull-up.
inline constexpr Pin kBridgeEnable{hw::gpio::kPortB, 14, 0};

// ---- interrupt priorities (4 bits implemented, 0 highest) --------------------------------
// The CAN receive interrupt preempts the control tick: it only copies at most six message RAM
// elements into the queue, and a tick must never make the three-element FIFOs overflow.
inline constexpr uint32_t kPriorityFdcanRx = 4;
inline constexpr uint32_t kPriorityTick = 6;
inline constexpr uint32_t kPriorityFdcanStatus = 8;  // bus state changes: counted, handled in main

// ---- watchdog -------------------------------------------------------------------------------
// The main loop refreshes the IWDG only when the control tick has advanced since the previous
// refresh, so both a hung tick and a hung main loop reset the board. 100 ms: longer than a
// parameter save blocks the main loop (one page erase, 40 ms at most per DS12288, plus about
// 40 double-word programs of 90 us), shorter than a joint can do harm with the bridge off.
inline constexpr uint32_t kWatchdogMinTimeoutUs = 100'000;

}  // namespace ltp::board::stm32g474::target
