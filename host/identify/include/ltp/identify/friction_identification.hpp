// Friction identification on the arm itself (issue 15): the fits of what an experiment
// (friction_plan.hpp) measured, apart from whatever ran it (the firmware-in-the-loop
// simulation, or ltpd on a real bus: `ltp identify friction`, docs/identification.md).
//
// At constant velocity M qdd = 0 and the joint's own Coriolis term on itself is 0, so the
// torque the motor gives (measured current x Kt x N) minus the model's G(q) + C(q, qd) qd is
// the friction torque. Each move's first part (the acceleration and the settling of the PD and
// of the friction's presliding) is dropped; the steady part gives one point: velocity, mean
// friction torque, and its spread.
//
// The fits:
// - Stribeck (what the boards' presliding model and seed 000's Fig. 2 need): per direction
//   |f| = Fc + (Fs - Fc) exp(-(|v| / vs)^2) + b |v|, vs by a search over a log grid, Fc,
//   Fs - Fc >= 0 and b by linear least squares at each vs (the smallest residual wins).
// - seed 001's Coulomb + viscous: |f| = Fc + b |v| on the points above the Stribeck zone
//   (|v| >= 3 vs), per direction.
// - seed 000's two-sigmoid (coulomb_min, coulomb_max, viscous) from the Stribeck fit's sliding
//   levels: the sigmoids' slope and offset describe the transition below the slowest speed
//   and are not identifiable from sliding points (kept from the config).
// - The uncertainty levels for the Kalman filter's Q_p (seed 000 leaves open how): a friction
//   error that is coloured noise of variance sigma^2 and correlation time tau_c has the white
//   noise intensity 2 sigma^2 tau_c at low frequency, so Q_p = 2 sigma^2 tau_c, with sigma the
//   RMS of the torque about the fit over the steady parts and tau_c the time its
//   autocorrelation takes to fall to 1/e, separately below and above the switch velocity.
#pragma once

#include <cstddef>
#include <stdexcept>
#include <string>
#include <vector>

#include "ltp/host/model.hpp"
#include "ltp/identify/friction_plan.hpp"

namespace ltp::identify {

// One sample of the moving joint: plan time, measured velocity, and the friction torque
// (motor torque minus the model's gravity and velocity terms).
struct Sample {
  double time_s = 0.0;
  double velocity_rad_s = 0.0;
  double friction_nm = 0.0;
};

// One sample from what a board reports while the plan runs (plan time, its velocity and its
// estimate of tau_ext), in one of two ways of running the experiment:
// - board_model null: the boards run the identification block (no friction model, no
//   feedforward, no dither), so the estimate of tau_ext is minus the friction itself;
// - board_model the friction model the board runs (its designed block, as ltpd leaves it):
//   the board's observer subtracted that model's steady friction, so the friction is
//   board_model->steady_torque_nm(v) - tau_ext. At rest and below 1 mrad/s the model is taken
//   in the direction the plan moves (the bristle at its edge that way: what a stuck joint
//   pushed by its PD shows), 0 where the plan is at rest.
Sample friction_sample(const JointPlan& plan, const host::FrictionModel* board_model,
                       double plan_time_s, double velocity_rad_s, double tau_ext_nm);

// friction_sample for a board with a presliding model, whose estimate while a joint sticks is
// its bristle, not the band's edge: the bristle followed from the joint's positions as the
// board follows it from its encoder (firmware/joint friction.hpp, PreslidingFriction: each
// count moves it a fraction sigma0 2 pi / cpr / (h + e_0) of the way to the band's edge in the
// count's direction; over a host cycle's counts, all one way, 1 - (1 - k)^counts of it), the
// friction then the bristle plus viscous less the estimate of tau_ext. Needs the config's
// presliding parameters and encoder_counts_per_rev; without them it is friction_sample. The
// bristle starts at the band's centre (its value in hold is not known) and is right from the
// first move's sliding on.
class DesignedBlockSampler {
 public:
  DesignedBlockSampler(const JointPlan& plan, const host::ActuatorConfig& actuator);
  // Samples in time order.
  Sample sample(double plan_time_s, double position_rad, double velocity_rad_s, double tau_ext_nm);
  bool follows_bristle() const { return fraction_per_count_ > 0.0; }

 private:
  const JointPlan& plan_;
  host::FrictionModel model_;
  double counts_per_rad_ = 0.0;
  double fraction_per_count_ = 0.0;  // 0: no presliding model to follow
  double centre_nm_ = 0.0, half_band_nm_ = 0.0, excess_nm_ = 0.0, fade_end_rad_s_ = 0.0;
  double bristle_nm_ = 0.0;
  double last_counts_ = 0.0;
  bool started_ = false;
};

struct FrictionPoint {
  double velocity_rad_s = 0.0;           // the move's commanded velocity
  double measured_velocity_rad_s = 0.0;  // mean over the steady part
  double friction_nm = 0.0;              // mean over the steady part
  double spread_nm = 0.0;                // standard deviation over the steady part
  int samples = 0;
};

// The points of a plan from its samples (each move's steady part, its first settle_fraction
// dropped, the samples off the commanded velocity too). Moves with fewer than 5 samples there,
// or that stuck and slipped, give no point (stick_slip_moves counts the latter).
std::vector<FrictionPoint> friction_points(const JointPlan& plan,
                                           const std::vector<Sample>& samples,
                                           const ExperimentSettings& settings,
                                           int* stick_slip_moves = nullptr);

// Breakaway from rest: per direction, the moves at the slowest speed at which the joint broke
// away (moved at half the commanded speed at some point: at the slowest speeds a light joint's
// PD may not build up its static friction within the move), and in each the largest friction
// torque in the move's direction from its start to the end of its steady part. The PD's torque
// rises slowly there (kp x the speed): the peak is the static friction the joint held before
// it slid. Means per direction (magnitudes); 0 where no move gave one.
struct Breakaway {
  double positive_nm = 0.0, negative_nm = 0.0;
  int positive_moves = 0, negative_moves = 0;
  double positive_speed_rad_s = 0.0, negative_speed_rad_s = 0.0;  // of the moves used
};
Breakaway breakaway_from_rest(const JointPlan& plan, const std::vector<Sample>& samples);

// ---- the fits -------------------------------------------------------------------------------

struct StribeckFit {
  double coulomb_nm = 0.0;    // Fc, sliding level
  double breakaway_nm = 0.0;  // Fs = Fc + the Stribeck excess
  double stribeck_velocity_rad_s = 0.0;
  double viscous_nms_rad = 0.0;
  double residual_rms_nm = 0.0;
  int points = 0;
};

struct CoulombViscousFit {
  double coulomb_nm = 0.0;
  double viscous_nms_rad = 0.0;
  double residual_rms_nm = 0.0;
  int points = 0;
};

struct DirectionFits {
  StribeckFit stribeck;
  CoulombViscousFit coulomb_viscous;
};

struct JointFrictionFit {
  DirectionFits positive, negative;  // levels are magnitudes in each direction
  // Seed 000's two-sigmoid levels: coulomb_max from the positive direction's sliding level,
  // coulomb_min = -(the negative direction's); viscous the mean of both.
  double coulomb_min_nm = 0.0;
  double coulomb_max_nm = 0.0;
  double viscous_nms_rad = 0.0;
  // Both directions together (means of the magnitudes).
  double coulomb_nm = 0.0;
  double breakaway_nm = 0.0;
  double stribeck_velocity_rad_s = 0.0;
};

// Throws IdentificationError when a direction has fewer than 4 points or none above the
// Stribeck zone.
StribeckFit fit_stribeck(const std::vector<FrictionPoint>& points);
CoulombViscousFit fit_coulomb_viscous(const std::vector<FrictionPoint>& points,
                                      double min_speed_rad_s);
JointFrictionFit fit_joint(const std::vector<FrictionPoint>& points);

// Kalman process noise from the friction's spread (header comment): Q_p = 2 sigma^2 tau_c.
struct UncertaintyLevel {
  double sigma_nm = 0.0;
  double correlation_time_s = 0.0;
  double process_noise_nm2_s = 0.0;  // Q_p
  int samples = 0;
};
struct UncertaintyLevels {
  UncertaintyLevel still, moving;  // below and above switch_velocity_rad_s
};
// Residuals of each move's steady samples about fit (evaluated at the sample's velocity),
// sampled every sample_period_s.
UncertaintyLevels uncertainty_levels(const JointPlan& plan, const std::vector<Sample>& samples,
                                     const JointFrictionFit& fit,
                                     const ExperimentSettings& settings,
                                     double switch_velocity_rad_s, double sample_period_s);

// The fit's mean friction at v (signed, opposing motion positive for v > 0): the Stribeck
// curve of the direction of v.
double stribeck_torque_nm(const JointFrictionFit& fit, double velocity_rad_s);

}  // namespace ltp::identify
