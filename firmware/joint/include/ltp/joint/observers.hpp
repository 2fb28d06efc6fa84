// Joint-level observers of the external torque tau_ext (the operator's). Both work on the
// joint's generalized momentum p_i = (M qd)_i = M_ii qd_i + sum_{j != i} M_ij qd_j, formed on
// the board from its own fast velocity and the host's inertia terms, and on the input torque
//   w = tau_motor + model_torque - tau_fric_hat
// with tau_motor the measured motor current times Kt and gear ratio, model_torque from the host
// (docs/firmware.md has the board/host split and its error analysis). Our sign convention gives
// p' = w + tau_ext.
//
// Kalman (seed 000, eqs. 14-19, A_tau = 0): states p_hat, tau_hat; stationary gains k1 [1/s],
// k2 [1/s^2] (two sets switched by velocity), forward Euler at the tick:
//   e = p - p_hat;  p_hat += (w + tau_hat) / f + (k1 / f) e;  tau_hat += (k2 / f) e
// Reaction force observer (seed 001, eq. 10): low-pass g / (s + g) with pseudo-differentiator,
//   tau_hat = g p - LPF(g p + w),  LPF by backward Euler: z += g / (f + g) (x - z)
// (the seed's s H qd, with H held constant over the filter, as the seed does).
#pragma once

#include <cstdint>

#include "ltp/joint/derived_constants.hpp"

namespace ltp::joint {

class KalmanObserver {
 public:
  void reset() { started_ = false; }
  Q16 update(Q24 momentum_nms, Q16 input_torque_nm, bool high_speed, const DerivedConstants& k) {
    const int64_t measured_q32 = int64_t{momentum_nms.raw()} * 256;
    if (!started_) {
      started_ = true;
      momentum_q32_ = measured_q32;
      torque_q32_ = 0;
    }
    const int32_t error_q24 = fx::saturate_i32((measured_q32 - momentum_q32_ + 128) >> 8);
    const Q16 torque = estimate();
    const int32_t drive_q16 = fx::add(input_torque_nm, torque).raw();
    const int index = high_speed ? 1 : 0;
    momentum_q32_ += k.kalman_period.apply_wide(drive_q16) + k.kalman_l1[index].apply_wide(error_q24);
    torque_q32_ += k.kalman_l2[index].apply_wide(error_q24);
    // Beyond any physical momentum (+-2^15 Nms) or torque (+-2^15 Nm): bounds keep the states
    // defined under garbage input.
    momentum_q32_ = clamp_state(momentum_q32_);
    torque_q32_ = clamp_state(torque_q32_);
    return estimate();
  }
  Q16 estimate() const { return Q16::from_raw(fx::saturate_i32((torque_q32_ + 32768) >> 16)); }

 private:
  static constexpr int64_t kStateBound = int64_t{1} << 47;
  static constexpr int64_t clamp_state(int64_t v) { return v > kStateBound ? kStateBound : (v < -kStateBound ? -kStateBound : v); }
  int64_t momentum_q32_ = 0;
  int64_t torque_q32_ = 0;
  bool started_ = false;
};

class ReactionForceObserver {
 public:
  void reset() { started_ = false; }
  Q16 update(Q24 momentum_nms, Q16 input_torque_nm, Q16 cutoff_rad_s, const DerivedConstants& k) {
    const Q16 g_p = fx::mul<16>(cutoff_rad_s, momentum_nms);
    const int64_t x_q32 = int64_t{fx::add(g_p, input_torque_nm).raw()} * 65536;
    if (!started_) {
      // Start at rest: the estimate is 0 until the input changes.
      started_ = true;
      filtered_q32_ = int64_t{g_p.raw()} * 65536;
    }
    const int32_t difference_q16 = fx::saturate_i32((x_q32 - filtered_q32_ + 32768) >> 16);
    filtered_q32_ += k.rfob_alpha.apply_wide(difference_q16);
    const Q16 filtered = Q16::from_raw(fx::saturate_i32((filtered_q32_ + 32768) >> 16));
    estimate_ = fx::sub(g_p, filtered);
    return estimate_;
  }
  Q16 estimate() const { return estimate_; }

 private:
  int64_t filtered_q32_ = 0;
  Q16 estimate_ = Q16::zero();
  bool started_ = false;
};

}  // namespace ltp::joint
