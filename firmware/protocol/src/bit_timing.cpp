#include "ltp/protocol/bit_timing.hpp"

namespace ltp::protocol {
namespace {

constexpr uint32_t kClassicCrcBits = 15;
// CRC delimiter, ACK slot, ACK delimiter, end of frame, interframe space.
constexpr uint32_t kClassicTailBits = 1 + 1 + 1 + 7 + 3;
// FD: the part after the data at the data rate besides the CRC: stuff count and CRC delimiter.
constexpr uint32_t kFdStuffCountBits = 4;
constexpr uint32_t kFdCrcDelimiterBits = 1;
// FD tail at the nominal rate: ACK slot, ACK delimiter, end of frame, interframe space.
constexpr uint32_t kFdNominalTailBits = 1 + 1 + 7 + 3;

// SOF through DLC of a classic frame: SOF 1, id 11, RTR, IDE, r0, DLC 4 (standard), or
// SOF 1, id 11, SRR, IDE, id 18, RTR, r1, r0, DLC 4 (extended).
constexpr uint32_t classic_header_bits(bool extended) {
  return extended ? 39u : 19u;
}
// FD bits at the nominal rate before the data phase: SOF, id 11, RRS, IDE, FDF, res, BRS
// (standard) or SOF, id 11, SRR, IDE, id 18, RRS, FDF, res, BRS (extended).
constexpr uint32_t fd_arbitration_bits(bool extended) {
  return extended ? 36u : 17u;
}
// ESI and DLC, the rest of the FD control field.
constexpr uint32_t kFdControlBits = 1 + 4;

constexpr uint32_t fd_crc_bits(uint8_t length) {
  return length <= 16 ? 17u : 21u;
}
// One fixed stuff bit before the stuff count and one after every 4 bits of count and CRC.
constexpr uint32_t fd_fixed_stuff_bits(uint8_t length) {
  return length <= 16 ? 6u : 7u;
}

constexpr uint32_t worst_stuff_bits(uint32_t stuffed_region_bits) {
  return stuffed_region_bits == 0 ? 0 : (stuffed_region_bits - 1) / 4;
}

// A frame's bits, one per byte (0 or 1), for exact stuffing: at most an extended FD header
// and 64 data bytes plus a CRC-15.
struct BitBuffer {
  uint8_t bits[39 + 8 * kFdMaxLength + kClassicCrcBits] = {};
  uint32_t count = 0;
  void push(uint32_t value, uint32_t width) {
    for (uint32_t i = width; i > 0; --i)
      bits[count++] = static_cast<uint8_t>((value >> (i - 1)) & 1u);
  }
};

void push_identifier(BitBuffer& b, const CanFrame& f, bool fd) {
  if (f.extended) {
    b.push(f.id >> 18, 11);
    b.push(1, 1);  // SRR (recessive)
    b.push(1, 1);  // IDE: extended
    b.push(f.id & 0x3FFFFu, 18);
    b.push(0, 1);  // RTR (classic) or RRS (FD): dominant, a data frame
  } else {
    b.push(f.id, 11);
    b.push(0, 1);  // RTR / RRS
    b.push(0, 1);  // IDE: standard
  }
  if (fd) {
    b.push(1, 1);  // FDF
    b.push(0, 1);  // res
    b.push(f.bit_rate_switch ? 1u : 0u, 1);
  } else {
    if (f.extended) b.push(0, 1);  // r1
    b.push(0, 1);                  // r0
  }
}

// Stuff bits of a sequence (a complement after every 5 equal bits; the stuff bit starts the
// next run), and how many of them follow a bit at index < split.
void count_stuff(const BitBuffer& b, uint32_t split, uint32_t& total, uint32_t& before_split) {
  total = 0;
  before_split = 0;
  uint32_t run = 0;
  uint8_t last = 2;
  for (uint32_t i = 0; i < b.count; ++i) {
    if (b.bits[i] == last) {
      ++run;
    } else {
      last = b.bits[i];
      run = 1;
    }
    if (run == 5) {
      ++total;
      if (i < split) ++before_split;
      last = static_cast<uint8_t>(1u - last);
      run = 1;
    }
  }
}

}  // namespace

uint16_t can_crc15(const uint8_t* bits, uint32_t bit_count) {
  uint32_t crc = 0;
  for (uint32_t i = 0; i < bit_count; ++i) {
    const uint32_t next = (bits[i] & 1u) ^ ((crc >> 14) & 1u);
    crc = (crc << 1) & 0x7FFFu;
    if (next != 0) crc ^= 0x4599u;
  }
  return static_cast<uint16_t>(crc);
}

FrameBits worst_case_frame_bits(bool extended, bool fd, bool bit_rate_switch, uint8_t length) {
  const uint32_t data_bits = 8u * length;
  FrameBits out;
  if (!fd) {
    const uint32_t stuffed = classic_header_bits(extended) + data_bits + kClassicCrcBits;
    out.nominal_bits = stuffed + worst_stuff_bits(stuffed) + kClassicTailBits;
    return out;
  }
  const uint32_t arbitration = fd_arbitration_bits(extended);
  const uint32_t stuffed = arbitration + kFdControlBits + data_bits;
  const uint32_t stuff_total = worst_stuff_bits(stuffed);
  const uint32_t stuff_in_arbitration = worst_stuff_bits(arbitration);
  const uint32_t data_phase = kFdControlBits + data_bits + (stuff_total - stuff_in_arbitration) +
                              kFdStuffCountBits + fd_crc_bits(length) +
                              fd_fixed_stuff_bits(length) + kFdCrcDelimiterBits;
  out.nominal_bits = arbitration + stuff_in_arbitration + kFdNominalTailBits;
  if (bit_rate_switch) {
    out.data_bits = data_phase;
  } else {
    out.nominal_bits += data_phase;
  }
  return out;
}

FrameBits exact_frame_bits(const CanFrame& frame) {
  BitBuffer b;
  b.push(0, 1);  // SOF
  push_identifier(b, frame, frame.fd);
  const uint32_t arbitration = b.count;
  if (frame.fd) b.push(0, 1);  // ESI: error active
  const int dlc = frame.fd ? fd_dlc_for_length(frame.length) : frame.length;
  b.push(static_cast<uint32_t>(dlc < 0 ? 15 : dlc), 4);
  for (uint8_t i = 0; i < frame.length && i < kFdMaxLength; ++i) b.push(frame.data[i], 8);
  FrameBits out;
  uint32_t stuff_total = 0;
  uint32_t stuff_in_arbitration = 0;
  if (!frame.fd) {
    b.push(can_crc15(b.bits, b.count), kClassicCrcBits);
    count_stuff(b, b.count, stuff_total, stuff_in_arbitration);
    out.nominal_bits = b.count + stuff_total + kClassicTailBits;
    return out;
  }
  // The stuff bit after BRS is already sent at the data rate.
  count_stuff(b, arbitration - 1, stuff_total, stuff_in_arbitration);
  const uint32_t data_phase = (b.count - arbitration) + (stuff_total - stuff_in_arbitration) +
                              kFdStuffCountBits + fd_crc_bits(frame.length) +
                              fd_fixed_stuff_bits(frame.length) + kFdCrcDelimiterBits;
  out.nominal_bits = arbitration + stuff_in_arbitration + kFdNominalTailBits;
  if (frame.bit_rate_switch) {
    out.data_bits = data_phase;
  } else {
    out.nominal_bits += data_phase;
  }
  return out;
}

uint64_t frame_duration_ns(FrameBits bits, BitRates rates) {
  // Each part in picoseconds, rounded up, then the sum rounded up to nanoseconds: no
  // intermediate overflows for any 32-bit rate (bits * 1e12 < 2^64 for bits < 1.8e7).
  constexpr uint64_t kPsPerS = 1'000'000'000'000;
  const auto part_ps = [](uint32_t count, uint32_t rate_bit_s) -> uint64_t {
    if (count == 0 || rate_bit_s == 0) return 0;
    return (uint64_t{count} * kPsPerS + rate_bit_s - 1) / rate_bit_s;
  };
  const uint64_t total_ps =
      part_ps(bits.nominal_bits, rates.nominal_bit_s) + part_ps(bits.data_bits, rates.data_bit_s);
  return (total_ps + 999) / 1000;
}

}  // namespace ltp::protocol
