// How long a CAN frame occupies the bus, in bits and in nanoseconds. The single source of
// frame lengths for the bus budget (`ltp bus-budget`) and the virtual bus (sim/can).
//
// Field sizes follow ISO 11898-1 as Linux's include/linux/can/length.h counts them, with the
// 3-bit interframe space included:
//   classic:  SOF, arbitration + control (18 bits standard id, 38 extended), data, CRC-15 are
//             subject to bit stuffing; CRC delimiter, ACK slot and delimiter, EOF (7) and the
//             interframe space (3) are not.
//   FD:       SOF .. BRS run at the nominal rate (17 bits standard, 36 extended), then ESI,
//             DLC, data, stuff count (4), CRC-17 (up to 16 bytes) or CRC-21, the fixed stuff
//             bits of the CRC field (6 or 7) and the CRC delimiter at the data rate when BRS
//             is set; ACK slot and delimiter, EOF and interframe space at the nominal rate.
//             Dynamic stuffing covers SOF .. data.
// Worst case: one stuff bit per 4 bits after the first 5 of the stuffed region, (n - 1) / 4.
// Exact: the stuff bits the frame's own bit pattern needs (classic: including its CRC-15).
#pragma once

#include <cstdint>

#include "ltp/protocol/frame.hpp"

namespace ltp::protocol {

// Bits of one frame, split by the rate they are sent at.
struct FrameBits {
  uint32_t nominal_bits = 0;  // at the arbitration (nominal) bit rate
  uint32_t data_bits = 0;     // at the data bit rate (FD frames with BRS only; else 0)
};

struct BitRates {
  uint32_t nominal_bit_s = 1'000'000;
  uint32_t data_bit_s = 5'000'000;  // used by FD frames with bit-rate switching
};

// Frame bits with worst-case stuffing, for a frame of this format and payload length.
FrameBits worst_case_frame_bits(bool extended, bool fd, bool bit_rate_switch, uint8_t length);
inline FrameBits worst_case_frame_bits(const CanFrame& frame) {
  return worst_case_frame_bits(frame.extended, frame.fd, frame.bit_rate_switch, frame.length);
}

// Frame bits with the stuff bits this frame's content really needs.
FrameBits exact_frame_bits(const CanFrame& frame);

// Duration of those bits on the bus, in nanoseconds, rounded up.
uint64_t frame_duration_ns(FrameBits bits, BitRates rates);

// CAN CRC-15 (polynomial 0x4599) of a bit sequence, MSB first; exposed for the tests.
uint16_t can_crc15(const uint8_t* bits, uint32_t bit_count);

}  // namespace ltp::protocol
