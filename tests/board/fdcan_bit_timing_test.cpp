// FDCAN bit timing at the board's 170 MHz kernel clock (PCLK1), against the NBTP/DBTP/TDCR
// layouts of RM0440.
#include <gtest/gtest.h>

#include <cstdlib>

#include "ltp/board/stm32g474/fdcan_bit_timing.hpp"

namespace fd = ltp::board::stm32g474::fdcan;

namespace {
constexpr uint32_t kClockHz = 170'000'000;
}

TEST(FdcanBitTiming, Nominal1MbitAt170MHz) {
  fd::BitTiming t;
  ASSERT_EQ(fd::compute_bit_timing(kClockHz, 1'000'000, 800, fd::kNominalLimits, t),
            fd::TimingStatus::kOk);
  // 170 quanta of one clock: 1 + 135 + 34, sample point 136/170 = 80.0 %.
  EXPECT_EQ(t.prescaler, 1u);
  EXPECT_EQ(t.tseg1, 135u);
  EXPECT_EQ(t.tseg2, 34u);
  EXPECT_EQ(t.sjw, 34u);
  EXPECT_EQ(fd::bit_rate_bps(kClockHz, t), 1'000'000u);
  EXPECT_EQ(fd::sample_point_permille(t), 800u);
  // NSJW 31:25 = 33, NBRP 24:16 = 0, NTSEG1 15:8 = 134, NTSEG2 6:0 = 33.
  EXPECT_EQ(fd::nbtp_register(t), (33u << 25) | (0u << 16) | (134u << 8) | 33u);
}

TEST(FdcanBitTiming, Data5MbitAt170MHz) {
  fd::BitTiming t;
  ASSERT_EQ(fd::compute_bit_timing(kClockHz, 5'000'000, 800, fd::kDataLimits, t),
            fd::TimingStatus::kOk);
  // 34 quanta: 1 + 26 + 7, sample point 27/34 = 79.4 % (7 = round(34 * 0.2)).
  EXPECT_EQ(t.prescaler, 1u);
  EXPECT_EQ(t.tseg1, 26u);
  EXPECT_EQ(t.tseg2, 7u);
  EXPECT_EQ(t.sjw, 7u);
  EXPECT_EQ(fd::bit_rate_bps(kClockHz, t), 5'000'000u);
  EXPECT_EQ(fd::sample_point_permille(t), 794u);
  // TDC 23, DBRP 20:16 = 0, DTSEG1 12:8 = 25, DTSEG2 7:4 = 6, DSJW 3:0 = 6.
  EXPECT_EQ(fd::dbtp_register(t, true), (1u << 23) | (25u << 8) | (6u << 4) | 6u);
  uint32_t tdcr = 0;
  ASSERT_EQ(fd::tdcr_register(t, tdcr), fd::TimingStatus::kOk);
  EXPECT_EQ(tdcr, 27u << 8);  // TDCO 14:8: secondary sample point 27 clocks after the edge
}

TEST(FdcanBitTiming, Data1MbitNeedsALargerPrescalerThanTheFieldsAllow) {
  fd::BitTiming t;
  // 170 clocks per bit; DTSEG1 <= 32 and DTSEG2 <= 16 hold at most 49 quanta, so 170 = 5 * 34.
  ASSERT_EQ(fd::compute_bit_timing(kClockHz, 1'000'000, 800, fd::kDataLimits, t),
            fd::TimingStatus::kOk);
  EXPECT_EQ(t.prescaler, 5u);
  EXPECT_EQ(t.quanta_per_bit(), 34u);
  EXPECT_EQ(fd::bit_rate_bps(kClockHz, t), 1'000'000u);
  uint32_t tdcr = 0;
  EXPECT_EQ(fd::tdcr_register(t, tdcr), fd::TimingStatus::kDelayCompensationOutOfRange);  // 5*27
}

TEST(FdcanBitTiming, OtherCommonRates) {
  for (uint32_t rate : {125'000u, 250'000u, 500'000u}) {
    fd::BitTiming t;
    ASSERT_EQ(fd::compute_bit_timing(kClockHz, rate, 875, fd::kNominalLimits, t),
              fd::TimingStatus::kOk)
        << rate;
    EXPECT_EQ(fd::bit_rate_bps(kClockHz, t), rate);
    EXPECT_LE(t.tseg1, fd::kNominalLimits.max_tseg1);
    EXPECT_LE(t.tseg2, fd::kNominalLimits.max_tseg2);
    // Within half a quantum of 87.5 %.
    const int32_t error_x2q = 2 * static_cast<int32_t>((1 + t.tseg1) * 1000) -
                              2 * 875 * static_cast<int32_t>(t.quanta_per_bit());
    EXPECT_LE(std::abs(error_x2q), 1000) << rate;
  }
  fd::BitTiming t2;
  ASSERT_EQ(fd::compute_bit_timing(kClockHz, 2'000'000, 750, fd::kDataLimits, t2),
            fd::TimingStatus::kOk);
  EXPECT_EQ(fd::bit_rate_bps(kClockHz, t2), 2'000'000u);
}

TEST(FdcanBitTiming, RefusesRatesTheClockCannotMakeExactly) {
  fd::BitTiming t;
  EXPECT_EQ(fd::compute_bit_timing(kClockHz, 3'000'000, 800, fd::kDataLimits, t),
            fd::TimingStatus::kNotExact);
  // 8 Mbit/s: 21.25 clocks per bit.
  EXPECT_EQ(fd::compute_bit_timing(kClockHz, 8'000'000, 800, fd::kDataLimits, t),
            fd::TimingStatus::kNotExact);
  // 85 Mbit/s: 2 clocks per bit, too few quanta.
  EXPECT_EQ(fd::compute_bit_timing(kClockHz, 85'000'000, 800, fd::kDataLimits, t),
            fd::TimingStatus::kNotExact);
  EXPECT_EQ(fd::compute_bit_timing(kClockHz, 0, 800, fd::kDataLimits, t),
            fd::TimingStatus::kBadArgument);
  EXPECT_EQ(fd::compute_bit_timing(kClockHz, 1'000'000, 990, fd::kDataLimits, t),
            fd::TimingStatus::kBadArgument);
}
