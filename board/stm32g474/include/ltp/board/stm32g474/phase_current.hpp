// Motor current from the ADC: a 12-bit sample of a current-sense amplifier, its zero offset
// measured at start-up with the power stage off, scaled to amperes in Q16.
//
// amps_per_count = V_ref / 4096 / (R_shunt * amplifier gain); e.g. 3.3 V, 2 mOhm, gain 20:
// 0.0201 A per count, +-41 A full scale for a mid-rail offset. Set per board in the parameter
// block (BoardParameters::amps_per_count).
#pragma once

#include <cstdint>

#include "ltp/fx/q.hpp"

namespace ltp::board::stm32g474 {

inline constexpr uint32_t kAdcFullScaleCounts = 4096;

// Accumulates samples taken at zero current; the mean becomes the offset.
class CurrentOffsetCalibration {
 public:
  void add_sample(uint16_t raw) {
    sum_ += raw & 0x0FFFu;
    ++samples_;
  }
  uint32_t samples() const { return samples_; }
  // Mean of the samples, rounded half up; mid-scale (2048) if there were none.
  uint16_t offset_counts() const {
    if (samples_ == 0) return kAdcFullScaleCounts / 2;
    return static_cast<uint16_t>((sum_ + samples_ / 2) / samples_);
  }
  // A mean far from mid-rail means a broken amplifier or a current flowing during calibration.
  bool plausible(uint16_t max_deviation_counts) const {
    const int32_t deviation =
        static_cast<int32_t>(offset_counts()) - int32_t{kAdcFullScaleCounts / 2};
    return samples_ > 0 && (deviation < 0 ? -deviation : deviation) <= max_deviation_counts;
  }

 private:
  uint64_t sum_ = 0;
  uint32_t samples_ = 0;
};

// Current [A] of a sample: (raw - offset) * amps_per_count, rounded and saturated.
constexpr fx::Q16 current_a(uint16_t raw, uint16_t offset_counts, fx::Q24 amps_per_count) {
  const int32_t counts = static_cast<int32_t>(raw & 0x0FFFu) - static_cast<int32_t>(offset_counts);
  return fx::mul<16, 0, 24>(fx::Q<0>::from_raw(counts), amps_per_count);
}

}  // namespace ltp::board::stm32g474
