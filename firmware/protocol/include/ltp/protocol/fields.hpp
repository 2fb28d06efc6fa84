// Scaled-integer signals inside a frame's payload.
//
// A signal is `bit_count` bits starting at `start_bit`, packed little-endian (Intel order, bit
// k of the payload is bit k % 8 of byte k / 8), the raw integer standing for raw * 2^lsb_exponent
// units. Every resolution is a power of two, so a signal converts to and from the firmware's
// fixed-point values (Q16, and the finer Q24/Q26 of momentum and inertia) by a shift, exactly,
// and its DBC factor is an exact decimal. The torque and momentum signals' exponents are set per
// joint (messages.hpp WireScales): the tables hold the defaults, `with_lsb` a joint's copy.
//
// Encoding saturates to the signal's range; for signals that can carry "no value", the most
// negative raw code (signed) or the largest (unsigned) is reserved for it and the range
// excludes it. In Q16 terms "no value" is Q16::min(), which lies outside every signal's range.
#pragma once

#include <cstdint>

#include "ltp/fx/q.hpp"

namespace ltp::protocol {

struct SignalSpec {
  const char* name;
  const char* unit;  // "" for dimensionless
  uint16_t start_bit;
  uint8_t bit_count;  // 1..32
  bool is_signed;
  int8_t lsb_exponent;  // one raw step is 2^lsb_exponent units
  bool has_no_value;    // the reserved code means "no value"
};

inline constexpr fx::Q16 kNoValue = fx::Q16::min();
// "No value" in any fixed-point format: the most negative raw value (INT32_MIN).
inline constexpr int32_t kNoValueRaw = INT32_MIN;

// A copy of a signal with another resolution (a joint's wire scale).
constexpr SignalSpec with_lsb(SignalSpec s, int8_t lsb_exponent) {
  s.lsb_exponent = lsb_exponent;
  return s;
}

// Raw code range of a signal (the "no value" code excluded).
constexpr int64_t raw_min(const SignalSpec& s) {
  if (!s.is_signed) return 0;
  const int64_t lowest = -(int64_t{1} << (s.bit_count - 1));
  return s.has_no_value ? lowest + 1 : lowest;
}
constexpr int64_t raw_max(const SignalSpec& s) {
  const int64_t highest =
      s.is_signed ? (int64_t{1} << (s.bit_count - 1)) - 1 : (int64_t{1} << s.bit_count) - 1;
  return (!s.is_signed && s.has_no_value) ? highest - 1 : highest;
}
// The largest and smallest values a signal carries, in its unit (raw_max / raw_min x its LSB).
constexpr double signal_max(const SignalSpec& s) {
  double lsb = 1.0;
  for (int e = s.lsb_exponent; e < 0; ++e) lsb *= 0.5;
  for (int e = s.lsb_exponent; e > 0; --e) lsb *= 2.0;
  return static_cast<double>(raw_max(s)) * lsb;
}
constexpr double signal_min(const SignalSpec& s) {
  double lsb = 1.0;
  for (int e = s.lsb_exponent; e < 0; ++e) lsb *= 0.5;
  for (int e = s.lsb_exponent; e > 0; --e) lsb *= 2.0;
  return static_cast<double>(raw_min(s)) * lsb;
}
constexpr int64_t raw_no_value(const SignalSpec& s) {
  return s.is_signed ? -(int64_t{1} << (s.bit_count - 1)) : (int64_t{1} << s.bit_count) - 1;
}

// Writes/reads `bit_count` bits at `start_bit` of a payload (two's complement for signed).
void put_bits(uint8_t* payload, uint16_t start_bit, uint8_t bit_count, uint32_t value);
uint32_t get_bits(const uint8_t* payload, uint16_t start_bit, uint8_t bit_count);

// Raw code of a fixed-point value with `frac_bits` fraction bits (its raw integer stands for
// raw * 2^-frac_bits): rounded half up to the signal's resolution, saturated to its range;
// kNoValueRaw gives the reserved code (or, for a signal without one, the range's minimum).
int64_t raw_from_fixed(const SignalSpec& s, int32_t value_raw, int frac_bits);
// The fixed-point raw value of a raw code, saturated to int32 (exact where the signal's LSB is
// at least 2^-frac_bits and its range fits the format); the reserved code gives kNoValueRaw.
int32_t fixed_from_raw(const SignalSpec& s, int64_t raw, int frac_bits);

inline int64_t raw_from_q16(const SignalSpec& s, fx::Q16 value) {
  return raw_from_fixed(s, value.raw(), 16);
}
inline fx::Q16 q16_from_raw(const SignalSpec& s, int64_t raw) {
  return fx::Q16::from_raw(fixed_from_raw(s, raw, 16));
}

void encode_q16(uint8_t* payload, const SignalSpec& s, fx::Q16 value);
fx::Q16 decode_q16(const uint8_t* payload, const SignalSpec& s);
template <int F>
void encode_fixed(uint8_t* payload, const SignalSpec& s, fx::Q<F> value) {
  put_bits(payload, s.start_bit, s.bit_count,
           static_cast<uint32_t>(raw_from_fixed(s, value.raw(), F)));
}
int64_t decode_raw(const uint8_t* payload, const SignalSpec& s);  // sign-extended
template <int F>
fx::Q<F> decode_fixed(const uint8_t* payload, const SignalSpec& s) {
  return fx::Q<F>::from_raw(fixed_from_raw(s, decode_raw(payload, s), F));
}
void encode_uint(uint8_t* payload, const SignalSpec& s, uint32_t value);  // saturating
uint32_t decode_uint(const uint8_t* payload, const SignalSpec& s);

}  // namespace ltp::protocol
