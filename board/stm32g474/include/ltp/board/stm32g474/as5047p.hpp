// The AS5047P 14-bit magnetic absolute encoder (ams OSRAM, datasheet v3-00) on SPI: frame
// encoding, checks and angle conversion. The bus transfer itself is target/encoder_spi.cpp.
//
// SPI mode 1 (CPOL 0, CPHA 1), 16-bit frames, MSB first, up to 10 MHz, CSn high >= 350 ns
// between frames. Command frame: bit 15 even parity of bits 14:0, bit 14 read (1) / write (0),
// bits 13:0 register address. Read data frame: bit 15 even parity of bits 14:0, bit 14 error
// flag (the previous command failed: see ERRFL), bits 13:0 data. The answer to a command comes
// in the *next* frame, so each control tick sends two frames: "read ANGLECOM" and "read DIAAGC";
// the second frame returns this tick's angle, the first returns the previous tick's
// diagnostics.
//
// The encoder is assumed to sit on the joint's output (after the gear), so one turn covers the
// joint's range; q = direction * (angle - zero) wrapped to [-pi, pi).
#pragma once

#include <cstdint>

#include "ltp/fx/q.hpp"

namespace ltp::board::stm32g474::as5047p {

inline constexpr uint16_t kRegisterNop = 0x0000;
inline constexpr uint16_t kRegisterErrfl = 0x0001;
inline constexpr uint16_t kRegisterDiaagc = 0x3FFC;
inline constexpr uint16_t kRegisterAngleCompensated = 0x3FFF;

inline constexpr uint32_t kCountsPerTurn = 1u << 14;
inline constexpr uint16_t kDataMask = 0x3FFF;
inline constexpr uint16_t kErrorFlag = 1u << 14;
inline constexpr uint16_t kReadFlag = 1u << 14;

// DIAAGC bits.
inline constexpr uint16_t kDiaMagnitudeLow = 1u << 11;   // MAGL: field too weak
inline constexpr uint16_t kDiaMagnitudeHigh = 1u << 10;  // MAGH: field too strong
inline constexpr uint16_t kDiaCordicOverflow = 1u << 9;  // COF: angle invalid
inline constexpr uint16_t kDiaLoopFinished = 1u << 8;    // LF: offset compensation ready

// 1 if bits 14:0 hold an odd number of ones: the bit 15 that makes the frame's parity even.
constexpr uint16_t even_parity_bit(uint16_t frame) {
  uint16_t v = static_cast<uint16_t>(frame & 0x7FFFu);
  uint16_t ones = 0;
  while (v != 0) {
    ones = static_cast<uint16_t>(ones + (v & 1u));
    v = static_cast<uint16_t>(v >> 1);
  }
  return static_cast<uint16_t>((ones & 1u) << 15);
}

constexpr uint16_t read_command(uint16_t address) {
  const auto frame = static_cast<uint16_t>(kReadFlag | (address & kDataMask));
  return static_cast<uint16_t>(frame | even_parity_bit(frame));
}

enum class FrameStatus : uint8_t {
  kOk,
  kParityError,   // bit 15 does not make the frame even: corrupted on the wire
  kEncoderError,  // the encoder reports that the previous command failed
};

struct Response {
  FrameStatus status;
  uint16_t data;  // bits 13:0
};

constexpr Response decode_response(uint16_t frame) {
  const auto data = static_cast<uint16_t>(frame & kDataMask);
  if ((frame & 0x8000u) != even_parity_bit(frame)) return {FrameStatus::kParityError, data};
  if ((frame & kErrorFlag) != 0) return {FrameStatus::kEncoderError, data};
  return {FrameStatus::kOk, data};
}

// Whether DIAAGC says the angle can be trusted (field in range, no CORDIC overflow).
constexpr bool diagnostics_healthy(uint16_t diaagc) {
  return (diaagc & (kDiaMagnitudeLow | kDiaMagnitudeHigh | kDiaCordicOverflow)) == 0 &&
         (diaagc & kDiaLoopFinished) != 0;
}

// Signed difference of two angles in counts, the shorter way round: in [-8192, 8191].
constexpr int32_t wrapped_delta_counts(uint16_t from, uint16_t to) {
  const int32_t d = (static_cast<int32_t>(to) - static_cast<int32_t>(from)) & int32_t{kDataMask};
  return d >= static_cast<int32_t>(kCountsPerTurn / 2) ? d - static_cast<int32_t>(kCountsPerTurn)
                                                       : d;
}

// Joint angle [rad] of a raw angle: direction * (raw - zero), wrapped to [-8192, 8191] counts,
// times 2 pi / 2^14, rounded to Q16. direction is +1 or -1.
constexpr fx::Q16 joint_angle_rad(uint16_t raw_counts, uint16_t zero_counts, int32_t direction) {
  // 3.8e-4 rad per count in Q30: relative error 1.2e-6, under 0.01 Q16 LSB over half a turn.
  constexpr fx::Q30 kRadPerCount =
      fx::Q30::from_real(2.0 * 3.14159265358979323846 / kCountsPerTurn);
  const int32_t counts = direction * wrapped_delta_counts(zero_counts, raw_counts);
  return fx::mul<16, 0, 30>(fx::Q<0>::from_raw(counts), kRadPerCount);
}

}  // namespace ltp::board::stm32g474::as5047p
