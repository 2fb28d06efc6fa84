// Joint velocity from the encoder position: a second-order tracking loop (a type-2 phase-
// locked loop, as in many servo drives) rather than a difference quotient. Per tick, with
// per-tick gains kp = 2 w / f and ki = (w / f)^2 (critically damped, bandwidth w):
//
//   x += v;  e = q - x;  x += kp e;  v += ki e;   velocity = v * f
//
// x is the estimated position, v the velocity in radians per tick. Continuous-time equivalent:
// x / q = (2 w s + w^2) / (s + w)^2 for the position, and for the velocity
// velocity = w^2 / (s + w)^2 * s q: unity gain at low frequency, -3 dB at w sqrt(sqrt 2 - 1) =
// 0.644 w (129 rad/s, 20.5 Hz at the default w = 200 rad/s), low-frequency group delay 2 / w
// (10 ms), so under a constant acceleration a the estimate lags by 2 a / w; the answer to a
// velocity step is 1 - (1 + w t) e^(-w t), critically damped: no overshoot, 90 % after
// 3.89 / w (19 ms), 98 % after 5.83 / w (29 ms). At very low speed, where a count arrives every
// few hundred ticks, the loop interpolates between counts instead of producing spikes of one
// count per tick and zeros in between, which is what stiction detection and dither need.
// Resolution:
// state in Q40 (position) and Q40 rad/tick (velocity), error clamped to +-2 rad (an encoder
// jump slews the estimate instead of overflowing it).
#pragma once

#include <cstdint>

#include "ltp/joint/derived_constants.hpp"

namespace ltp::joint {

class VelocityEstimator {
 public:
  void reset() { started_ = false; }

  // One tick: the measured position in, the estimated velocity out.
  Q20 update(Q24 position_rad, const DerivedConstants& k, uint32_t tick_rate_hz) {
    const int64_t measured_q40 = int64_t{position_rad.raw()} * (int64_t{1} << 16);
    if (!started_) {
      started_ = true;
      position_q40_ = measured_q40;
      velocity_q40_per_tick_ = 0;
    }
    position_q40_ += velocity_q40_per_tick_;
    const int32_t error_q30 =
        fx::saturate_i32((measured_q40 - position_q40_ + (int64_t{1} << 9)) >> 10);
    position_q40_ += k.velocity_kp_per_tick.apply_wide(error_q30);
    velocity_q40_per_tick_ += k.velocity_ki_per_tick2.apply_wide(error_q30);
    // Bounds that no physical joint reaches (64 rad per tick), so the products below and the
    // integrations cannot overflow whatever the input does.
    velocity_q40_per_tick_ = clamp64(velocity_q40_per_tick_, kMaxVelocityQ40PerTick);
    position_q40_ = clamp64(position_q40_, kMaxPositionQ40);
    const int64_t velocity_q20 =
        (velocity_q40_per_tick_ * int64_t{tick_rate_hz} + (int64_t{1} << 19)) >> 20;
    return Q20::from_raw(fx::saturate_i32(velocity_q20));
  }

 private:
  static constexpr int64_t kMaxVelocityQ40PerTick = int64_t{1} << 46;
  static constexpr int64_t kMaxPositionQ40 = int64_t{1} << 48;  // 256 rad
  static_assert((kMaxVelocityQ40PerTick >> 32) << 32 == kMaxVelocityQ40PerTick &&
                    (kMaxPositionQ40 >> 32) << 32 == kMaxPositionQ40,
                "clamp64's fast path needs bounds that are multiples of 2^32");
  // bound is a power of two 2^b with b >= 32. Fast path on the high word alone (one add and one
  // compare on a 32-bit core instead of two 64-bit comparisons): high word in [-2^(b-32),
  // 2^(b-32)) means v in [-bound, bound), which the clamp leaves unchanged.
  static constexpr int64_t clamp64(int64_t v, int64_t bound) {
    const auto high_bound = static_cast<uint32_t>(bound >> 32);
    const auto high = static_cast<uint32_t>(static_cast<uint64_t>(v) >> 32);
    if (high + high_bound < 2 * high_bound) [[likely]]
      return v;
    return v > bound ? bound : (v < -bound ? -bound : v);
  }

  int64_t position_q40_ = 0;
  int64_t velocity_q40_per_tick_ = 0;
  bool started_ = false;
};

}  // namespace ltp::joint
