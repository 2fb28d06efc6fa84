#include "ltp/sim/plant/sensors.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

namespace ltp::sim {

void validate(const CurrentSensorParameters& p) {
  if (!(std::isfinite(p.lsb_a) && p.lsb_a > 0.0)) {
    throw std::invalid_argument("current_sensor.lsb_a = " + std::to_string(p.lsb_a) +
                                ": must be finite and > 0");
  }
  if (!(std::isfinite(p.noise_stddev_a) && p.noise_stddev_a >= 0.0)) {
    throw std::invalid_argument("current_sensor.noise_stddev_a = " +
                                std::to_string(p.noise_stddev_a) + ": must be finite and >= 0");
  }
  if (p.full_scale_counts <= 0) {
    throw std::invalid_argument("current_sensor.full_scale_counts = " +
                                std::to_string(p.full_scale_counts) + ": must be > 0");
  }
}

void validate(const EncoderParameters& p) {
  if (p.counts_per_turn <= 0) {
    throw std::invalid_argument("encoder.counts_per_turn = " + std::to_string(p.counts_per_turn) +
                                ": must be > 0");
  }
}

CurrentSensor::CurrentSensor(const CurrentSensorParameters& parameters, uint64_t seed,
                             uint64_t stream)
    : parameters_(parameters), noise_(seed, stream) {
  validate(parameters_);
}

int32_t CurrentSensor::sample_counts(double true_current_a) {
  const double measured_a = true_current_a + parameters_.noise_stddev_a * noise_.gaussian();
  const double full_scale = static_cast<double>(parameters_.full_scale_counts);
  // Clipping in double before the conversion keeps it defined for any input, NaN included
  // (a NaN current would be the plant's bug; it reads as 0 rather than as undefined behaviour).
  const double counts =
      std::clamp(std::round(measured_a / parameters_.lsb_a), -full_scale, full_scale);
  return std::isnan(counts) ? 0 : static_cast<int32_t>(counts);
}

double CurrentSensor::counts_to_current_a(int32_t counts) const {
  return static_cast<double>(counts) * parameters_.lsb_a;
}

Encoder::Encoder(const EncoderParameters& parameters) : parameters_(parameters) {
  validate(parameters_);
}

EncoderReading Encoder::read(double angle_rad) const {
  const double counts = std::floor(angle_rad / (2.0 * std::numbers::pi) *
                                   static_cast<double>(parameters_.counts_per_turn));
  // 2^62 leaves headroom below the int64 limit; beyond it the reading is meaningless anyway.
  constexpr double kLimit = 0x1.0p62;
  if (!(std::abs(counts) < kLimit)) {
    throw std::invalid_argument("encoder: angle " + std::to_string(angle_rad) +
                                " rad is not finite or beyond the counter's range");
  }
  const auto total = static_cast<int64_t>(counts);
  const int64_t cpt = parameters_.counts_per_turn;
  int64_t turns = total / cpt;
  int64_t in_turn = total % cpt;
  if (in_turn < 0) {
    in_turn += cpt;
    turns -= 1;
  }
  return EncoderReading{total, turns, in_turn};
}

double Encoder::counts_to_angle_rad(int64_t total_counts) const {
  return static_cast<double>(total_counts) * 2.0 * std::numbers::pi /
         static_cast<double>(parameters_.counts_per_turn);
}

}  // namespace ltp::sim
