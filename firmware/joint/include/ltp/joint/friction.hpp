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
//
// Presliding extension (PreslidingFriction below): the same sliding band with a bristle state;
// when selected (friction_dynamics) it replaces the static estimate for the feedforward and the
// observer alike.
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
// Implements seed 000 eq. (6)-(7) (docs/equations.md).
inline FrictionEstimate two_sigmoid_friction(const JointParameters& p, const DerivedConstants& k,
                                             Q20 velocity) {
  const Q16 a_v = fx::mul<16>(p.sigmoid_slope_s_rad, velocity);
  const Q30 upper = fx::sigmoid(fx::add(a_v, k.sigmoid_slope_width));
  const Q30 lower = fx::sigmoid(fx::sub(a_v, k.sigmoid_slope_width));
  // Sum and difference of the two values in [0, 1] (Q30), exact:
  // delta * (upper + lower) as two 32x32 products (two SMULLs on the M4 instead of one 64x64
  // multiply): the sum of two Q30 values in [0, 1] may need 32 bits unsigned, their gap does not.
  const int32_t gap_q30 = upper.raw() - lower.raw();  // = 2 half gap, in [0, 2^30]
  // mean = tau_C,min + delta * mid + c v, summed in Q44 (delta * sum is Q46 of 2 mid delta:
  // a floor shift by 3 makes it Q44 of mid delta, error below 2^-44). validate()'s ranges keep
  // every
  // term below 2^62 in magnitude (c <= 100, |v| < 2^11): no overflow.
  const int32_t delta = k.sigmoid_delta_nm.raw();
  const int64_t delta_sum_q46 =
      fx::mul_wide(delta, upper.raw()) + fx::mul_wide(delta, lower.raw());  // delta * 2 mid
  const int64_t mean_q44 = int64_t{p.sigmoid_coulomb_min_nm.raw()} * (int64_t{1} << 28) +
                           (delta_sum_q46 >> 3) +
                           fx::mul_wide(p.sigmoid_viscous_nms_rad.raw(), velocity.raw());
  const int32_t mean = fx::saturate_i32((mean_q44 + (int64_t{1} << 27)) >> 28);
  const auto uncertainty =
      static_cast<int32_t>((fx::mul_wide(delta, gap_q30) + (int64_t{1} << 30)) >> 31);
  return {Q16::from_raw(mean), Q16::from_raw(uncertainty)};
}

// Implements seed 001 eq. (11)-(12) (docs/equations.md).
inline FrictionEstimate coulomb_viscous_friction(const JointParameters& p,
                                                 const DerivedConstants& k, Q20 velocity) {
  const Q16 coulomb = fx::clamp(Q16::from_raw(k.coulomb_slope.apply(velocity.raw())),
                                fx::neg(p.coulomb_nm), p.coulomb_nm);
  return {fx::add(coulomb, fx::mul<16>(p.viscous_nms_rad, velocity)), Q16::zero()};
}

// Always inlined into the tick (GCC otherwise keeps one out-of-line copy: a call, the estimate
// returned through memory, about 10 instructions more per tick on the M4).
[[gnu::always_inline]] inline FrictionEstimate friction_estimate(const JointParameters& p,
                                                                 const DerivedConstants& k,
                                                                 Q20 velocity) {
  switch (p.friction_model) {
    case FrictionModel::kTwoSigmoid:
      return two_sigmoid_friction(p, k, velocity);
    case FrictionModel::kCoulombViscous:
      return coulomb_viscous_friction(p, k, velocity);
    case FrictionModel::kNone:
      break;
  }
  return {Q16::zero(), Q16::zero()};
}

// Presliding friction: the static model's sliding band with a bristle state, the position-
// domain (Dahl) form of the LuGre model's bristle (Canudas de Wit et al. 1995):
//
//   df/dx = sigma0 (g_s(v) - f) / (h + e_0),   g_s = centre + s (h + e(v)),  s = sign(dx),
//   e(v) = max(0, e_0 (1 - |v| / (2 v_s)))
//
// f the bristle torque, x the joint position, h the half band (the static model's Coulomb
// level), e(v) the breakaway excess fading with speed (a linear stand-in for LuGre's
// Stribeck exp(-(v/v_s)^2), equal at v = 0 and gone at 2 v_s). The friction estimate is
// f + viscous v.
//
// Why: seed 000's static model gives zero friction at rest, so while the joint sticks the
// observer attributes the whole holding friction to the operator with the opposite sign, and a
// push below breakaway is invisible until the joint slides. With a bristle, a push moves the
// joint by f / sigma0 (about 1e-4 rad: tens of encoder counts on a motor encoder behind a
// gear) and the same push shows in f; dither creeps f back towards the centre as LuGre does.
// In steady sliding f sits at the band's edge, as the static model does; at a reversal it
// crosses the band within 2 h / sigma0 of travel, following the encoder rather than the
// velocity estimate's 10 ms delay, so the feedforward changes sign when the friction does.
//
// The slope at rest is sigma0 from the band's centre, as LuGre's (dz/dx = 1 - z sigma0 / g);
// LuGre divides by the speed-dependent g(v), this by its value at rest (a constant, so no
// division per tick: the two differ only while the excess has faded, where the bristle is at
// the band's edge anyway, and in how fast a reversal at speed crosses the band).
// Integrated per tick over the exact encoder step (whole counts, no estimator lag), one step
// of the exact exponential approach linearised and clamped at the target (a fraction of at
// most 1): f += min(1, sigma0 |dx| / (h + e_0)) (g_s - f). State in Q20 Nm.
class PreslidingFriction {
 public:
  void reset() { torque_q20_ = 0; }
  // Constant work whatever the step (a step of 0 moves nothing): no value-dependent branch
  // beyond selects. Bounds that make the unsaturated arithmetic safe: |centre| + h + e_0 <= 2
  // torque limits <= 2000 Nm (validate()), inside Q20's +-2048.
  [[gnu::always_inline]] Q16 update(int32_t step_counts, Q20 velocity, const JointParameters& p,
                                    const DerivedConstants& k) {
    // |step| capped at 2^24 counts (any step that large crosses the band anyway).
    uint32_t counts = step_counts < 0 ? 0u - static_cast<uint32_t>(step_counts)
                                      : static_cast<uint32_t>(step_counts);
    counts = counts > (1u << 24) ? (1u << 24) : counts;
    const uint64_t fraction_wide = uint64_t{counts} * k.bristle_approach_q30;  // one UMULL
    const int32_t fraction_q30 =
        fraction_wide > (uint64_t{1} << 30) ? (1 << 30) : static_cast<int32_t>(fraction_wide);
    // Breakaway excess e_0 (1 - |v| / (2 v_s)), none from 2 v_s up.
    const Q20 speed = fx::abs(velocity);
    const int32_t fade = static_cast<int32_t>((int64_t{speed.raw()} * k.stiction_fade_q8) >>
                                              12);  // < e_0 below 2 v_s
    const int32_t excess =
        speed >= k.stiction_fade_end_rad_s ? 0 : p.stiction_excess_nm.raw() - fade;
    const int32_t edge = k.coulomb_friction_nm.raw() + excess;  // h + e(v), Q16
    const int32_t target_q20 = (k.sliding_centre_nm.raw() + (step_counts >= 0 ? edge : -edge)) * 16;
    const int32_t gap =
        fx::sub(Q20::from_raw(target_q20), Q20::from_raw(torque_q20_)).raw();  // one QSUB
    const auto move =
        static_cast<int32_t>((fx::mul_wide(gap, fraction_q30) + (int64_t{1} << 29)) >> 30);
    torque_q20_ = fx::add(Q20::from_raw(torque_q20_), Q20::from_raw(move)).raw();
    // Q20 bristle + Q24 x Q20 viscous, summed in Q44 and rounded once to Q16.
    const Q24 viscous = p.friction_model == FrictionModel::kTwoSigmoid ? p.sigmoid_viscous_nms_rad
                                                                       : p.viscous_nms_rad;
    const int64_t sum_q44 =
        int64_t{torque_q20_} * (int64_t{1} << 24) + fx::mul_wide(viscous.raw(), velocity.raw());
    return Q16::from_raw(fx::saturate_i32((sum_q44 + (int64_t{1} << 27)) >> 28));
  }

 private:
  int32_t torque_q20_ = 0;  // f, Q20 Nm
};

}  // namespace ltp::joint
