// Fixed-point numeric core of the joint firmware.
//
// A value of type Q<F> is a signed 32-bit integer `raw` that stands for raw * 2^-F: F is the
// number of fractional bits and is part of the type, so a Q<16> (range +-32768, step 1.5e-5)
// cannot be mixed with a Q<24> by accident. Every arithmetic operation here
//
//   * saturates: a result beyond the format's range becomes exactly Q<F>::max() or Q<F>::min();
//   * rounds to nearest, ties toward +infinity ("round half up"): the exact result is computed
//     in a 64-bit intermediate, 2^(s-1) is added and the sum is shifted right arithmetically by
//     s bits, i.e. the result is floor(exact + 1/2). The error of one rounded operation is in
//     (-0.5, +0.5] LSB of the output, +0.5 exactly on ties;
//   * has no undefined behaviour for any operand: no signed overflow (64-bit intermediates are
//     bounded, see the static_asserts), no shift by the width or more. C++20 defines >> of a
//     negative value as arithmetic (floor) shift; left shifts are written as multiplications.
//
// The code is header-only and branch-light so that the same source compiles to identical
// results on the host (simulation, tests) and on a Cortex-M4 (SMULL + a few ALU ops per
// multiply). It allocates nothing, throws nothing and uses no floating point except in the
// conversion helpers, which the firmware only calls at compile time (from_real is consteval).
#pragma once

#include <cstdint>
#include <limits>
#include <type_traits>

#if defined(__arm__) && defined(__ARM_FEATURE_DSP)
#include <arm_acle.h>
#define LTP_FX_HAVE_QADD 1
#else
#define LTP_FX_HAVE_QADD 0
#endif

namespace ltp::fx {

namespace detail {
// Deliberately not constexpr: reaching a call to it while evaluating a consteval function is a
// compile error, which is how an out-of-range constant is reported (throw is unavailable with
// -fno-exceptions).
void constant_out_of_range_for_q_format();
void constant_is_nan();
}  // namespace detail

inline constexpr int32_t kRawMax = std::numeric_limits<int32_t>::max();
inline constexpr int32_t kRawMin = std::numeric_limits<int32_t>::min();

// The exact 64-bit product of two int32 values. Written out because GCC for the Cortex-M4
// often loses track of the fact that an operand is a sign-extended 32-bit value (after a
// saturation, say) and emits a full 64x64 multiply (UMULL + 2 MLA + sign words) where one SMULL
// does; on that target this is the SMULL itself. Same value everywhere (the host and constant
// evaluation use the plain product), so results stay bit-identical.
constexpr int64_t mul_wide(int32_t a, int32_t b) {
#if defined(__arm__) && defined(__ARM_ARCH_7EM__)
  if (!std::is_constant_evaluated()) {
    uint32_t lo = 0;
    int32_t hi = 0;
    asm("smull %0, %1, %2, %3" : "=&r"(lo), "=&r"(hi) : "r"(a), "r"(b));
    return static_cast<int64_t>((static_cast<uint64_t>(static_cast<uint32_t>(hi)) << 32) | lo);
  }
#endif
  return int64_t{a} * int64_t{b};
}

// Clamps a 64-bit value into the int32 range.
constexpr int32_t saturate_i32(int64_t v) {
  const auto low = static_cast<int32_t>(v);
  if (static_cast<int64_t>(low) == v) return low;
  return v < 0 ? kRawMin : kRawMax;
}

// Shifts a 64-bit value right by `shift` bits with round-half-up, or left by -shift bits,
// and saturates to int32. Valid while |v| + 2^(shift-1) < 2^63 and -31 <= shift <= 62; the
// callers guarantee it at compile time through their format parameters.
constexpr int32_t round_shift_saturate(int64_t v, int shift) {
  if (shift > 0) {
    // Callers keep |v| + half below 2^63, so the sum cannot overflow int64.
    const int64_t half = int64_t{1} << (shift - 1);
    return saturate_i32((v + half) >> shift);
  }
  if (shift < 0) {
    const int left = -shift;
    // Saturate before scaling so the multiplication cannot overflow.
    if (v > (int64_t{kRawMax} >> left)) return kRawMax;
    if (v < (int64_t{kRawMin} >> left)) return kRawMin;
    return static_cast<int32_t>(v * (int64_t{1} << left));
  }
  return saturate_i32(v);
}

template <int FracBits>
class Q {
  static_assert(FracBits >= 0 && FracBits <= 31, "Q<F>: F must be in [0, 31]");

 public:
  static constexpr int kFracBits = FracBits;
  // 2^F as a double: the value of one unit; 1/kScale is the LSB.
  static constexpr double kScale = static_cast<double>(int64_t{1} << FracBits);

  constexpr Q() = default;

  static constexpr Q from_raw(int32_t raw) {
    Q q;
    q.raw_ = raw;
    return q;
  }
  static constexpr Q max() { return from_raw(kRawMax); }
  static constexpr Q min() { return from_raw(kRawMin); }
  static constexpr Q zero() { return from_raw(0); }
  static constexpr Q lsb() { return from_raw(1); }
  static constexpr double max_real() { return kRawMax / kScale; }
  static constexpr double min_real() { return kRawMin / kScale; }

  // Compile-time conversion of a real constant, rounded to nearest (ties away from zero).
  // A constant outside the format's range, or NaN, is a compile error.
  static consteval Q from_real(double value) {
    if (!(value == value)) detail::constant_is_nan();
    const double scaled = value * kScale;
    if (scaled > static_cast<double>(kRawMax) + 0.5 ||
        scaled < static_cast<double>(kRawMin) - 0.5) {
      detail::constant_out_of_range_for_q_format();
    }
    return from_raw(saturate_i32(round_half_away(scaled)));
  }

  // Run-time conversion for host-side code (parameter conversion, simulation, tests):
  // rounds to nearest (ties away from zero), saturates, and maps NaN to zero.
  static constexpr Q from_double_saturating(double value) {
    if (!(value == value)) return zero();
    const double scaled = value * kScale;
    if (scaled >= static_cast<double>(kRawMax)) return max();
    if (scaled <= static_cast<double>(kRawMin)) return min();
    return from_raw(static_cast<int32_t>(round_half_away(scaled)));
  }

  constexpr int32_t raw() const { return raw_; }
  constexpr double to_double() const { return raw_ / kScale; }

  friend constexpr bool operator==(Q a, Q b) { return a.raw_ == b.raw_; }
  friend constexpr bool operator!=(Q a, Q b) { return a.raw_ != b.raw_; }
  friend constexpr bool operator<(Q a, Q b) { return a.raw_ < b.raw_; }
  friend constexpr bool operator<=(Q a, Q b) { return a.raw_ <= b.raw_; }
  friend constexpr bool operator>(Q a, Q b) { return a.raw_ > b.raw_; }
  friend constexpr bool operator>=(Q a, Q b) { return a.raw_ >= b.raw_; }

 private:
  static constexpr int64_t round_half_away(double scaled) {
    // Only called with |scaled| < 2^31 + 1, so the cast is defined.
    return scaled >= 0 ? static_cast<int64_t>(scaled + 0.5) : -static_cast<int64_t>(-scaled + 0.5);
  }

  int32_t raw_ = 0;
};

// ---- saturating arithmetic -------------------------------------------------------------------

// On a core with the DSP extension (Cortex-M4) add, sub and neg are one QADD / QSUB, which
// saturate exactly as the portable 64-bit form does (same results; they also set the sticky Q
// flag, which nothing reads).
template <int F>
constexpr Q<F> add(Q<F> a, Q<F> b) {
#if LTP_FX_HAVE_QADD
  if (!std::is_constant_evaluated()) return Q<F>::from_raw(__qadd(a.raw(), b.raw()));
#endif
  return Q<F>::from_raw(saturate_i32(int64_t{a.raw()} + b.raw()));
}

template <int F>
constexpr Q<F> sub(Q<F> a, Q<F> b) {
#if LTP_FX_HAVE_QADD
  if (!std::is_constant_evaluated()) return Q<F>::from_raw(__qsub(a.raw(), b.raw()));
#endif
  return Q<F>::from_raw(saturate_i32(int64_t{a.raw()} - b.raw()));
}

// Negation saturates: -min() is max().
template <int F>
constexpr Q<F> neg(Q<F> a) {
#if LTP_FX_HAVE_QADD
  if (!std::is_constant_evaluated()) return Q<F>::from_raw(__qsub(0, a.raw()));
#endif
  return Q<F>::from_raw(saturate_i32(-int64_t{a.raw()}));
}

// |a|, saturating: abs(min()) is max().
template <int F>
constexpr Q<F> abs(Q<F> a) {
  return a.raw() < 0 ? neg(a) : a;
}

template <int F>
constexpr Q<F> clamp(Q<F> v, Q<F> lo, Q<F> hi) {
  return v < lo ? lo : (hi < v ? hi : v);
}

// a * b in the output format Out, rounded half up and saturated.
template <int Out, int A, int B>
constexpr Q<Out> mul(Q<A> a, Q<B> b) {
  constexpr int kShift = A + B - Out;
  static_assert(kShift >= -31 && kShift <= 62, "mul: output format too far from the product's");
  const int64_t product = mul_wide(a.raw(), b.raw());  // |product| <= 2^62
  return Q<Out>::from_raw(round_shift_saturate(product, kShift));
}

// Same-format multiply: a * b in Q<F>.
template <int F>
constexpr Q<F> mul(Q<F> a, Q<F> b) {
  return mul<F, F, F>(a, b);
}

// acc + a * b with one rounding at the end (the sum is formed exactly in 64 bits).
template <int Out, int A, int B>
constexpr Q<Out> mac(Q<Out> acc, Q<A> a, Q<B> b) {
  constexpr int kShift = A + B - Out;
  // acc * 2^kShift and the product are both below 2^62 in magnitude for kShift <= 31, so their
  // sum fits in int64 (worst cases: +-(2^63 - 2^31)).
  static_assert(kShift >= 0 && kShift <= 31,
                "mac: product must have 0..31 more fraction bits than acc");
  const int64_t product = mul_wide(a.raw(), b.raw());
  const int64_t sum = int64_t{acc.raw()} * (int64_t{1} << kShift) + product;
  return Q<Out>::from_raw(round_shift_saturate(sum, kShift));
}

// Change of format, rounded half up and saturated.
template <int To, int From>
constexpr Q<To> convert(Q<From> v) {
  return Q<To>::from_raw(round_shift_saturate(int64_t{v.raw()}, From - To));
}

// Integer times Q, saturated (e.g. encoder counts times radians per count).
template <int F>
constexpr Q<F> scale_int(Q<F> a, int32_t k) {
  return Q<F>::from_raw(saturate_i32(int64_t{a.raw()} * k));
}

// Common formats of the firmware. Names say the range they are chosen for.
using Q16 = Q<16>;  // torques [Nm], angles [rad], velocities [rad/s]: +-32768, step 1.5e-5
using Q24 = Q<24>;  // gains and ratios: +-128, step 6e-8
using Q30 = Q<30>;  // coefficients in [-2, 2): filter poles, fractions, step 9.3e-10

}  // namespace ltp::fx
