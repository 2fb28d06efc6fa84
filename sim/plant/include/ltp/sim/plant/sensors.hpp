// The joint board's sensors as the firmware sees them: integers.
//
// CurrentSensor: an ADC reading of the phase current, true current plus Gaussian noise,
// quantised to lsb_a (round to nearest) and clipped to +-full_scale_counts.
// Encoder: the joint angle quantised to counts (floor, like an incremental counter),
// multi-turn: total counts as int64, and the same split into whole turns and the count within
// the turn [0, counts_per_turn).
#pragma once

#include <cstdint>

#include "ltp/sim/plant/noise.hpp"

namespace ltp::sim {

struct CurrentSensorParameters {
  double lsb_a = 0.0;             // amperes per count
  double noise_stddev_a = 0.0;    // white Gaussian noise before quantisation
  int32_t full_scale_counts = 0;  // readings clip at +-this
};

struct EncoderParameters {
  int64_t counts_per_turn = 0;  // at the joint (a motor-side encoder: motor counts * gear)
};

// Throw std::invalid_argument naming the offending field.
void validate(const CurrentSensorParameters& parameters);
void validate(const EncoderParameters& parameters);

class CurrentSensor {
 public:
  CurrentSensor(const CurrentSensorParameters& parameters, uint64_t seed, uint64_t stream);
  int32_t sample_counts(double true_current_a);
  double counts_to_current_a(int32_t counts) const;
  const CurrentSensorParameters& parameters() const { return parameters_; }

 private:
  CurrentSensorParameters parameters_;
  NoiseSource noise_;
};

struct EncoderReading {
  int64_t total_counts;
  int64_t turns;          // floor(total / counts_per_turn)
  int64_t count_in_turn;  // total - turns * counts_per_turn, in [0, counts_per_turn)
};

class Encoder {
 public:
  explicit Encoder(const EncoderParameters& parameters);
  // Throws std::invalid_argument if the angle is not finite or its count does not fit int64.
  EncoderReading read(double angle_rad) const;
  double counts_to_angle_rad(int64_t total_counts) const;
  const EncoderParameters& parameters() const { return parameters_; }

 private:
  EncoderParameters parameters_;
};

}  // namespace ltp::sim
