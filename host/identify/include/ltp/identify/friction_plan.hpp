// The friction identification's experiment (issue 15), apart from its fits: which moves a
// joint makes, and where the plan is at a time. No model, no Eigen: ltpd plans with it
// (host/daemon) and the client rebuilds the same plan from the daemon's answer to fit what
// was recorded (friction_identification.hpp).
//
// The experiment (seed 001's constant-velocity test, extended over a logarithmic set of
// speeds as seed 000's Fig. 2 needs): one joint at a time, the others held, the joint driven
// position-controlled at constant velocity, in both directions, inside a range the user gives.
#pragma once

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

// Everything plan_joint needs, as ltpd plans an identification and answers with it: the
// client (`ltp identify friction`) rebuilds the same plan from the answer to read the
// recording against. to_line() writes one line of "key value" pairs ("plan joint 2 start_rad
// ..."), every number exact (%.17g); from_line() reads it back, and throws
// IdentificationError naming what is missing or bad.
struct PlanRequest {
  int joint = 0;  // model index; the line says joint + 1
  double start_rad = 0.0;
  double velocity_limit_rad_s = 0.0;
  double acceleration_limit_rad_s2 = 0.0;
  ExperimentSettings settings;
  std::string to_line() const;
  static PlanRequest from_line(const std::string& line);
  JointPlan plan() const {
    return plan_joint(joint, start_rad, velocity_limit_rad_s, acceleration_limit_rad_s2, settings);
  }
};

}  // namespace ltp::identify
