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

// States in 32 bits: p_hat in Q24 Nms (the measured momentum's format, +-128 Nms, step 6e-8)
// and tau_hat in Q20 Nm (+-2048 Nm, step 9.5e-7). Every gain maps to a coarser or equal format
// (1/f: Q20 -> Q24, k1/f: Q24 -> Q24, k2/f: Q24 -> Q20), so each product is one SMULL and a
// 32-bit shift (ScaleFactor's fast path). Rounding of p_hat, at most one LSB per tick, acts like
// a torque disturbance of at most 6e-8 f Nm (2.4e-4 Nm at 4 kHz) and averages out; the
// reference equivalence test bounds the effect on tau_hat.
class KalmanObserver {
 public:
  void reset() { started_ = false; }
  // Implements seed 000 eq. (12)-(16), eq. (13) (docs/equations.md).
  Q16 update(Q24 momentum_nms, Q16 input_torque_nm, bool high_speed, const DerivedConstants& k) {
    if (!started_) {
      started_ = true;
      momentum_ = momentum_nms.raw();
      torque_q20_ = 0;
    }
    const int32_t error_q24 =
        fx::sub(momentum_nms, Q24::from_raw(momentum_)).raw();  // one QSUB on the M4
    const int32_t drive_q20 = fx::saturate_i32(int64_t{input_torque_nm.raw()} * 16 + torque_q20_);
    const int index = high_speed ? 1 : 0;
    momentum_ = fx::saturate_i32(int64_t{momentum_} + k.kalman_period.apply(drive_q20) +
                                 k.kalman_l1[index].apply(error_q24));
    torque_q20_ =
        fx::add(Q20::from_raw(torque_q20_), Q20::from_raw(k.kalman_l2[index].apply(error_q24)))
            .raw();
    return estimate();
  }
  Q16 estimate() const {
    return Q16::from_raw(static_cast<int32_t>((int64_t{torque_q20_} + 8) >> 4));
  }

 private:
  int32_t momentum_ = 0;    // p_hat, Q24 Nms
  int32_t torque_q20_ = 0;  // tau_hat, Q20 Nm
  bool started_ = false;
};

class ReactionForceObserver {
 public:
  void reset() { started_ = false; }
  // Implements seed 001 eq. (8)-(10) (docs/equations.md).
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
