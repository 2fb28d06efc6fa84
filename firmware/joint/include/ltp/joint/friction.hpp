// Friction models of the joint module, both as torques in the joint's sign convention
// (positive friction opposes positive velocity: M qdd + ... + tau_fric = tau_motor + tau_ext).
//
// Two-sigmoid probabilistic model (seed 000, section II-B):
//   tau_f,max(v) = tau_C,min + (tau_C,max - tau_C,min) sigma(A (v + B)) + c v
//   tau_f,min(v) = tau_C,min + (tau_C,max - tau_C,min) sigma(A (v - B)) + c v
//   mean = (tau_f,max + tau_f,min) / 2,  uncertainty = (tau_f,max - tau_f,min) / 2
// i.e. the friction is a Gaussian with that mean and that standard deviation: near zero
// velocity the mean is the middle of the Coulomb band and the uncertainty is largest.
//
// Coulomb with a linear zone plus viscous (seed 001, section 2.3):
//   tau = clamp(tau_C v / v_lin, -tau_C, tau_C) + D v;  uncertainty reported as 0.
#pragma once

#include "ltp/fx/sigmoid.hpp"
#include "ltp/joint/derived_constants.hpp"

namespace ltp::joint {

struct FrictionEstimate {
  Q16 mean_nm;
  Q16 uncertainty_nm;
};

// Cost-shaped for a 32-bit core: A v once (A B is a derived constant), the two sigmoids from
// the table, and the mean summed in 64 bits with one rounding.
inline FrictionEstimate two_sigmoid_friction(const JointParameters& p, const DerivedConstants& k, Q20 velocity) {
  const Q16 a_v = fx::mul<16>(p.sigmoid_slope_s_rad, velocity);
  const Q30 upper = fx::sigmoid(fx::add(a_v, k.sigmoid_slope_width));
  const Q30 lower = fx::sigmoid(fx::sub(a_v, k.sigmoid_slope_width));
  // Sum and difference of the two values in [0, 1] (Q30), exact:
  // delta * (upper + lower) as two 32x32 products (two SMULLs on the M4 instead of one 64x64
  // multiply): the sum of two Q30 values in [0, 1] may need 32 bits unsigned, their gap does not.
  const int32_t gap_q30 = upper.raw() - lower.raw();  // = 2 half gap, in [0, 2^30]
  // mean = tau_C,min + delta * mid + c v, summed in Q44 (delta * sum is Q46 of 2 mid delta:
  // a floor shift by 3 makes it Q44 of mid delta, error below 2^-44). validate()'s ranges keep every
  // term below 2^62 in magnitude (c <= 100, |v| < 2^11): no overflow.
  const int32_t delta = k.sigmoid_delta_nm.raw();
  const int64_t delta_sum_q46 = fx::mul_wide(delta, upper.raw()) + fx::mul_wide(delta, lower.raw());  // delta * 2 mid
  const int64_t mean_q44 = int64_t{p.sigmoid_coulomb_min_nm.raw()} * (int64_t{1} << 28) + (delta_sum_q46 >> 3) +
                           fx::mul_wide(p.sigmoid_viscous_nms_rad.raw(), velocity.raw());
  const int32_t mean = fx::saturate_i32((mean_q44 + (int64_t{1} << 27)) >> 28);
  const auto uncertainty = static_cast<int32_t>((fx::mul_wide(delta, gap_q30) + (int64_t{1} << 30)) >> 31);
  return {Q16::from_raw(mean), Q16::from_raw(uncertainty)};
}

inline FrictionEstimate coulomb_viscous_friction(const JointParameters& p, const DerivedConstants& k, Q20 velocity) {
  const Q16 coulomb = fx::clamp(Q16::from_raw(k.coulomb_slope.apply(velocity.raw())), fx::neg(p.coulomb_nm), p.coulomb_nm);
  return {fx::add(coulomb, fx::mul<16>(p.viscous_nms_rad, velocity)), Q16::zero()};
}

// Always inlined into the tick (GCC otherwise keeps one out-of-line copy: a call, the estimate
// returned through memory, about 10 instructions more per tick on the M4).
[[gnu::always_inline]] inline FrictionEstimate friction_estimate(const JointParameters& p, const DerivedConstants& k,
                                                                 Q20 velocity) {
  switch (p.friction_model) {
    case FrictionModel::kTwoSigmoid: return two_sigmoid_friction(p, k, velocity);
    case FrictionModel::kCoulombViscous: return coulomb_viscous_friction(p, k, velocity);
    case FrictionModel::kNone: break;
  }
  return {Q16::zero(), Q16::zero()};
}

}  // namespace ltp::joint
