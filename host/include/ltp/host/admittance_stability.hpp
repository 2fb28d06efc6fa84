// The stability margin of active lead-through, per joint, from a linear model of the loop the
// operator closes (issue 12): hand -> boards' observer -> admittance -> boards' PD -> arm ->
// hand. Decoupled joint by joint (the diagonal of M and of the hand's stiffness in joint space),
// friction left out (compensated, and what remains only adds damping), one host cycle of delay
// (first-order Pade). Per joint j, at a posture:
//
//   hand:       tau_h = (k_j + c_j s)(x_h - q),  k_j = K |J_v,j|^2, c_j = C |J_v,j|^2
//               (K, C: the operator's grip stiffness and damping at the grasp point, N/m, N s/m)
//   observer:   tau_hat = k2 / (s^2 + k1 s + k2) e^{-sT} tau_h   (the designed moving-level gains)
//   admittance: (Mt s + Dt) s q_ref = tau_hat,  Mt = alpha M_jj
//   PD + arm:   M_jj s^2 q = (kp + kd s)(q_ref - q) + tau_h
//
// The closed loop's characteristic polynomial (degree 7) is
//   (P + H) (Mt s^2 + Dt s)(s^2 + k1 s + k2)(1 + sT/2) + H (kd s + kp) k2 (1 - sT/2)
// with P = M_jj s^2 + kd s + kp, H = c_j s + k_j. Its least damped root says how close the
// loop is to oscillating: the operator's grip mode at about sqrt(k_j / Mt) with damping ratio
// zeta. Not a proof of stability of the coupled nonlinear arm: a design aid, checked against
// the firmware-in-the-loop simulation (docs/results.md, "The loop's stability margin").
#pragma once

#include <complex>
#include <stdexcept>
#include <string>
#include <vector>

#include "ltp/host/dynamics.hpp"
#include "ltp/host/model.hpp"

namespace ltp::host {

class StabilityError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct GripModel {
  double stiffness_n_m = 300.0;  // the operator's hand at the grasp point (ltp-sim's hand)
  double damping_ns_m = 10.0;
};

// One joint's loop, its parameters in joint space.
struct JointLoop {
  double inertia_kgm2 = 0.0;                // M_jj at the posture, armature included
  double grip_stiffness_nm_rad = 0.0;       // k_j
  double grip_damping_nms_rad = 0.0;        // c_j
  double admittance_inertia_kgm2 = 0.0;     // Mt
  double admittance_damping_nms_rad = 0.0;  // Dt
  double kp_nm_rad = 0.0, kd_nms_rad = 0.0;
  double observer_k1_per_s = 0.0, observer_k2_per_s2 = 0.0;
  double delay_s = 0.0;
};

struct LoopMargin {
  std::complex<double> least_damped_pole_per_s;
  double damping_ratio = 0.0;    // -Re / |s| of that pole; < 0: the loop oscillates and grows
  double frequency_rad_s = 0.0;  // |s|
  bool stable = false;
};

// The roots of the loop's characteristic polynomial (throws StabilityError for a non-positive
// inertia or non-finite parameter, naming it), and the least damped one.
std::vector<std::complex<double>> loop_poles(const JointLoop& loop);
LoopMargin loop_margin(const JointLoop& loop);

// Every actuated joint's loop at posture q for the given admittance (alpha, Dtilde per joint),
// the boards' PD gains and observer gains (moving level, continuous design at the tick, as
// capped by the velocity estimate), the host's cycle as the delay, and the grip at `frame`'s
// point (the deepest link's origin when frame < 0).
struct LoopSettings {
  double inertia_scale = 1.0;
  std::vector<double> damping_nms_per_rad;    // per actuated joint
  std::vector<double> kp_nm_rad, kd_nms_rad;  // per actuated joint
  double tick_s = 2.5e-4;
  double host_cycle_s = 1e-3;
  GripModel grip;
};
std::vector<JointLoop> joint_loops(const Model& model, const VectorX& q,
                                   const LoopSettings& settings);

}  // namespace ltp::host
