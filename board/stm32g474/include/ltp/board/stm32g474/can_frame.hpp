// The CAN frame the board's driver and queues carry is the protocol's (firmware/protocol
// frame.hpp): one frame type from the message RAM to the codec, no conversion copy in the
// interrupt paths. The protocol sends no remote frames; the driver's filters reject them
// (RXGFC RRFS/RRFE), and a decoded element reports RTR separately (RxElement::remote).
//
// What this file adds is the DLC arithmetic the message RAM needs: the encoder pads an FD
// length between DLC steps up to the next step, and a classic DLC above 8 means 8 bytes.
#pragma once

#include <cstdint>

#include "ltp/protocol/frame.hpp"

namespace ltp::board::stm32g474 {

using CanFrame = protocol::CanFrame;

inline constexpr uint32_t kMaxStandardId = protocol::kMaxStandardId;
inline constexpr uint32_t kMaxExtendedId = protocol::kMaxExtendedId;
inline constexpr uint8_t kMaxClassicLength = protocol::kClassicMaxLength;
inline constexpr uint8_t kMaxFdLength = protocol::kFdMaxLength;

// Data length code of a byte count: the smallest DLC whose length holds `length` bytes (FD
// lengths between the steps are padded by the encoder). Returns 0xFF for length > 64.
constexpr uint8_t dlc_for_length(uint8_t length) {
  if (length <= 8) return length;
  if (length <= 12) return 9;
  if (length <= 16) return 10;
  if (length <= 20) return 11;
  if (length <= 24) return 12;
  if (length <= 32) return 13;
  if (length <= 48) return 14;
  if (length <= 64) return 15;
  return 0xFF;
}

// Byte count of a DLC (ISO 11898-1:2015). A classic frame's DLC 9..15 means 8 bytes.
constexpr uint8_t length_for_dlc(uint8_t dlc, bool fd_format) {
  constexpr uint8_t kFdLengths[16] = {0, 1, 2, 3, 4, 5, 6, 7, 8, 12, 16, 20, 24, 32, 48, 64};
  const uint8_t code = static_cast<uint8_t>(dlc & 0x0Fu);
  if (!fd_format) return code > 8 ? 8 : code;
  return kFdLengths[code];
}

}  // namespace ltp::board::stm32g474
