// One CAN frame, for both profiles: classic CAN (up to 8 data bytes) and CAN FD (up to 64,
// optionally with bit-rate switching). Plain data: the firmware, the host and the virtual bus
// pass it by value and never allocate.
#pragma once

#include <cstdint>

namespace ltp::protocol {

inline constexpr uint32_t kMaxStandardId = 0x7FF;
inline constexpr uint32_t kMaxExtendedId = 0x1FFFFFFF;
inline constexpr uint8_t kClassicMaxLength = 8;
inline constexpr uint8_t kFdMaxLength = 64;

struct CanFrame {
  uint32_t id = 0;
  bool extended = false;         // 29-bit identifier
  bool fd = false;               // CAN FD frame format
  bool bit_rate_switch = false;  // FD only: data phase at the data bit rate
  uint8_t length = 0;            // data bytes: 0..8 classic; 0..8, 12, 16, 20, 24, 32, 48, 64 FD
  uint8_t data[kFdMaxLength] = {};
};

// The profile a bus runs: which frame format the protocol's messages use on it.
enum class Profile : uint8_t { classic, fd };

// CAN FD data length code for a payload length, or -1 if the length has no DLC (e.g. 13).
constexpr int fd_dlc_for_length(uint8_t length) {
  if (length <= 8) return length;
  switch (length) {
    case 12:
      return 9;
    case 16:
      return 10;
    case 20:
      return 11;
    case 24:
      return 12;
    case 32:
      return 13;
    case 48:
      return 14;
    case 64:
      return 15;
    default:
      return -1;
  }
}

// Smallest FD payload length that holds `bytes` bytes (the frame is padded up to it).
constexpr uint8_t fd_length_for_payload(uint8_t bytes) {
  constexpr uint8_t kSteps[] = {12, 16, 20, 24, 32, 48, 64};
  if (bytes <= 8) return bytes;
  for (uint8_t step : kSteps) {
    if (bytes <= step) return step;
  }
  return kFdMaxLength;
}

// Whether the frame's fields are consistent: identifier within its width, a length the frame
// format can carry, bit-rate switching only on FD frames.
constexpr bool is_well_formed(const CanFrame& frame) {
  if (frame.id > (frame.extended ? kMaxExtendedId : kMaxStandardId)) return false;
  if (frame.fd) return fd_dlc_for_length(frame.length) >= 0;
  return frame.length <= kClassicMaxLength && !frame.bit_rate_switch;
}

}  // namespace ltp::protocol
