// Run-time constant factors with full relative precision: value = mantissa * 2^-shift.
//
// The joint module derives its per-tick constants (filter gains times the tick period, radians
// per encoder count, amperes per newton-metre, ...) from the parameter block when the block is
// loaded. Their magnitudes span many decades (1e-9 to 1e4) depending on the tick rate and the
// joint, so no single Q format holds them all precisely. A ScaleFactor keeps a 31-bit
// normalized mantissa in [2^30, 2^31) and a shift, so every factor is held to a relative error
// of at most 2^-31, and applying it is one 32x32->64 multiply and one rounded shift.
//
// Construction (ratio) runs only at parameter load: a bit-serial long division in integers,
// identical on every platform. Application is branch-light and has no undefined behaviour for
// any int32 operand.
#pragma once

#include <cstdint>

#include "ltp/fx/q.hpp"

namespace ltp::fx {

class ScaleFactor {
 public:
  static constexpr int kMaxShift = 62;

  constexpr ScaleFactor() = default;

  // num / den, rounded to 31 significant bits (half up). A value below 2^-62 keeps fewer
  // significant bits (absolute error <= 2^-63); num == 0 gives the zero factor. Returns
  // false in *ok (when given) and the zero factor if den == 0 or the value is >= 2^31, the
  // largest a factor can hold.
  static constexpr ScaleFactor ratio(uint64_t num, uint64_t den, bool* ok = nullptr) {
    if (ok != nullptr) *ok = true;
    if (den == 0 || num / den >= (uint64_t{1} << 31)) {
      if (ok != nullptr) *ok = false;
      return ScaleFactor{};
    }
    if (num == 0) return ScaleFactor{};
    uint64_t mantissa = num / den;
    uint64_t remainder = num % den;
    int shift = 0;
    // Bring further quotient bits in until the mantissa is normalized (or the shift runs out).
    // remainder < den <= 2^64 - 1; the doubling is done as a comparison to avoid overflow.
    while (mantissa < (uint64_t{1} << 30) && shift < kMaxShift) {
      const bool bit = remainder >= den - remainder;  // 2 * remainder >= den
      remainder = bit ? remainder - (den - remainder) : 2 * remainder;
      mantissa = 2 * mantissa + (bit ? 1u : 0u);
      ++shift;
    }
    // Round half up on the next bit (not past the largest mantissa at shift 0, where the
    // truncation error is below 2^-31 of the value anyway).
    const bool at_top = shift == 0 && mantissa == (uint64_t{1} << 31) - 1;
    if (remainder >= den - remainder && !at_top) {
      ++mantissa;
      if (mantissa == (uint64_t{1} << 31)) {
        mantissa >>= 1;
        --shift;
      }
    }
    return ScaleFactor(static_cast<int32_t>(mantissa), shift);
  }

  constexpr int32_t mantissa() const { return mantissa_; }
  constexpr int shift() const { return shift_; }
  constexpr double to_double() const {
    double v = mantissa_;
    for (int i = 0; i < shift_; ++i) v *= 0.5;
    return v;
  }

  // round(x * value), half up, as a 64-bit integer: exact for every int32 x (|x * mantissa| <
  // 2^62, so the rounding add cannot overflow).
  //
  // Written for a 32-bit core (one SMULL, then 32-bit operations only): for shift >= 32 the
  // result is floor((hi 2^32 + lo + 2^(s-1)) / 2^s) with hi, lo the product's words, which
  // equals floor((hi + 2^(s-33)) / 2^(s-32)) exactly (lo / 2^32 < 1 cannot carry past an
  // integer floor), and |hi| < 2^30 so the sum fits; for shift < 32 the rounded product is
  // shifted as two words. Bit-identical to (product + 2^(s-1)) >> s (tests/firmware check it).
  constexpr int64_t apply_wide(int32_t x) const {
    const int64_t product = mul_wide(x, mantissa_);
    if (shift_ >= 32) return high_word_result(product);
    if (shift_ == 0) return product;
    const uint64_t biased = static_cast<uint64_t>(product) + (uint32_t{1} << (shift_ - 1));
    const auto lo = static_cast<uint32_t>(biased);
    const auto hi = static_cast<uint32_t>(biased >> 32);
    const uint32_t result_lo = (lo >> shift_) | (hi << (32 - shift_));
    const int32_t result_hi = static_cast<int32_t>(hi) >> shift_;  // arithmetic: the sign stays
    return static_cast<int64_t>((static_cast<uint64_t>(static_cast<uint32_t>(result_hi)) << 32) |
                                result_lo);
  }

  // round(x * value), half up, saturated to int32 (for shift >= 32 the result always fits).
  constexpr int32_t apply(int32_t x) const {
    if (shift_ >= 32) return high_word_result(mul_wide(x, mantissa_));
    return saturate_i32(apply_wide(x));
  }

  friend constexpr bool operator==(ScaleFactor a, ScaleFactor b) {
    return a.mantissa_ == b.mantissa_ && a.shift_ == b.shift_;
  }

 private:
  constexpr ScaleFactor(int32_t mantissa, int shift) : mantissa_(mantissa), shift_(shift) {}

  // shift_ >= 32 only.
  constexpr int32_t high_word_result(int64_t product) const {
    const auto hi = static_cast<int32_t>(product >> 32);
    if (shift_ == 32) return hi + static_cast<int32_t>(static_cast<uint32_t>(product) >> 31);
    return (hi + (int32_t{1} << (shift_ - 33))) >> (shift_ - 32);
  }

  int32_t mantissa_ = 0;
  int shift_ = 0;
};

}  // namespace ltp::fx
