// The project's one CRC-32 (IEEE 802.3, reflected polynomial 0xEDB88320, init and final XOR
// 0xFFFFFFFF), used by the parameter transfer over CAN, the parameter block in a board's flash
// and the host's demonstration files. Check value: crc32("123456789") = 0xCBF43926.
// Software, table of 16 entries (one nibble per step): 64 bytes of flash, no RAM, portable. The
// STM32G4's CRC peripheral could do it faster, but a block is checked once per boot, per save and
// per transfer; the host's recording writes ~100 bytes a cycle, well within the nibble loop.
#pragma once

#include <cstddef>
#include <cstdint>

namespace ltp::crc {

// Continues a CRC over more bytes: crc32_update(crc32_update(kCrc32Init, a), b) then
// crc32_finish() equals the CRC of a followed by b.
inline constexpr uint32_t kCrc32Init = 0xFFFFFFFFu;
uint32_t crc32_update(uint32_t state, const uint8_t* bytes, size_t count);
constexpr uint32_t crc32_finish(uint32_t state) {
  return state ^ 0xFFFFFFFFu;
}

inline uint32_t crc32(const uint8_t* bytes, size_t count) {
  return crc32_finish(crc32_update(kCrc32Init, bytes, count));
}

}  // namespace ltp::crc
