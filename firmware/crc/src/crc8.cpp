#include "ltp/crc/crc8.hpp"

namespace ltp::crc {

uint8_t crc8_sae_j1850(const uint8_t* bytes, size_t count) {
  uint8_t crc = 0xFF;
  for (size_t i = 0; i < count; ++i) {
    crc = static_cast<uint8_t>(crc ^ bytes[i]);
    for (int bit = 0; bit < 8; ++bit) {
      const auto shifted = static_cast<uint8_t>(crc << 1);
      crc = (crc & 0x80u) != 0 ? static_cast<uint8_t>(shifted ^ 0x1Du) : shifted;
    }
  }
  return static_cast<uint8_t>(crc ^ 0xFF);
}

}  // namespace ltp::crc
