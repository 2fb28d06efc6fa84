// Joint friction with true stiction: the LuGre model (Canudas de Wit et al., IEEE TAC 1995)
// with the Stribeck effect, in joint units.
//
//   zdot = v - sigma0 |v| z / g(v),   g(v) = Fc + (Fs - Fc) exp(-(v/vs)^2)
//   tau_fric = sigma0 z + sigma1 zdot + sigma2 v
//
// z is the mean bristle deflection [rad]. Below breakaway the joint sits on the bristle
// spring sigma0 (presliding: a small torque tau moves it by about tau / sigma0 and it springs
// back); breakaway takes Fs, sliding needs only Fc + sigma2 v. tau_fric is positive for
// positive velocity: it enters the plant as M qdd + h + tau_fric = tau_motor + tau_ext.
//
// The bristle dynamics are stiff (time constant g / (sigma0 |v|), microseconds while sliding),
// so the plant never integrates them explicitly. Each step is backward Euler in z, with the
// nonsmooth rate sigma0 |v| / g(v) taken at the start-of-step velocity:
//
//   z1 = (z0 + h v1) / (1 + h a0),   a0 = sigma0 |v0| / g(v0)
//
// which makes tau_fric at the end of the step affine in the end-of-step velocity v1. The plant
// solves that together with the arm's dynamics (see plant.hpp): unconditionally stable for
// any sigma0, and exact in steady sliding (z1 = z0 = g(v) sign(v) / sigma0).
#pragma once

namespace ltp::sim {

struct LuGreParameters {
  double bristle_stiffness_nm_rad = 0.0;  // sigma0
  double bristle_damping_nms_rad = 0.0;   // sigma1
  double viscous_nms_rad = 0.0;           // sigma2
  double coulomb_nm = 0.0;                // Fc
  double stiction_nm = 0.0;               // Fs, breakaway torque (>= Fc)
  double stribeck_velocity_rad_s = 0.0;   // vs
};

// Throws std::invalid_argument naming the offending field if the parameters are not
// physical: stiffness and Coulomb friction > 0, stiction >= Coulomb, damping and viscous >= 0,
// Stribeck velocity > 0, all finite.
void validate(const LuGreParameters& parameters);

class LuGreFriction {
 public:
  explicit LuGreFriction(const LuGreParameters& parameters);

  // Friction torque at the end of a step of length step_s as an affine function of the
  // end-of-step velocity v1: tau_fric(v1) = offset_nm + damping_nms_rad * v1.
  struct StepPrediction {
    double offset_nm;
    double damping_nms_rad;
    double retention;  // 1 / (1 + h a0): how much of z0 survives the step
    double step_s;
  };
  StepPrediction predict(double start_velocity_rad_s, double step_s) const;
  // Completes the step once v1 is known: updates the bristle state and the friction torque.
  void finish(const StepPrediction& prediction, double end_velocity_rad_s);
  // Both phases at a prescribed velocity (a joint driven at a known speed).
  void step_at_velocity(double velocity_rad_s, double step_s);

  double bristle_deflection_rad() const { return bristle_deflection_rad_; }
  double torque_nm() const { return torque_nm_; }
  // g(v): the friction torque of steady sliding at velocity v without the viscous part.
  double stribeck_torque_nm(double velocity_rad_s) const;
  // Friction of steady sliding at velocity v: g(v) sign(v) + sigma2 v.
  double steady_state_torque_nm(double velocity_rad_s) const;
  const LuGreParameters& parameters() const { return parameters_; }

 private:
  LuGreParameters parameters_;
  double bristle_deflection_rad_ = 0.0;
  double torque_nm_ = 0.0;
};

}  // namespace ltp::sim
