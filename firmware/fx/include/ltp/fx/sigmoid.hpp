// Fixed-point logistic function sigma(x) = 1 / (1 + exp(-x)), for the two-sigmoid friction
// model of the joint module.
//
// A table of sigma at x = i/16, i = 0..256 (x in [0, 16]) in Q30, built at compile time, and
// linear interpolation between its points; negative x uses sigma(-x) = 1 - sigma(x) (so the
// symmetry holds exactly), and |x| >= 16 gives exactly 1 (or 0). Error against the exact
// function, over every Q16 input: interpolation at most h^2/8 * max|sigma''| = 4.7e-5 for
// h = 1/16, truncation beyond 16 at most exp(-16) = 1.1e-7, table rounding 1e-9; measured
// 4.7e-5 (tests/firmware/fx_sigmoid_test.cpp checks all inputs against std::exp). The table
// is 1028 bytes of flash. Cost: one table lookup pair, one multiply, a few ALU operations.
#pragma once

#include <array>
#include <cstdint>

#include "ltp/fx/q.hpp"

namespace ltp::fx {

namespace detail {

// exp(-x) for 0 <= x <= 16 in double at compile time (std::exp is not constexpr): Taylor series
// of exp(-x / 32) to 25 terms, then squared five times. Relative error below 1e-14.
consteval double exp_negative(double x) {
  const double y = -x / 32.0;
  double term = 1.0;
  double sum = 1.0;
  for (int n = 1; n <= 25; ++n) {
    term *= y / n;
    sum += term;
  }
  for (int i = 0; i < 5; ++i) sum *= sum;
  return sum;
}

inline constexpr int kSigmoidStepBits = 4;                        // table step 2^-4
inline constexpr int kSigmoidPoints = 257;                        // x = 0 .. 16
inline constexpr int kSigmoidInterpBits = 16 - kSigmoidStepBits;  // Q16 bits below one step

consteval std::array<int32_t, kSigmoidPoints> make_sigmoid_table() {
  std::array<int32_t, kSigmoidPoints> table{};
  for (int i = 0; i < kSigmoidPoints; ++i) {
    const double x = i / 16.0;
    table[static_cast<std::size_t>(i)] = Q30::from_real(1.0 / (1.0 + exp_negative(x))).raw();
  }
  return table;
}

inline constexpr std::array<int32_t, kSigmoidPoints> kSigmoidTable = make_sigmoid_table();

}  // namespace detail

// sigma(x) for x in Q16, result in Q30 within [0, 1].
constexpr Q30 sigmoid(Q16 x) {
  constexpr int32_t kOne = int32_t{1} << 30;
  constexpr int32_t kLimitRaw = int32_t{16} << 16;
  const int32_t raw = x.raw();
  // |x| in uint32 (modulo 2^32: -INT32_MIN is 2^31, beyond the table like every |x| >= 16).
  const uint32_t m = raw < 0 ? 0u - static_cast<uint32_t>(raw) : static_cast<uint32_t>(raw);
  int32_t positive_half = kOne;
  if (m < static_cast<uint32_t>(kLimitRaw)) {
    const uint32_t index = m >> detail::kSigmoidInterpBits;
    const auto fraction = static_cast<int32_t>(m & ((1u << detail::kSigmoidInterpBits) - 1u));
    const int32_t y0 = detail::kSigmoidTable[index];
    // The table is increasing with steps below 2^30 / 64, so y1 - y0 fits int32 and the product
    // (below 2^36) is one 32x32 multiply; the sum stays below 2^30.
    const int32_t step = detail::kSigmoidTable[index + 1] - y0;
    const int64_t half = int64_t{1} << (detail::kSigmoidInterpBits - 1);
    positive_half =
        y0 + static_cast<int32_t>((mul_wide(step, fraction) + half) >> detail::kSigmoidInterpBits);
  }
  return Q30::from_raw(raw < 0 ? kOne - positive_half : positive_half);
}

}  // namespace ltp::fx
