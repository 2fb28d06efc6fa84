#include "ltp/board/stm32g474/fdcan_bit_timing.hpp"

namespace ltp::board::stm32g474::fdcan {

TimingStatus compute_bit_timing(uint32_t kernel_clock_hz, uint32_t bit_rate_bps,
                                uint32_t sample_point_permille, const PhaseLimits& limits,
                                BitTiming& out) {
  if (kernel_clock_hz == 0 || bit_rate_bps == 0 || sample_point_permille <= 500 ||
      sample_point_permille >= 950) {
    return TimingStatus::kBadArgument;
  }
  if (kernel_clock_hz % bit_rate_bps != 0) return TimingStatus::kNotExact;
  const uint32_t clocks_per_bit = kernel_clock_hz / bit_rate_bps;
  for (uint32_t prescaler = 1; prescaler <= limits.max_prescaler; ++prescaler) {
    if (clocks_per_bit % prescaler != 0) continue;
    const uint32_t quanta = clocks_per_bit / prescaler;
    if (quanta > 1 + limits.max_tseg1 + limits.max_tseg2) continue;  // too many: larger prescaler
    if (quanta < 4) break;  // fewer quanta only get worse with a larger prescaler
    // Quanta after the sample point: quanta * (1 - sp), rounded to nearest.
    uint32_t tseg2 = (quanta * (1000 - sample_point_permille) + 500) / 1000;
    if (tseg2 < 1) tseg2 = 1;
    if (tseg2 > limits.max_tseg2) tseg2 = limits.max_tseg2;
    const uint32_t tseg1 = quanta - 1 - tseg2;
    if (tseg1 < 1 || tseg1 > limits.max_tseg1) continue;
    out.prescaler = prescaler;
    out.tseg1 = tseg1;
    out.tseg2 = tseg2;
    out.sjw = tseg2 < limits.max_sjw ? tseg2 : limits.max_sjw;
    return TimingStatus::kOk;
  }
  return TimingStatus::kNotExact;
}

uint32_t bit_rate_bps(uint32_t kernel_clock_hz, const BitTiming& timing) {
  const uint32_t clocks = timing.prescaler * timing.quanta_per_bit();
  return clocks == 0 ? 0 : kernel_clock_hz / clocks;
}

uint32_t sample_point_permille(const BitTiming& timing) {
  const uint32_t quanta = timing.quanta_per_bit();
  return (1000 * (1 + timing.tseg1) + quanta / 2) / quanta;
}

uint32_t nbtp_register(const BitTiming& nominal) {
  return ((nominal.sjw - 1) << 25) | ((nominal.prescaler - 1) << 16) | ((nominal.tseg1 - 1) << 8) |
         (nominal.tseg2 - 1);
}

uint32_t dbtp_register(const BitTiming& data, bool delay_compensation) {
  return (delay_compensation ? (1u << 23) : 0u) | ((data.prescaler - 1) << 16) |
         ((data.tseg1 - 1) << 8) | ((data.tseg2 - 1) << 4) | (data.sjw - 1);
}

TimingStatus tdcr_register(const BitTiming& data, uint32_t& out) {
  const uint32_t offset = data.prescaler * (1 + data.tseg1);
  if (offset > 127) return TimingStatus::kDelayCompensationOutOfRange;
  out = offset << 8;
  return TimingStatus::kOk;
}

}  // namespace ltp::board::stm32g474::fdcan
