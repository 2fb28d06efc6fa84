// Constants the joint module derives from its parameter block when the block is loaded: every
// rate-dependent factor (gains times the tick period, the watchdog in ticks, the dither phase
// step) and every unit conversion, so that a tick does no division and no rate arithmetic.
#pragma once

#include <cstdint>

#include "ltp/fx/scale.hpp"
#include "ltp/joint/parameters.hpp"

namespace ltp::joint {

using fx::ScaleFactor;

struct DerivedConstants {
  // Encoder and velocity estimator.
  ScaleFactor position_q24_per_count;  // 2 pi / counts_per_rev, into Q24 rad
  ScaleFactor velocity_kp_per_tick;    // 2 w / f, applied to a Q30 error into Q40
  ScaleFactor velocity_ki_per_tick2;   // (w / f)^2, applied to a Q30 error into Q40
  // Motor.
  ScaleFactor motor_torque_per_amp;  // Kt * N: Q16 A -> Q16 Nm (joint side)
  ScaleFactor amps_per_torque;       // 1 / (Kt * N): Q16 Nm -> Q16 A
  // Friction.
  Q16 coulomb_friction_nm;    // the modelled Coulomb level, for the dither amplitude
  Q16 sigmoid_delta_nm;       // tau_C,max - tau_C,min
  Q16 sigmoid_slope_width;    // A B, the sigmoids' shift in their argument
  ScaleFactor coulomb_slope;  // tau_C / linear zone: Q20 rad/s -> Q16 Nm
  // Presliding friction (friction.hpp): the sliding band is centre +- coulomb_friction_nm.
  uint32_t bristle_approach_q30;  // sigma0 (2 pi / counts_per_rev) / (h + e_0): the fraction of
                                  // the way to the target one count moves, Q30, at most 1
  int32_t stiction_fade_q8;       // e_0 / (2 v_s) [Nm per rad/s], Q8
  Q20 stiction_fade_end_rad_s;    // 2 v_s: no excess left at or above this speed
  Q16 sliding_centre_nm;          // (upper + lower) / 2 of the sliding band
  // Dither: Bresenham phase accumulator, in units of 1/1000 Hz.
  Q16 dither_amplitude_nm;
  uint32_t dither_phase_step;     // 2 f_dither [mHz] per tick ...
  uint32_t dither_phase_modulus;  // ... modulo f_tick [mHz]: one wrap, one edge
  // Observers.
  ScaleFactor kalman_period;  // 1 / f: Q20 Nm -> Q24 Nms
  ScaleFactor kalman_l1[2];   // k1 / f: Q24 Nms -> Q24 Nms; [0] low, [1] high speed
  ScaleFactor kalman_l2[2];   // k2 / f: Q24 Nms -> Q20 Nm
  ScaleFactor rfob_alpha;     // g / (f + g): Q16 Nm -> Q32 Nm
  // Watchdog: host data older than this many ticks is stale.
  uint32_t watchdog_ticks;
  // Encoder: a step of more counts than this in one tick is a jump (fault::kEncoderJump):
  // twice the velocity limit over one tick, plus two counts.
  uint32_t encoder_step_limit_counts;
};

// Derives the constants of a block that passed validate(). Returns false only for a block that
// validate() rejects (a factor out of range), leaving *out unspecified.
bool derive_constants(const JointParameters& p, DerivedConstants* out);

}  // namespace ltp::joint
