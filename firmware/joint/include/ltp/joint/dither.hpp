// Dither: a square wave of exact period by integer tick counting (Bresenham). The phase
// accumulates 2 f_dither per tick modulo f_tick (both in mHz, so any frequency with a whole
// number of millihertz is exact); each wrap is one edge. Starting at half a step, edge n falls
// on the tick nearest its exact time n / (2 f_dither): tick k is level-changing iff
// floor((2 f k + f) / f_tick) increments, at any tick rate and forever (no drift: the
// accumulator is exact). The wave runs all the time, so its edges never move; the module only
// gates whether it is added.
#pragma once

#include <cstdint>

#include "ltp/joint/derived_constants.hpp"

namespace ltp::joint {

// Implements seed 000 II-D (docs/equations.md).
class DitherGenerator {
 public:
  void reset(const DerivedConstants& k) {
    phase_ = k.dither_phase_step / 2;
    positive_ = true;
  }
  // Advances one tick; returns true while the wave is at its positive level.
  bool step(const DerivedConstants& k) {
    phase_ += k.dither_phase_step;  // < 2 * modulus <= 4e7: no overflow
    if (phase_ >= k.dither_phase_modulus) {
      phase_ -= k.dither_phase_modulus;
      positive_ = !positive_;
    }
    return positive_;
  }
  bool positive() const { return positive_; }

 private:
  uint32_t phase_ = 0;
  bool positive_ = true;
};

}  // namespace ltp::joint
