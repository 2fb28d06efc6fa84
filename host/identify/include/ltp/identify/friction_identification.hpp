// Friction identification on the arm itself (issue 15): the experiment and the fits, apart
// from whatever runs it (the firmware-in-the-loop simulation today; ltpd on a real bus is not
// done yet, docs/identification.md).
//
// The experiment (seed 001's constant-velocity test, extended over a logarithmic set of
// speeds as seed 000's Fig. 2 needs): one joint at a time, the others held, the joint driven
// position-controlled at constant velocity, in both directions, inside a range the user gives.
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

namespace ltp::identify {

class IdentificationError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// ---- the experiment ---------------------------------------------------------------------------

struct ExperimentSettings {
  double min_speed_rad_s = 0.005;   // the slowest move (in the linear / Stribeck zone)
  double max_speed_rad_s = 0.5;     // the fastest (at most the joint's limit x max_speed_fraction)
  double max_speed_fraction = 0.5;  // of the joint's velocity limit
  int speeds = 10;                  // logarithmically spaced from min to max
  double range_min_rad = 0.0;       // the range the joint may move in (user-confirmed)
  double range_max_rad = 0.0;
  double acceleration_rad_s2 = 2.0;  // of the ramps (at most the joint's limit)
  double steady_duration_s = 1.5;    // wanted steady time per move (less where the range ends it)
  double min_steady_duration_s = 0.25;  // a move shorter than this at its speed is not planned
  double pause_s = 0.3;                 // at rest between moves
  double settle_fraction = 0.4;         // of each steady part dropped at its start
  // A steady sample counts only where the measured velocity is within this fraction of the
  // commanded one; a move needs min_sliding_fraction of its samples so (else it stuck and
  // slipped: no point, counted in stick_slip_moves).
  double velocity_tolerance = 0.25;
  double min_sliding_fraction = 0.8;
};

// One constant-velocity move of the plan.
struct Move {
  double velocity_rad_s = 0.0;  // signed
  double start_rad = 0.0;       // position where the ramp begins
  double end_rad = 0.0;         // position where it is at rest again
  double ramp_s = 0.0;          // duration of each ramp
  double start_time_s = 0.0;    // plan time at which the ramp up begins
  double steady_start_s = 0.0;  // plan time at which the constant velocity begins
  double steady_end_s = 0.0;    // and ends
  bool measured = true;         // false: the plan's last move, back to the start
};

// The joint's waypoints (time, position) for the whole plan, starting and ending at rest at
// start_rad, and its moves. Forward then back at each speed, slowest first.
struct JointPlan {
  int joint = 0;
  double start_rad = 0.0;
  std::vector<Move> moves;
  std::vector<double> waypoint_times_s;
  std::vector<double> waypoint_positions_rad;
  double duration_s = 0.0;
};

// Throws IdentificationError naming the field for a range that does not hold the start, a
// non-positive speed or speed count, or a range too short for even the slowest move.
JointPlan plan_joint(int joint, double start_rad, double velocity_limit_rad_s,
                     double acceleration_limit_rad_s2, const ExperimentSettings& settings);

// The reference position and velocity of the plan at time t (linear between the ramps, the
// ramps at constant acceleration); the plan is at rest at its start before 0 and after its end.
struct PlanPoint {
  double q_rad = 0.0;
  double qd_rad_s = 0.0;
};
PlanPoint sample_plan(const JointPlan& plan, double t_s);

// One sample of the moving joint: plan time, measured velocity, and the friction torque
// (motor torque minus the model's gravity and velocity terms).
struct Sample {
  double time_s = 0.0;
  double velocity_rad_s = 0.0;
  double friction_nm = 0.0;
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
