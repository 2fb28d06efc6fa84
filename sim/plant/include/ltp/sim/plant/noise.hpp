// Deterministic noise for the simulated sensors.
//
// xoshiro256** seeded through splitmix64 from (seed, stream), and Gaussian samples by the
// Box-Muller transform written here, so that a given seed gives the same sequence whatever
// the standard library (std::normal_distribution's algorithm is implementation-defined).
// Each sensor owns its own stream: adding a sensor does not change another's noise.
#pragma once

#include <array>
#include <cstdint>

namespace ltp::sim {

class NoiseSource {
 public:
  NoiseSource(uint64_t seed, uint64_t stream);

  uint64_t next_u64();
  // Uniform in (0, 1]: never 0, so log() in the Gaussian is finite.
  double uniform_open_zero();
  // Standard normal sample.
  double gaussian();

 private:
  std::array<uint64_t, 4> state_{};
  double spare_gaussian_ = 0.0;
  bool has_spare_ = false;
};

}  // namespace ltp::sim
