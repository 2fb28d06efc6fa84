// The PD law of seed 000, eq. (4): tau_fb = Kp (q_ref - q) + Kd (qd_ref - qd), no integral
// (exact tracking does not matter in lead-through). Saturating Q16 arithmetic throughout.
#pragma once

#include "ltp/joint/parameters.hpp"

namespace ltp::joint {

inline Q16 pd_torque(const JointParameters& p, Q24 position_ref, Q24 position, Q20 velocity_ref, Q20 velocity) {
  const Q16 p_term = fx::mul<16>(p.kp_nm_rad, fx::sub(position_ref, position));
  const Q16 d_term = fx::mul<16>(p.kd_nms_rad, fx::sub(velocity_ref, velocity));
  return fx::add(p_term, d_term);
}

}  // namespace ltp::joint
