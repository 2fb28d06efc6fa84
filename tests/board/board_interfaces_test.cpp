// Board interfaces: AS5047P encoder frames and angle, ADC current conversion and offset
// calibration, the torque-to-current command, the tick timer divider.
#include <gtest/gtest.h>

#include <cmath>

#include "ltp/board/stm32g474/as5047p.hpp"
#include "ltp/board/stm32g474/board_parameters.hpp"
#include "ltp/board/stm32g474/flash_layout.hpp"
#include "ltp/board/stm32g474/phase_current.hpp"
#include "ltp/board/stm32g474/tick_divider.hpp"
#include "ltp/board/stm32g474/torque_command.hpp"

namespace bs = ltp::board::stm32g474;
namespace enc = ltp::board::stm32g474::as5047p;
using ltp::fx::Q16;
using ltp::fx::Q24;

namespace {
constexpr double kPi = 3.14159265358979323846;
}

TEST(As5047p, ReadCommandsHaveEvenParity) {
  // The datasheet's well-known frames: read ANGLECOM is 0xFFFF, read DIAAGC 0xFFFC, NOP 0xC000.
  EXPECT_EQ(enc::read_command(enc::kRegisterAngleCompensated), 0xFFFFu);
  EXPECT_EQ(enc::read_command(enc::kRegisterDiaagc), 0xFFFCu);
  EXPECT_EQ(enc::read_command(enc::kRegisterNop), 0xC000u);
  EXPECT_EQ(enc::read_command(enc::kRegisterErrfl), 0x4001u);
  for (uint32_t address = 0; address <= 0x3FFF; ++address) {
    const uint16_t frame = enc::read_command(static_cast<uint16_t>(address));
    EXPECT_EQ(__builtin_popcount(frame) % 2, 0) << address;
  }
}

TEST(As5047p, ResponseParityAndErrorFlag) {
  // Data 0x1234 (5 ones) needs parity 1: 0x9234.
  EXPECT_EQ(enc::decode_response(0x9234).status, enc::FrameStatus::kOk);
  EXPECT_EQ(enc::decode_response(0x9234).data, 0x1234u);
  EXPECT_EQ(enc::decode_response(0x1234).status, enc::FrameStatus::kParityError);
  // Error flag set (bit 14), parity corrected: 0x5234 has 6 ones in 14:0 -> parity 0.
  EXPECT_EQ(enc::decode_response(0x5234).status, enc::FrameStatus::kEncoderError);
  // Every single-bit corruption of a good frame is caught, the error flag bit included.
  for (int bit = 0; bit < 16; ++bit) {
    EXPECT_EQ(enc::decode_response(static_cast<uint16_t>(0x9234u ^ (1u << bit))).status,
              enc::FrameStatus::kParityError);
  }
}

TEST(As5047p, Diagnostics) {
  EXPECT_TRUE(enc::diagnostics_healthy(enc::kDiaLoopFinished | 0x40));
  EXPECT_FALSE(enc::diagnostics_healthy(0x40));  // offset loop not finished
  EXPECT_FALSE(enc::diagnostics_healthy(enc::kDiaLoopFinished | enc::kDiaMagnitudeLow));
  EXPECT_FALSE(enc::diagnostics_healthy(enc::kDiaLoopFinished | enc::kDiaMagnitudeHigh));
  EXPECT_FALSE(enc::diagnostics_healthy(enc::kDiaLoopFinished | enc::kDiaCordicOverflow));
}

TEST(As5047p, WrappedDeltaTakesTheShortWay) {
  EXPECT_EQ(enc::wrapped_delta_counts(100, 110), 10);
  EXPECT_EQ(enc::wrapped_delta_counts(110, 100), -10);
  EXPECT_EQ(enc::wrapped_delta_counts(16380, 4), 8);
  EXPECT_EQ(enc::wrapped_delta_counts(4, 16380), -8);
  EXPECT_EQ(enc::wrapped_delta_counts(0, 8192), -8192);
  EXPECT_EQ(enc::wrapped_delta_counts(0, 8191), 8191);
}

TEST(As5047p, JointAngleWithZeroAndDirection) {
  for (uint32_t raw = 0; raw < enc::kCountsPerTurn; raw += 97) {
    for (int32_t direction : {1, -1}) {
      const uint16_t zero = 5000;
      const Q16 q = enc::joint_angle_rad(static_cast<uint16_t>(raw), zero, direction);
      double expected_counts = static_cast<double>(static_cast<int32_t>(raw) - zero);
      if (expected_counts >= 8192) expected_counts -= 16384;
      if (expected_counts < -8192) expected_counts += 16384;
      const double expected = direction * expected_counts * 2.0 * kPi / 16384.0;
      EXPECT_NEAR(q.to_double(), expected, 1.0 / 65536.0) << raw;
      EXPECT_LT(q.to_double(), kPi + 1e-4);
      EXPECT_GE(q.to_double(), -kPi - 1e-4);
    }
  }
}

TEST(PhaseCurrent, ConversionAndCalibration) {
  const Q24 amps_per_count = Q24::from_real(3.3 / 4096.0 / (0.002 * 20.0));
  EXPECT_EQ(bs::current_a(2048, 2048, amps_per_count).raw(), 0);
  EXPECT_NEAR(bs::current_a(2548, 2048, amps_per_count).to_double(), 500 * 3.3 / 4096.0 / 0.04,
              1e-3);
  EXPECT_NEAR(bs::current_a(1548, 2048, amps_per_count).to_double(), -500 * 3.3 / 4096.0 / 0.04,
              1e-3);
  EXPECT_EQ(bs::current_a(0xF000 | 2048, 2048, amps_per_count).raw(), 0);  // only 12 bits count

  bs::CurrentOffsetCalibration calibration;
  EXPECT_EQ(calibration.offset_counts(), 2048u);
  EXPECT_FALSE(calibration.plausible(100));
  for (int i = 0; i < 64; ++i) calibration.add_sample(static_cast<uint16_t>(2030 + (i % 4)));
  EXPECT_EQ(calibration.offset_counts(), 2032u);  // mean 2031.5 rounds up
  EXPECT_TRUE(calibration.plausible(100));
  EXPECT_FALSE(calibration.plausible(10));
}

TEST(TorqueCommand, PowerStageLimitClampsTheModulesCommand) {
  const bs::CurrentCommand small =
      bs::clamp_to_power_stage(Q16::from_real(1.5), Q16::from_real(2.0));
  EXPECT_EQ(small.iq_a, Q16::from_real(1.5));
  EXPECT_FALSE(small.saturated);
  const bs::CurrentCommand big =
      bs::clamp_to_power_stage(Q16::from_real(-20.0), Q16::from_real(2.0));
  EXPECT_EQ(big.iq_a, Q16::from_real(-2.0));
  EXPECT_TRUE(big.saturated);
  // A negative limit is read as its magnitude, never as "clamp to nothing".
  EXPECT_EQ(bs::clamp_to_power_stage(Q16::from_real(3.0), Q16::from_real(-2.0)).iq_a,
            Q16::from_real(2.0));
  EXPECT_EQ(bs::clamp_to_power_stage(Q16::min(), Q16::from_real(2.0)).iq_a, Q16::from_real(-2.0));
}

TEST(TickDivider, ExactRatesFromTheTimerClock) {
  bs::TimerDivider d;
  ASSERT_TRUE(bs::timer_divider_for_rate(170'000'000, 4000, d));
  EXPECT_EQ(d.prescaler, 0u);
  EXPECT_EQ(d.auto_reload, 42499u);
  ASSERT_TRUE(bs::timer_divider_for_rate(170'000'000, 1000, d));
  EXPECT_EQ((d.prescaler + 1u) * (d.auto_reload + 1u), 170'000u);
  EXPECT_EQ(d.prescaler, 3u);  // 170000 needs a divider >= 2.6; 3 does not divide it, 4 does
  EXPECT_EQ(d.auto_reload, 42499u);
  EXPECT_FALSE(bs::timer_divider_for_rate(170'000'000, 0, d));
  EXPECT_FALSE(bs::timer_divider_for_rate(170'000'000, 7, d));  // not a divisor of the clock
}

TEST(BoardParameters, DefaultsAreValidAndEachBadFieldIsNamed) {
  constexpr uint32_t kClock = 170'000'000;
  const bs::BoardParameters defaults = bs::default_board_parameters();
  EXPECT_EQ(bs::validate(defaults, kClock, kClock), bs::ParameterError::kNone);
  auto with = [&](auto change) {
    bs::BoardParameters p = defaults;
    change(p);
    return bs::validate(p, kClock, kClock);
  };
  EXPECT_EQ(with([](auto& p) { p.node_id = 0; }), bs::ParameterError::kNodeId);
  EXPECT_EQ(with([](auto& p) { p.node_id = 15; }),
            bs::ParameterError::kNodeId);  // protocol: joints 1..14
  EXPECT_EQ(with([](auto& p) { p.node_id = 14; }), bs::ParameterError::kNone);
  EXPECT_EQ(with([](auto& p) { p.nominal_bit_rate_bps = 3'000'000; }),
            bs::ParameterError::kNominalBitRate);
  EXPECT_EQ(with([](auto& p) { p.data_bit_rate_bps = 3'000'000; }),
            bs::ParameterError::kDataBitRate);
  EXPECT_EQ(with([](auto& p) { p.data_bit_rate_bps = 500'000; }), bs::ParameterError::kDataBitRate);
  EXPECT_EQ(with([](auto& p) { p.tick_rate_hz = 7; }), bs::ParameterError::kTickRate);
  EXPECT_EQ(with([](auto& p) { p.tick_rate_hz = 2'000; }), bs::ParameterError::kNone);
  EXPECT_EQ(with([](auto& p) { p.tick_rate_hz = 3'000; }),
            bs::ParameterError::kTickRate);  // 56666.7 clocks
  EXPECT_EQ(with([](auto& p) { p.current_limit_a_q16 = 0; }), bs::ParameterError::kCurrentScale);
  EXPECT_EQ(with([](auto& p) { p.amps_per_count_q24 = -1; }), bs::ParameterError::kCurrentScale);
}

TEST(FlashLayout, BankAndPageOfAddresses) {
  namespace fl = ltp::board::stm32g474::flash;
  fl::PageAddress p;
  ASSERT_TRUE(fl::page_of(0x08000000, p));
  EXPECT_EQ(p.bank, 1u);
  EXPECT_EQ(p.page, 0u);
  ASSERT_TRUE(fl::page_of(0x0803F800, p));
  EXPECT_EQ(p.bank, 1u);
  EXPECT_EQ(p.page, 127u);
  ASSERT_TRUE(fl::page_of(0x08040000, p));
  EXPECT_EQ(p.bank, 2u);
  EXPECT_EQ(p.page, 0u);
  ASSERT_TRUE(fl::page_of(fl::kParameterPageA, p));
  EXPECT_EQ(p.bank, 2u);
  EXPECT_EQ(p.page, 126u);
  ASSERT_TRUE(fl::page_of(fl::kParameterPageB, p));
  EXPECT_EQ(p.bank, 2u);
  EXPECT_EQ(p.page, 127u);
  p = fl::PageAddress{9, 9};
  EXPECT_FALSE(fl::page_of(0x08000004, p));  // not a page start
  EXPECT_FALSE(fl::page_of(0x08080000, p));  // past the 512 KiB
  EXPECT_FALSE(fl::page_of(0x07FFF800, p));  // below flash
  EXPECT_EQ(p.bank, 9u);                     // untouched on refusal
}

TEST(FlashLayout, OnlyDoubleEccErrorsInTheParameterPagesAreSurvivable) {
  namespace fl = ltp::board::stm32g474::flash;
  const uint32_t in_page_a = fl::kParameterPageA - fl::kBank2Base + 0x10;   // offset within bank 2
  const uint32_t in_page_b = fl::kParameterPageB - fl::kBank2Base + 0x7F8;  // last double word
  EXPECT_TRUE(
      fl::ecc_double_error_in_parameter_pages(fl::kEccrDoubleError | fl::kEccrBank2 | in_page_a));
  EXPECT_TRUE(
      fl::ecc_double_error_in_parameter_pages(fl::kEccrDoubleError | fl::kEccrBank2 | in_page_b));
  // The page below the parameter pages, bank 1 (code), system flash, or no double error: not.
  EXPECT_FALSE(fl::ecc_double_error_in_parameter_pages(fl::kEccrDoubleError | fl::kEccrBank2 |
                                                       (in_page_a - 0x20)));
  EXPECT_FALSE(fl::ecc_double_error_in_parameter_pages(fl::kEccrDoubleError | in_page_a));
  EXPECT_FALSE(fl::ecc_double_error_in_parameter_pages(fl::kEccrDoubleError | fl::kEccrBank2 |
                                                       fl::kEccrSystemFlash | in_page_a));
  EXPECT_FALSE(fl::ecc_double_error_in_parameter_pages(fl::kEccrBank2 | in_page_a));
  // The same pages given as an offset from the start of flash (0x7F000..) are still in bank 2's.
  EXPECT_TRUE(fl::ecc_double_error_in_parameter_pages(fl::kEccrDoubleError | fl::kEccrBank2 |
                                                      (fl::kParameterPageA - fl::kBase)));
}
