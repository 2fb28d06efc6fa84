// The PD law of seed 000, eq. (4): tau_fb = Kp (q_ref - q) + Kd (qd_ref - qd), no integral
// (exact tracking does not matter in lead-through). Saturating Q16 arithmetic throughout.
#pragma once

#include "ltp/joint/parameters.hpp"

namespace ltp::joint {

// Both products summed exactly in Q40 with one rounding: Kp <= 20000 and Kd <= 2000 (validate())
// keep |Kp e| < 2^62 and |Kd e'| 2^4 < 2^62, so the sum cannot overflow.
// Implements seed 000 eq. (4), seed 001 eq. (13) (docs/equations.md).
inline Q16 pd_torque(const JointParameters& p, Q24 position_ref, Q24 position, Q20 velocity_ref,
                     Q20 velocity) {
  const int64_t p_q40 = fx::mul_wide(p.kp_nm_rad.raw(), fx::sub(position_ref, position).raw());
  const int64_t d_q40 =
      fx::mul_wide(p.kd_nms_rad.raw(), fx::sub(velocity_ref, velocity).raw()) * 16;
  return Q16::from_raw(fx::saturate_i32((p_q40 + d_q40 + (int64_t{1} << 23)) >> 24));
}

}  // namespace ltp::joint
