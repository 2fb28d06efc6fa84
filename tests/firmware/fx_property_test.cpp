// Property tests of the fixed-point core against a wider reference: for each operation and
// format, a million random operand pairs (log-uniform magnitudes, so every scale from 1 LSB to
// saturation is hit, plus the extreme values) compared with the exact result. The reference is
// computed in long double, whose 64-bit mantissa holds every 62-bit product and 63-bit sum of
// this core exactly, so the checks are exact:
//   * in range: |result - exact| <= 0.5 LSB, and ties round up (result - exact != -0.5);
//   * out of range: the result is exactly max() or min().
// The same checker is run on deliberately wrong implementations (truncation, ties down,
// wrap-around) and must catch each: the test is shown to be able to fail.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <string>

#include "ltp/fx/q.hpp"

namespace {

using namespace ltp::fx;

constexpr int kPairs = 1'000'000;
static_assert(std::numeric_limits<long double>::digits >= 64,
              "the exact reference needs an x87-style 64-bit long double mantissa");

// Operand source: log-uniform magnitudes with random sign, 1/64 of the time an extreme value.
class Operands {
 public:
  explicit Operands(uint64_t seed) : rng_(seed) {}
  int32_t next() {
    const uint64_t r = rng_();
    if ((r & 63u) == 0) {
      constexpr int32_t kExtremes[] = {0,           1,           -1,      kRawMax,   kRawMin,
                                       kRawMax - 1, kRawMin + 1, 1 << 16, -(1 << 16)};
      return kExtremes[(r >> 6) % std::size(kExtremes)];
    }
    const int width = static_cast<int>((r >> 8) % 32);
    const uint32_t bits = static_cast<uint32_t>(r >> 32);
    const int64_t magnitude = width == 0 ? 0 : (bits >> (32 - width));
    return static_cast<int32_t>(((r >> 16) & 1u) ? -magnitude : magnitude);
  }

 private:
  std::mt19937_64 rng_;
};

struct Tally {
  int64_t in_range = 0;
  int64_t saturated = 0;
  int64_t failures = 0;
  long double worst_error_lsb = 0;
  std::string first_failure;
};

// Checks one result against the exact value, both in output LSB.
void check_rounded(Tally& t, int32_t result, long double exact, const std::string& what) {
  auto fail = [&](const std::string& why) {
    if (t.failures++ == 0) t.first_failure = what + ": " + why;
  };
  if (exact >= static_cast<long double>(kRawMax) + 0.5L) {
    ++t.saturated;
    if (result != kRawMax) fail("expected saturation at max, got " + std::to_string(result));
    return;
  }
  if (exact < static_cast<long double>(kRawMin) - 0.5L) {
    ++t.saturated;
    if (result != kRawMin) fail("expected saturation at min, got " + std::to_string(result));
    return;
  }
  if (exact > static_cast<long double>(kRawMax) || exact < static_cast<long double>(kRawMin)) {
    // Within half an LSB outside the range: the rounded value is the bound itself.
    ++t.saturated;
    const int32_t bound = exact > 0 ? kRawMax : kRawMin;
    if (result != bound) fail("expected the bound " + std::to_string(bound));
    return;
  }
  ++t.in_range;
  const long double error = static_cast<long double>(result) - exact;
  if (std::fabs(error) > t.worst_error_lsb) t.worst_error_lsb = std::fabs(error);
  if (error > 0.5L || error < -0.5L)
    fail("error " + std::to_string(static_cast<double>(error)) + " LSB");
  else if (error == -0.5L)
    fail("tie rounded down");
}

long double exact_shift(long double v, int shift) {
  return std::ldexp(v, -shift);
}

template <int Out, int A, int B, class MulFn>
Tally run_mul(MulFn mul_fn, uint64_t seed) {
  Operands ops(seed);
  Tally t;
  for (int i = 0; i < kPairs; ++i) {
    const auto a = Q<A>::from_raw(ops.next());
    const auto b = Q<B>::from_raw(ops.next());
    const long double exact =
        exact_shift(static_cast<long double>(int64_t{a.raw()} * b.raw()), A + B - Out);
    check_rounded(t, mul_fn(a, b).raw(), exact,
                  "mul(" + std::to_string(a.raw()) + ", " + std::to_string(b.raw()) + ")");
  }
  return t;
}

template <int Out, int A, int B>
Tally run_mac(uint64_t seed) {
  Operands ops(seed);
  Tally t;
  for (int i = 0; i < kPairs; ++i) {
    const auto acc = Q<Out>::from_raw(ops.next());
    const auto a = Q<A>::from_raw(ops.next());
    const auto b = Q<B>::from_raw(ops.next());
    constexpr int s = A + B - Out;
    const long double exact = static_cast<long double>(acc.raw()) +
                              exact_shift(static_cast<long double>(int64_t{a.raw()} * b.raw()), s);
    check_rounded(t, mac<Out>(acc, a, b).raw(), exact, "mac");
  }
  return t;
}

template <int F>
Tally run_add_sub(bool subtract, uint64_t seed) {
  Operands ops(seed);
  Tally t;
  for (int i = 0; i < kPairs; ++i) {
    const auto a = Q<F>::from_raw(ops.next());
    const auto b = Q<F>::from_raw(ops.next());
    const long double exact = subtract ? static_cast<long double>(a.raw()) - b.raw()
                                       : static_cast<long double>(a.raw()) + b.raw();
    check_rounded(t, (subtract ? sub(a, b) : add(a, b)).raw(), exact, subtract ? "sub" : "add");
  }
  return t;
}

template <int To, int From>
Tally run_convert(uint64_t seed) {
  Operands ops(seed);
  Tally t;
  for (int i = 0; i < kPairs; ++i) {
    const auto a = Q<From>::from_raw(ops.next());
    check_rounded(t, convert<To>(a).raw(), exact_shift(a.raw(), From - To), "convert");
  }
  return t;
}

// `can_saturate`: whether the operation's range can be exceeded often enough for the operand
// mix to reach it (it cannot for a narrowing conversion, and Q31 * Q31 only for min * min).
void expect_clean(const Tally& t, bool can_saturate = true) {
  EXPECT_EQ(t.failures, 0) << t.first_failure;
  EXPECT_LE(t.worst_error_lsb, 0.5L);
  // The operand mix must exercise both regimes, or the test proves little.
  EXPECT_GT(t.in_range, kPairs / 10);
  if (can_saturate) {
    EXPECT_GT(t.saturated, 100);
  }
}

template <int Out, int A, int B>
struct MulFormat {
  static Q<Out> apply(Q<A> a, Q<B> b) { return mul<Out>(a, b); }
};

TEST(FixedPointProperty, MulQ16Q16ToQ16) {
  expect_clean(run_mul<16, 16, 16>(MulFormat<16, 16, 16>::apply, 1));
}
TEST(FixedPointProperty, MulQ24Q16ToQ16) {
  expect_clean(run_mul<16, 24, 16>(MulFormat<16, 24, 16>::apply, 2));
}
TEST(FixedPointProperty, MulQ30Q30ToQ30) {
  expect_clean(run_mul<30, 30, 30>(MulFormat<30, 30, 30>::apply, 3));
}
TEST(FixedPointProperty, MulQ30Q16ToQ16) {
  expect_clean(run_mul<16, 30, 16>(MulFormat<16, 30, 16>::apply, 4));
}
TEST(FixedPointProperty, MulQ8Q8ToQ24) {
  expect_clean(run_mul<24, 8, 8>(MulFormat<24, 8, 8>::apply, 5));
}
TEST(FixedPointProperty, MulQ0Q0ToQ0) {
  expect_clean(run_mul<0, 0, 0>(MulFormat<0, 0, 0>::apply, 6));
}
TEST(FixedPointProperty, MulQ31Q31ToQ31) {
  expect_clean(run_mul<31, 31, 31>(MulFormat<31, 31, 31>::apply, 7), false);
}

TEST(FixedPointProperty, MacQ16PlusQ24TimesQ16) {
  expect_clean(run_mac<16, 24, 16>(11));
}
TEST(FixedPointProperty, MacQ30PlusQ30TimesQ30) {
  expect_clean(run_mac<30, 30, 30>(12));
}
TEST(FixedPointProperty, MacQ16PlusQ16TimesQ16) {
  expect_clean(run_mac<16, 16, 16>(13));
}

TEST(FixedPointProperty, AddQ16) {
  expect_clean(run_add_sub<16>(false, 21));
}
TEST(FixedPointProperty, SubQ16) {
  expect_clean(run_add_sub<16>(true, 22));
}
TEST(FixedPointProperty, AddQ30) {
  expect_clean(run_add_sub<30>(false, 23));
}
TEST(FixedPointProperty, SubQ0) {
  expect_clean(run_add_sub<0>(true, 24));
}

// Conversions to fewer fraction bits round; to more bits they saturate.
TEST(FixedPointProperty, ConvertQ30ToQ16) {
  expect_clean(run_convert<16, 30>(31), false);
}
TEST(FixedPointProperty, ConvertQ16ToQ24) {
  expect_clean(run_convert<24, 16>(32));
}
TEST(FixedPointProperty, ConvertQ16ToQ0) {
  expect_clean(run_convert<0, 16>(33), false);
}

// ---- the checker catches wrong implementations -------------------------------------------

Q16 mul_truncating(Q16 a, Q16 b) {  // floor instead of round: up to 1 LSB off
  const int64_t p = int64_t{a.raw()} * b.raw();
  return Q16::from_raw(saturate_i32(p >> 16));
}
Q16 mul_ties_down(Q16 a, Q16 b) {  // rounds to nearest, but ties toward -infinity
  const int64_t p = int64_t{a.raw()} * b.raw();
  return Q16::from_raw(saturate_i32((p + (int64_t{1} << 15) - 1) >> 16));
}
Q16 mul_wrapping(Q16 a, Q16 b) {  // correct rounding, but wraps instead of saturating
  const int64_t p = int64_t{a.raw()} * b.raw();
  return Q16::from_raw(static_cast<int32_t>(
      static_cast<uint32_t>(static_cast<uint64_t>((p + (int64_t{1} << 15)) >> 16))));
}

TEST(FixedPointPropertyChecker, CatchesTruncatingMultiply) {
  EXPECT_GT((run_mul<16, 16, 16>(mul_truncating, 1).failures), 1000);
}
TEST(FixedPointPropertyChecker, CatchesTiesRoundedDown) {
  EXPECT_GT((run_mul<16, 16, 16>(mul_ties_down, 1).failures), 10);
}
TEST(FixedPointPropertyChecker, CatchesWrapAroundInsteadOfSaturation) {
  EXPECT_GT((run_mul<16, 16, 16>(mul_wrapping, 1).failures), 100);
}

// ---- conversions of constants --------------------------------------------------------------

TEST(FixedPointConstants, FromRealRoundsToNearestAtCompileTime) {
  static_assert(Q16::from_real(0.8).raw() == 52429);  // 52428.8
  static_assert(Q16::from_real(-0.8).raw() == -52429);
  static_assert(Q30::from_real(1.0).raw() == (1 << 30));
  static_assert(Q30::from_real(-2.0).raw() == kRawMin);
  EXPECT_DOUBLE_EQ(Q16::from_real(1.5).to_double(), 1.5);
}

TEST(FixedPointConstants, RunTimeConversionSaturatesAndMapsNanToZero) {
  EXPECT_EQ(Q16::from_double_saturating(1e12), Q16::max());
  EXPECT_EQ(Q16::from_double_saturating(-1e12), Q16::min());
  EXPECT_EQ(Q16::from_double_saturating(std::numeric_limits<double>::quiet_NaN()), Q16::zero());
  EXPECT_EQ(Q16::from_double_saturating(std::numeric_limits<double>::infinity()), Q16::max());
  EXPECT_EQ(Q16::from_double_saturating(-std::numeric_limits<double>::infinity()), Q16::min());
  EXPECT_EQ(Q16::from_double_saturating(2.5 / 65536.0).raw(), 3);  // ties away from zero
  EXPECT_EQ(Q16::from_double_saturating(-2.5 / 65536.0).raw(), -3);
}

}  // namespace
