// The board's own parameter block, stored in flash by ParameterStore (two copies, CRC). Values
// are the raw integers of their fixed-point formats, so the block has one layout on every
// platform and a host tool can write it.
#pragma once

#include <cstdint>

#include "ltp/board/stm32g474/fdcan_bit_timing.hpp"
#include "ltp/board/stm32g474/tick_divider.hpp"
#include "ltp/fx/q.hpp"
#include "ltp/protocol/messages.hpp"

namespace ltp::board::stm32g474 {

// Bumped whenever the layout changes: a block of another version is not loaded (defaults are).
// 2: the torque constant, gear ratio and host timeout left the board block; they are the joint
// module's (JointParameters), which does the torque-to-current conversion and the watchdog.
inline constexpr uint16_t kBoardParametersVersion = 2;

struct BoardParameters {
  uint32_t nominal_bit_rate_bps;
  uint32_t data_bit_rate_bps;    // CAN FD data phase; equal to nominal: no bit-rate switch
  uint32_t tick_rate_hz;         // control tick (the joint module's rate)
  uint16_t encoder_zero_counts;  // raw AS5047P angle at q = 0
  uint8_t node_id;               // 1..protocol::kMaxJoints (14): the joint's number on the bus
  uint8_t encoder_reversed;      // 1: q grows as the raw angle falls
  int32_t amps_per_count_q24;    // ADC current scale
  int32_t current_limit_a_q16;   // the power stage's limit: the board clamps the module's
                                 // current command to it, whatever the joint block says
};

// Defaults: 1 Mbit/s nominal, 5 Mbit/s data, 4 kHz tick, node 1, a 3.3 V / 2 mOhm / gain-20
// current sense, 2 A power stage limit.
constexpr BoardParameters default_board_parameters() {
  return BoardParameters{
      1'000'000,
      5'000'000,
      4'000,
      0,
      1,
      0,
      fx::Q24::from_real(3.3 / 4096.0 / (0.002 * 20.0)).raw(),
      fx::Q16::from_real(2.0).raw(),
  };
}

enum class ParameterError : uint8_t {
  kNone,
  kNodeId,
  kNominalBitRate,  // not exactly reachable from the kernel clock
  kDataBitRate,
  kTickRate,
  kCurrentScale,  // a non-positive scale or limit
};

// Checks a block against the board's clocks; the image uses defaults for a block that fails.
constexpr ParameterError validate(const BoardParameters& p, uint32_t can_clock_hz,
                                  uint32_t timer_clock_hz) {
  if (p.node_id < 1 || p.node_id > protocol::kMaxJoints) return ParameterError::kNodeId;
  fdcan::BitTiming timing;
  if (fdcan::compute_bit_timing(can_clock_hz, p.nominal_bit_rate_bps, 800, fdcan::kNominalLimits,
                                timing) != fdcan::TimingStatus::kOk) {
    return ParameterError::kNominalBitRate;
  }
  if (p.data_bit_rate_bps < p.nominal_bit_rate_bps ||
      fdcan::compute_bit_timing(can_clock_hz, p.data_bit_rate_bps, 800, fdcan::kDataLimits,
                                timing) != fdcan::TimingStatus::kOk) {
    return ParameterError::kDataBitRate;
  }
  TimerDivider divider;
  if (p.tick_rate_hz < 100 || p.tick_rate_hz > 20'000 ||
      !timer_divider_for_rate(timer_clock_hz, p.tick_rate_hz, divider)) {
    return ParameterError::kTickRate;
  }
  if (p.amps_per_count_q24 <= 0 || p.current_limit_a_q16 <= 0) return ParameterError::kCurrentScale;
  return ParameterError::kNone;
}

}  // namespace ltp::board::stm32g474
