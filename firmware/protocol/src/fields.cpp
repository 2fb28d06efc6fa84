#include "ltp/protocol/fields.hpp"

namespace ltp::protocol {

// Byte-wise: at most 5 bytes per signal (32 bits at any offset) instead of one step per bit.
void put_bits(uint8_t* payload, uint16_t start_bit, uint8_t bit_count, uint32_t value) {
  uint32_t bit = start_bit;
  uint32_t done = 0;
  while (done < bit_count) {
    const uint32_t offset = bit % 8;
    const uint32_t room = 8 - offset;
    const uint32_t n = room < bit_count - done ? room : bit_count - done;
    const uint32_t mask = ((1u << n) - 1u) << offset;
    const uint32_t bits = ((value >> done) << offset) & mask;
    payload[bit / 8] = static_cast<uint8_t>((payload[bit / 8] & ~mask) | bits);
    bit += n;
    done += n;
  }
}

uint32_t get_bits(const uint8_t* payload, uint16_t start_bit, uint8_t bit_count) {
  uint32_t value = 0;
  uint32_t bit = start_bit;
  uint32_t done = 0;
  while (done < bit_count) {
    const uint32_t offset = bit % 8;
    const uint32_t room = 8 - offset;
    const uint32_t n = room < bit_count - done ? room : bit_count - done;
    const uint32_t bits = (uint32_t{payload[bit / 8]} >> offset) & ((1u << n) - 1u);
    value |= bits << done;
    bit += n;
    done += n;
  }
  return value;
}

int64_t raw_from_fixed(const SignalSpec& s, int32_t value_raw, int frac_bits) {
  if (value_raw == kNoValueRaw) return s.has_no_value ? raw_no_value(s) : raw_min(s);
  // raw = value * 2^-F / 2^e = value_raw * 2^-(F + e), rounded half up.
  const int shift = frac_bits + s.lsb_exponent;
  int64_t raw = value_raw;
  if (shift > 0) {
    raw = (raw + (int64_t{1} << (shift - 1))) >> shift;
  } else if (shift < 0) {
    raw = raw * (int64_t{1} << -shift);
  }
  if (raw < raw_min(s)) return raw_min(s);
  if (raw > raw_max(s)) return raw_max(s);
  return raw;
}

int32_t fixed_from_raw(const SignalSpec& s, int64_t raw, int frac_bits) {
  if (s.has_no_value && raw == raw_no_value(s)) return kNoValueRaw;
  const int shift = frac_bits + s.lsb_exponent;
  const int64_t q = shift >= 0 ? raw * (int64_t{1} << shift) : raw >> -shift;
  // A value that saturates must not become the "no value" code.
  const int32_t v = fx::saturate_i32(q);
  return v == kNoValueRaw ? kNoValueRaw + 1 : v;
}

void encode_q16(uint8_t* payload, const SignalSpec& s, fx::Q16 value) {
  put_bits(payload, s.start_bit, s.bit_count, static_cast<uint32_t>(raw_from_q16(s, value)));
}

int64_t decode_raw(const uint8_t* payload, const SignalSpec& s) {
  const uint32_t bits = get_bits(payload, s.start_bit, s.bit_count);
  int64_t raw = bits;
  if (s.is_signed && s.bit_count < 33 && ((bits >> (s.bit_count - 1)) & 1u) != 0) {
    raw -= int64_t{1} << s.bit_count;  // sign-extend
  }
  return raw;
}

fx::Q16 decode_q16(const uint8_t* payload, const SignalSpec& s) {
  return q16_from_raw(s, decode_raw(payload, s));
}

void encode_uint(uint8_t* payload, const SignalSpec& s, uint32_t value) {
  const uint32_t top = static_cast<uint32_t>(raw_max(s));
  put_bits(payload, s.start_bit, s.bit_count, value > top ? top : value);
}

uint32_t decode_uint(const uint8_t* payload, const SignalSpec& s) {
  return get_bits(payload, s.start_bit, s.bit_count);
}

}  // namespace ltp::protocol
