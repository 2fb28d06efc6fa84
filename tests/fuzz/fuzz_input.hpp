// Turning fuzzer bytes into CAN frames. The mapping is biased toward the identifiers a target
// decodes (so the fuzzer gets past the identifier check quickly) but reaches every identifier,
// every format flag and every length, including lengths no frame format allows.
#pragma once

#include <cstddef>
#include <cstdint>

#include "ltp/protocol/frame.hpp"
#include "ltp/protocol/messages.hpp"

namespace ltp::fuzz {

class Input {
 public:
  Input(const uint8_t* data, size_t size) : data_(data), size_(size) {}
  bool empty() const { return at_ >= size_; }
  uint8_t byte() { return at_ < size_ ? data_[at_++] : 0; }
  uint16_t u16() { return static_cast<uint16_t>(byte() | (byte() << 8)); }

  // Wire scales anywhere in the protocol's ranges (a joint's parameter block states them).
  protocol::WireScales scales() {
    const auto in_range = [this](int lo, int hi) {
      return static_cast<int8_t>(lo + byte() % (hi - lo + 1));
    };
    protocol::WireScales w;
    w.torque_lsb_exponent =
        in_range(protocol::kTorqueLsbExponentMin, protocol::kTorqueLsbExponentMax);
    w.momentum_lsb_exponent =
        in_range(protocol::kMomentumLsbExponentMin, protocol::kMomentumLsbExponentMax);
    w.inertia_min_exponent =
        in_range(protocol::kInertiaMinExponentMin, protocol::kInertiaMinExponentMax);
    return w;
  }

  // One frame: a flags byte, an identifier (near `base` or anywhere), a length, the data.
  protocol::CanFrame frame(uint32_t base) {
    protocol::CanFrame f;
    const uint8_t flags = byte();
    f.extended =
        (flags & 0x01) != 0 && (flags & 0x02) != 0;  // rarely: most of the protocol is 11-bit
    f.fd = (flags & 0x04) != 0;
    f.bit_rate_switch = (flags & 0x08) != 0;
    if ((flags & 0x10) != 0) {
      f.id = (u16() | (uint32_t{byte()} << 16)) &
             (f.extended ? protocol::kMaxExtendedId : protocol::kMaxStandardId);
    } else {
      f.id = (base + (flags >> 5) + protocol::kMaxStandardId - 2) %
             (protocol::kMaxStandardId + 1);  // base - 2 .. base + 5
    }
    const uint8_t length = byte();
    f.length =
        (flags & 0x02) != 0 ? length : static_cast<uint8_t>(length % (protocol::kFdMaxLength + 1));
    const uint8_t copy = f.length < protocol::kFdMaxLength ? f.length : protocol::kFdMaxLength;
    for (uint8_t i = 0; i < copy; ++i) f.data[i] = byte();
    return f;
  }

 private:
  const uint8_t* data_;
  size_t size_;
  size_t at_ = 0;
};

// A failed invariant: abort so that libFuzzer records the input.
[[noreturn]] void fail(const char* what);

}  // namespace ltp::fuzz

#define LTP_FUZZ_CHECK(cond)               \
  do {                                     \
    if (!(cond)) ::ltp::fuzz::fail(#cond); \
  } while (false)
