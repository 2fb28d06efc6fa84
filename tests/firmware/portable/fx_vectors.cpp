// Fixed-point core on random and edge-case vectors. Built for the host and for the Cortex-M4
// target; the OUT digests of both runs must be identical (checked by ctest), and the checks
// below must hold on each platform.
#include "ltp/fx/q.hpp"
#include "support/report.hpp"

namespace {

using namespace ltp::fx;
using ltp::test::Digest;
using ltp::test::Report;
using ltp::test::SplitMix64;

constexpr uint32_t kVectorsPerOperation = 100000;

template <class Op>
void stream(Report& report, const char* label, uint64_t seed, Op op) {
  SplitMix64 rng(seed);
  Digest digest;
  for (uint32_t i = 0; i < kVectorsPerOperation; ++i) {
    const int32_t a = rng.next_raw_log_uniform();
    const int32_t b = rng.next_raw_log_uniform();
    const int32_t c = rng.next_raw_log_uniform();
    digest.add_i32(op(a, b, c));
  }
  report.out(label, digest);
}

void edge_checks(Report& r) {
  // Compile-time constants round to nearest.
  static_assert(Q16::from_real(1.0).raw() == 65536);
  static_assert(Q16::from_real(-0.5).raw() == -32768);
  static_assert(Q30::from_real(0.8).raw() == 858993459);
  // Saturation exactly at the bounds.
  LTP_CHECK(r, add(Q16::max(), Q16::lsb()) == Q16::max());
  LTP_CHECK(r, sub(Q16::min(), Q16::lsb()) == Q16::min());
  LTP_CHECK(r, add(Q16::max(), Q16::zero()) == Q16::max());
  LTP_CHECK(r, neg(Q16::min()) == Q16::max());
  LTP_CHECK(r, abs(Q16::min()) == Q16::max());
  LTP_CHECK(r, mul(Q16::min(), Q16::min()) == Q16::max());
  LTP_CHECK(r, mul(Q16::max(), Q16::from_real(-2.0)) == Q16::min());
  LTP_CHECK(r, mul(Q16::from_real(2.0), Q16::from_real(3.0)) == Q16::from_real(6.0));
  // Round half up: 1 LSB * 0.5 is exactly half an LSB, rounds to 1; -half rounds to 0.
  LTP_CHECK(r, mul(Q16::lsb(), Q16::from_real(0.5)).raw() == 1);
  LTP_CHECK(r, mul(neg(Q16::lsb()), Q16::from_real(0.5)).raw() == 0);
  LTP_CHECK(r, mul(Q16::from_raw(3), Q16::from_real(0.5)).raw() == 2);
  LTP_CHECK(r, mul(Q16::from_raw(-3), Q16::from_real(0.5)).raw() == -1);
  // mac rounds once: 0.25 LSB + 0.25 LSB accumulated in 64 bits is not two roundings.
  LTP_CHECK(r, (mac<16, 16, 16>(Q16::zero(), Q16::lsb(), Q16::from_real(0.75)).raw() == 1));
  LTP_CHECK(r, (mac<16, 16, 16>(Q16::max(), Q16::max(), Q16::max()) == Q16::max()));
  LTP_CHECK(r, (mac<16, 16, 16>(Q16::min(), Q16::max(), Q16::min()) == Q16::min()));
  LTP_CHECK(r, (convert<24>(Q16::from_real(200.0)) == Q24::max()));
  LTP_CHECK(r, (convert<24>(Q16::from_real(-200.0)) == Q24::min()));
  LTP_CHECK(r, (convert<16>(Q30::from_raw(1 << 13)).raw() == 1));  // exactly half: up
  LTP_CHECK(r, (convert<16>(Q30::from_raw(-(1 << 13))).raw() == 0));
  LTP_CHECK(r, (convert<0>(Q16::from_real(-2.5)).raw() == -2));
}

}  // namespace

int main() {
  Report report;
  edge_checks(report);

  stream(report, "add_q16", 1, [](int32_t a, int32_t b, int32_t) {
    return add(Q16::from_raw(a), Q16::from_raw(b)).raw();
  });
  stream(report, "sub_q30", 2, [](int32_t a, int32_t b, int32_t) {
    return sub(Q30::from_raw(a), Q30::from_raw(b)).raw();
  });
  stream(report, "neg_abs_q16", 3, [](int32_t a, int32_t b, int32_t) {
    return add(neg(Q16::from_raw(a)), abs(Q16::from_raw(b))).raw();
  });
  stream(report, "mul_q16_q16_q16", 4, [](int32_t a, int32_t b, int32_t) {
    return mul(Q16::from_raw(a), Q16::from_raw(b)).raw();
  });
  stream(report, "mul_q24_q16_q16", 5, [](int32_t a, int32_t b, int32_t) {
    return mul<16>(Q24::from_raw(a), Q16::from_raw(b)).raw();
  });
  stream(report, "mul_q30_q30_q30", 6, [](int32_t a, int32_t b, int32_t) {
    return mul(Q30::from_raw(a), Q30::from_raw(b)).raw();
  });
  stream(report, "mul_q8_q8_q24", 7, [](int32_t a, int32_t b, int32_t) {
    return mul<24>(Q<8>::from_raw(a), Q<8>::from_raw(b)).raw();
  });
  stream(report, "mac_q16_q24_q16", 8, [](int32_t a, int32_t b, int32_t c) {
    return mac<16>(Q16::from_raw(c), Q24::from_raw(a), Q16::from_raw(b)).raw();
  });
  stream(report, "mac_q30_q30_q30", 9, [](int32_t a, int32_t b, int32_t c) {
    return mac<30>(Q30::from_raw(c), Q30::from_raw(a), Q30::from_raw(b)).raw();
  });
  stream(report, "convert_q30_q16", 10,
         [](int32_t a, int32_t, int32_t) { return convert<16>(Q30::from_raw(a)).raw(); });
  stream(report, "convert_q16_q24", 11,
         [](int32_t a, int32_t, int32_t) { return convert<24>(Q16::from_raw(a)).raw(); });
  return report.finish();
}
