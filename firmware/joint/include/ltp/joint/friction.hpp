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

inline FrictionEstimate two_sigmoid_friction(const JointParameters& p, const DerivedConstants& k, Q20 velocity) {
  const Q30 upper = fx::sigmoid(fx::mul<16>(p.sigmoid_slope_s_rad, fx::add(velocity, p.sigmoid_width_rad_s)));
  const Q30 lower = fx::sigmoid(fx::mul<16>(p.sigmoid_slope_s_rad, fx::sub(velocity, p.sigmoid_width_rad_s)));
  // Half sum and half difference of two values in [0, 1]: exact in 64 bits, one rounding each.
  const Q30 mid = Q30::from_raw(static_cast<int32_t>((int64_t{upper.raw()} + lower.raw() + 1) >> 1));
  const Q30 half_gap = Q30::from_raw(static_cast<int32_t>((int64_t{upper.raw()} - lower.raw() + 1) >> 1));
  const Q16 viscous = fx::mul<16>(p.sigmoid_viscous_nms_rad, velocity);
  const Q16 mean = fx::add(fx::add(p.sigmoid_coulomb_min_nm, fx::mul<16>(k.sigmoid_delta_nm, mid)), viscous);
  return {mean, fx::mul<16>(k.sigmoid_delta_nm, half_gap)};
}

inline FrictionEstimate coulomb_viscous_friction(const JointParameters& p, const DerivedConstants& k, Q20 velocity) {
  const Q16 coulomb = fx::clamp(Q16::from_raw(k.coulomb_slope.apply(velocity.raw())), fx::neg(p.coulomb_nm), p.coulomb_nm);
  return {fx::add(coulomb, fx::mul<16>(p.viscous_nms_rad, velocity)), Q16::zero()};
}

inline FrictionEstimate friction_estimate(const JointParameters& p, const DerivedConstants& k, Q20 velocity) {
  switch (p.friction_model) {
    case FrictionModel::kTwoSigmoid: return two_sigmoid_friction(p, k, velocity);
    case FrictionModel::kCoulombViscous: return coulomb_viscous_friction(p, k, velocity);
    case FrictionModel::kNone: break;
  }
  return {Q16::zero(), Q16::zero()};
}

}  // namespace ltp::joint
