#include "ltp/crc/crc32.hpp"

namespace ltp::crc {

namespace {

constexpr uint32_t kPolynomial = 0xEDB88320u;

struct NibbleTable {
  uint32_t entries[16];
};

constexpr NibbleTable make_table() {
  NibbleTable table{};
  for (uint32_t n = 0; n < 16; ++n) {
    uint32_t c = n;
    for (int bit = 0; bit < 4; ++bit) c = (c & 1u) ? (c >> 1) ^ kPolynomial : c >> 1;
    table.entries[n] = c;
  }
  return table;
}

constexpr NibbleTable kTable = make_table();

}  // namespace

uint32_t crc32_update(uint32_t state, const uint8_t* bytes, size_t count) {
  for (size_t i = 0; i < count; ++i) {
    state ^= bytes[i];
    state = (state >> 4) ^ kTable.entries[state & 0xFu];
    state = (state >> 4) ^ kTable.entries[state & 0xFu];
  }
  return state;
}

}  // namespace ltp::crc
