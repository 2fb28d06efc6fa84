// A CAN or CAN FD frame as the board's driver and its queues carry it. Plain data, copyable,
// no constructor: it lives in statically allocated queues.
#pragma once

#include <array>
#include <cstdint>

namespace ltp::board::stm32g474 {

inline constexpr uint32_t kMaxStandardId = 0x7FFu;
inline constexpr uint32_t kMaxExtendedId = 0x1FFFFFFFu;
inline constexpr uint8_t kMaxClassicLength = 8;
inline constexpr uint8_t kMaxFdLength = 64;

struct CanFrame {
  uint32_t id = 0;              // 11-bit (standard) or 29-bit (extended) identifier
  bool extended_id = false;
  bool fd_format = false;       // CAN FD frame (FDF); else classic CAN
  bool bit_rate_switch = false; // FD only: data phase at the data bit rate (BRS)
  bool remote = false;          // classic only: remote frame (RTR)
  uint8_t length = 0;           // data bytes: 0..8 classic; 0..8,12,16,20,24,32,48,64 FD
  std::array<uint8_t, kMaxFdLength> data{};
};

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
