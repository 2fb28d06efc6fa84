// Property tests of the fixed-point helpers the joint module adds to the core: ScaleFactor
// (run-time constants with a normalized mantissa) and the table sigmoid. References are exact
// (long double, whose 64-bit mantissa holds every product here) or std::exp.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>

#include "ltp/fx/scale.hpp"
#include "ltp/fx/sigmoid.hpp"

namespace {

using namespace ltp::fx;

long double exact_value(const ScaleFactor& s) {
  return std::ldexp(static_cast<long double>(s.mantissa()), -s.shift());
}

TEST(ScaleFactor, RatioIsNormalizedAndWithinHalfAUnitOfTheMantissa) {
  std::mt19937_64 rng(7);
  for (int i = 0; i < 200000; ++i) {
    const uint64_t num = rng() >> (rng() % 64);
    const uint64_t den = (rng() >> (rng() % 64)) | 1u;
    bool ok = false;
    const ScaleFactor s = ScaleFactor::ratio(num, den, &ok);
    const long double exact = static_cast<long double>(num) / static_cast<long double>(den);
    if (exact >= 2147483647.5L) {
      EXPECT_FALSE(ok) << num << "/" << den;
      continue;
    }
    ASSERT_TRUE(ok) << num << "/" << den;
    if (num == 0) {
      EXPECT_EQ(s.mantissa(), 0);
      continue;
    }
    const long double unit = std::ldexp(1.0L, -s.shift());
    EXPECT_LE(std::fabs(exact_value(s) - exact), 0.5L * unit + 1e-30L) << num << "/" << den;
    if (s.shift() < ScaleFactor::kMaxShift) {
      EXPECT_GE(s.mantissa(), 1 << 30) << num << "/" << den;  // normalized: 31 significant bits
    }
    EXPECT_GE(s.shift(), 0);
  }
}

TEST(ScaleFactor, RejectsDivisionByZeroAndValuesBeyondTheMantissa) {
  bool ok = true;
  EXPECT_EQ(ScaleFactor::ratio(1, 0, &ok), ScaleFactor{});
  EXPECT_FALSE(ok);
  ScaleFactor::ratio(uint64_t{1} << 31, 1, &ok);
  EXPECT_FALSE(ok);
  const ScaleFactor largest = ScaleFactor::ratio((uint64_t{1} << 31) - 1, 1, &ok);
  EXPECT_TRUE(ok);
  EXPECT_EQ(largest.mantissa(), 2147483647);
  EXPECT_EQ(largest.shift(), 0);
}

TEST(ScaleFactor, ApplyRoundsHalfUpExactlyForEveryOperandScale) {
  std::mt19937_64 rng(11);
  for (int i = 0; i < 200000; ++i) {
    const ScaleFactor s = ScaleFactor::ratio(rng() >> (rng() % 64), (rng() >> (rng() % 64)) | 1u);
    const auto x =
        static_cast<int32_t>(static_cast<uint32_t>(rng()) >> (rng() % 32)) * ((rng() & 1) ? -1 : 1);
    const long double exact = static_cast<long double>(x) * exact_value(s);
    const long double expected = std::floor(exact + 0.5L);
    ASSERT_EQ(static_cast<long double>(s.apply_wide(x)), expected)
        << x << " * " << s.mantissa() << "/2^" << s.shift();
    const long double saturated =
        std::clamp(expected, static_cast<long double>(kRawMin), static_cast<long double>(kRawMax));
    ASSERT_EQ(static_cast<long double>(s.apply(x)), saturated);
  }
  const ScaleFactor big = ScaleFactor::ratio((uint64_t{1} << 31) - 1, 1);
  EXPECT_EQ(big.apply(kRawMin), kRawMin);
  EXPECT_EQ(big.apply(kRawMax), kRawMax);
  EXPECT_EQ(big.apply_wide(kRawMin), int64_t{kRawMin} * 2147483647);
}

// Error of the table sigmoid over every Q16 input in [-20, 20]: the bound the header states.
TEST(Sigmoid, EveryQ16InputWithinTheStatedErrorOfStdExp) {
  double worst = 0;
  double worst_at = 0;
  for (int32_t raw = -20 * 65536; raw <= 20 * 65536; ++raw) {
    const double x = raw / 65536.0;
    const double exact = 1.0 / (1.0 + std::exp(-x));
    const double error = std::fabs(sigmoid(Q16::from_raw(raw)).to_double() - exact);
    if (error > worst) {
      worst = error;
      worst_at = x;
    }
  }
  RecordProperty("worst_error", std::to_string(worst));
  EXPECT_LE(worst, 4.8e-5) << "at x = " << worst_at;
  // The interpolation bound h^2/8 max|sigma''| = 4.70e-5 is nearly reached: the table is not
  // accidentally finer than stated either (else the header's figure would be wrong).
  EXPECT_GE(worst, 4.0e-5);
}

TEST(Sigmoid, ExactSymmetryMonotonicityAndSaturation) {
  for (int32_t raw = 0; raw <= 17 * 65536; raw += 7) {
    const int32_t up = sigmoid(Q16::from_raw(raw)).raw();
    const int32_t down = sigmoid(Q16::from_raw(-raw)).raw();
    ASSERT_EQ(int64_t{up} + down, int64_t{1} << 30) << raw;
    ASSERT_LE(sigmoid(Q16::from_raw(raw)).raw(), sigmoid(Q16::from_raw(raw + 7)).raw());
  }
  EXPECT_EQ(sigmoid(Q16::max()).raw(), 1 << 30);
  EXPECT_EQ(sigmoid(Q16::min()).raw(), 0);
  EXPECT_EQ(sigmoid(Q16::zero()).raw(), 1 << 29);
}

}  // namespace
