// Damping that adapts to the operator's grip: the admittance's Dtilde is raised while the
// estimated external torques ring in the band of the grip mode, and lowered again when they
// stop.
//
// Why: the loop hand -> estimate -> admittance -> PD -> arm -> hand has a mode set by the
// grip's stiffness against the admittance's inertia (host/admittance_stability.hpp). Its damping
// comes from Dtilde and from the hand's own damping. A light Dtilde spares the operator effort
// with a relaxed hand (the simulated 300 N/m hand: operator force 1.02 N RMS at Dtilde 1 against
// 1.61 N at 2) and lets a firm grip ring (1000 N/m: 6.4 N at Dtilde 1 against 3.0 N at 2, ringing
// at 2.3 Hz). No fixed Dtilde serves both, so, as variable-admittance schemes do (Dimeas and
// Aspragathos, IEEE Trans. Haptics 2016, raise the damping when the interaction force
// oscillates), the damping follows the grip.
//
// The detector, per joint i, each host cycle:
//   band_i  = tau_ext_hat_i band-passed to [band_low_hz, band_high_hz] (second-order Butterworth
//             high-pass and low-pass in cascade),
//   E_band_i, E_all_i = exponential averages over window_s of band_i^2 and tau_ext_hat_i^2,
//   r_i     = sqrt(E_band_i / E_all_i)   (the share of the joint's torque that is ringing),
// counted only on joints whose RMS sqrt(E_all_i) is above floor_nm (a joint the hand does not
// load reads sensor noise, which is wide-band). The grip mode moves the whole arm, so the
// criterion is the mean r over the counted joints: a single joint's r also rises while an
// operator's intentional push changes quickly. From the mean r the target factor is
//   1 + (max_factor - 1) * clamp((r - ratio_start) / (ratio_full - ratio_start), 0, 1),
// and the factor in effect follows it with a first-order lag: attack_s rising, release_s falling
// (a slow release: the ring would return at once if the damping fell as fast as it rose).
//
// Every joint's Dtilde is multiplied by the same factor. No allocation after reset().
#pragma once

#include "ltp/host/dynamics.hpp"

namespace ltp::host {

// What AdmittanceSettings::defaults_for() (ltpd) and the simulation's configs use. Measured on
// the simulated YuMi demo (docs/results.md, "Damping that follows the grip", seeds 1-3): x3
// takes a 1000 N/m grip's operator force from 5.4 .. 6.4 to 3.3 .. 3.4 N RMS and a 3000 N/m
// one's from 15 .. 17 to 5.5 .. 6.2 N, and leaves the 300 N/m hand's run unchanged; x4 and x5
// were no better. The ratio thresholds below: at 0.75 / 0.9 the 1000 N/m grip read 2.7 N, but
// the relaxed hand with 17-bit encoders (a cleaner estimate that shows the light ringing of the
// 300 N/m grip) triggered and its force rose 17 %; at 0.85 / 0.95 it never triggers.
inline constexpr double kDefaultGripDampingMaxFactor = 3.0;

struct GripDampingSettings {
  double max_factor = 1.0;   // the most Dtilde is multiplied by; 1: off. >= 1
  double band_low_hz = 1.5;  // human intent is slower (the demo's square: 0.1 .. 0.5 Hz)
  double band_high_hz = 8.0;
  double window_s = 1.0;
  double ratio_start = 0.85;  // mean r at which the factor starts to rise
  double ratio_full = 0.95;   // mean r at which it reaches max_factor
  double floor_nm = 0.05;     // joints quieter than this (RMS) do not count
  double attack_s = 0.2;
  double release_s = 3.0;
};

// Throws std::invalid_argument naming the field and the reason.
void validate(const GripDampingSettings& s);

class GripDamping {
 public:
  explicit GripDamping(const GripDampingSettings& s = {});  // throws std::invalid_argument

  // Restarts the detector (factor 1) for n joints; the only call that allocates.
  void reset(int joints);
  // Takes new settings (validated first: a bad one changes nothing); the detector's state is
  // kept, the filters are redesigned at the next update.
  void change_settings(const GripDampingSettings& s);

  // One host cycle with the estimate tau_ext_hat (n entries, finite) over dt_s; returns the
  // factor to multiply Dtilde by this cycle.
  double update(const VectorX& tau_ext_hat_nm, double dt_s);

  double factor() const { return factor_; }
  // The mean ringing share over the counted joints of the last update (0 when none counted).
  double ringing_ratio() const { return ratio_; }
  const GripDampingSettings& settings() const { return s_; }

 private:
  struct Biquad {
    double b0 = 1, b1 = 0, b2 = 0, a1 = 0, a2 = 0;
  };
  void design(double dt_s);

  GripDampingSettings s_;
  int n_ = 0;
  double designed_dt_s_ = 0.0;
  Biquad high_pass_, low_pass_;
  // Per joint: each biquad's two states (transposed direct form II), and the two energies.
  VectorX hp_z1_, hp_z2_, lp_z1_, lp_z2_, energy_band_, energy_all_;
  double factor_ = 1.0;
  double ratio_ = 0.0;
};

}  // namespace ltp::host
