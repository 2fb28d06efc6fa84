// Signal codec: bit packing, rounding, saturation and the "no value" code (fields.hpp).
#include <gtest/gtest.h>

#include <cstring>

#include "ltp/protocol/fields.hpp"

namespace ltp::protocol {
namespace {

using fx::Q16;

constexpr SignalSpec kSigned12{"s", "Nm", 5, 12, true, -6, true};         // +-32 Nm, 1/64 Nm
constexpr SignalSpec kUnsigned12{"u", "kg.m2", 3, 12, false, -10, true};  // 0..4 kg m2
constexpr SignalSpec kPlain8{"p", "", 8, 8, false, 0, false};

TEST(ProtocolFields, PutGetBitsAtEveryOffsetAndWidth) {
  for (uint16_t start = 0; start < 40; ++start) {
    for (uint8_t width = 1; width <= 32; ++width) {
      uint8_t payload[12];
      std::memset(payload, 0xA5, sizeof payload);
      const uint32_t value = 0x9E3779B9u & (width == 32 ? 0xFFFFFFFFu : ((1u << width) - 1u));
      put_bits(payload, start, width, value);
      ASSERT_EQ(get_bits(payload, start, width), value) << start << " " << int{width};
      // Bits outside the signal are untouched.
      uint8_t reference[12];
      std::memset(reference, 0xA5, sizeof reference);
      for (uint32_t bit = 0; bit < 96; ++bit) {
        if (bit >= start && bit < start + width) continue;
        ASSERT_EQ((payload[bit / 8] >> (bit % 8)) & 1, (reference[bit / 8] >> (bit % 8)) & 1)
            << bit;
      }
    }
  }
}

TEST(ProtocolFields, LittleEndianIntelOrder) {
  uint8_t payload[4] = {};
  put_bits(payload, 4, 12, 0xABC);
  EXPECT_EQ(payload[0], 0xC0);
  EXPECT_EQ(payload[1], 0xAB);
}

TEST(ProtocolFields, RangesExcludeTheNoValueCode) {
  EXPECT_EQ(raw_min(kSigned12), -2047);
  EXPECT_EQ(raw_max(kSigned12), 2047);
  EXPECT_EQ(raw_no_value(kSigned12), -2048);
  EXPECT_EQ(raw_min(kUnsigned12), 0);
  EXPECT_EQ(raw_max(kUnsigned12), 4094);
  EXPECT_EQ(raw_no_value(kUnsigned12), 4095);
  EXPECT_EQ(raw_max(kPlain8), 255);
}

TEST(ProtocolFields, RoundsHalfUpToTheResolution) {
  // 1/64 Nm steps: 0.5 step rounds up, just below rounds down, negative half rounds toward +inf.
  const int32_t step = 1 << 10;  // 2^-6 in Q16 raw
  EXPECT_EQ(raw_from_q16(kSigned12, Q16::from_raw(step * 3)), 3);
  EXPECT_EQ(raw_from_q16(kSigned12, Q16::from_raw(step * 3 + step / 2)), 4);
  EXPECT_EQ(raw_from_q16(kSigned12, Q16::from_raw(step * 3 + step / 2 - 1)), 3);
  EXPECT_EQ(raw_from_q16(kSigned12, Q16::from_raw(-step * 3 - step / 2)), -3);
  EXPECT_EQ(raw_from_q16(kSigned12, Q16::from_raw(-step * 3 - step / 2 - 1)), -4);
}

TEST(ProtocolFields, EncodeSaturatesToTheRange) {
  uint8_t payload[8] = {};
  encode_q16(payload, kSigned12, Q16::from_real(1000.0));
  EXPECT_EQ(decode_q16(payload, kSigned12), Q16::from_raw(2047 << 10));
  encode_q16(payload, kSigned12, Q16::from_real(-1000.0));
  EXPECT_EQ(decode_q16(payload, kSigned12), Q16::from_raw(-2047 << 10));  // not the no-value code
  encode_q16(payload, kSigned12, Q16::from_raw(fx::kRawMin + 1));  // the most negative real value
  EXPECT_EQ(decode_q16(payload, kSigned12), Q16::from_raw(-2047 << 10));
  encode_q16(payload, kUnsigned12, Q16::from_real(-1.0));
  EXPECT_EQ(decode_q16(payload, kUnsigned12), Q16::zero());
  encode_q16(payload, kUnsigned12, Q16::from_real(100.0));
  EXPECT_EQ(decode_q16(payload, kUnsigned12), Q16::from_raw(4094 << 6));
  encode_uint(payload, kPlain8, 300);
  EXPECT_EQ(decode_uint(payload, kPlain8), 255u);
}

TEST(ProtocolFields, NoValueRoundTrips) {
  uint8_t payload[8] = {};
  encode_q16(payload, kSigned12, kNoValue);
  EXPECT_EQ(get_bits(payload, kSigned12.start_bit, kSigned12.bit_count), 0x800u);
  EXPECT_EQ(decode_q16(payload, kSigned12), kNoValue);
  encode_q16(payload, kUnsigned12, kNoValue);
  EXPECT_EQ(decode_q16(payload, kUnsigned12), kNoValue);
  // A signal without the reserved code encodes "no value" as its minimum, a real value.
  constexpr SignalSpec kNoReserve{"n", "", 0, 8, true, -4, false};
  encode_q16(payload, kNoReserve, kNoValue);
  EXPECT_EQ(decode_q16(payload, kNoReserve), Q16::from_raw(-128 << 12));
}

TEST(ProtocolFields, EveryRawCodeRoundTripsExactly) {
  for (int64_t raw = raw_min(kSigned12); raw <= raw_max(kSigned12); ++raw) {
    const Q16 q = q16_from_raw(kSigned12, raw);
    ASSERT_EQ(raw_from_q16(kSigned12, q), raw);
    ASSERT_EQ(q.raw(), raw * 1024);
  }
  for (int64_t raw = 0; raw <= raw_max(kUnsigned12); ++raw) {
    ASSERT_EQ(raw_from_q16(kUnsigned12, q16_from_raw(kUnsigned12, raw)), raw);
  }
}

}  // namespace
}  // namespace ltp::protocol
