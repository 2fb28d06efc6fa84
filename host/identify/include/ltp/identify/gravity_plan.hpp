// The payload identification's experiment (gravity_identification.hpp), apart from its fit:
// the postures and the sweeps through them, from each joint's limits alone. No model, no Eigen:
// ltpd plans with it (`identify gravity`) and the client rebuilds the same plan from ltpd's
// answer (GravityPlanRequest::to_line, every number exact) to fit what was recorded.
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace ltp::identify {

class GravityIdentificationError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct GravityPlanSettings {
  int postures = 8;
  // Each posture is the start plus an offset of up to this much per joint (pseudo-random,
  // fixed seed), kept inside the joint's limits by the margin below.
  double posture_spread_rad = 0.8;
  double limit_margin_rad = 0.1;
  // The sweep through a posture: each joint from P - a to P + a and back, one leg each.
  double sweep_amplitude_rad = 0.1;
  double sweep_leg_s = 1.5;
  // From one posture's sweep to the next.
  double move_s = 2.0;
  uint32_t seed = 1;
};

// The plan in plain vectors (one entry per joint): waypoints (the first is the start) and
// their times, the postures, and for posture k the middle of its up leg and of its down leg
// (plan time); the samples within window_s / 2 of each are averaged.
struct GravityPostures {
  std::vector<double> waypoint_times_s;
  std::vector<std::vector<double>> waypoint_positions_rad;
  std::vector<std::vector<double>> postures_rad;
  std::vector<double> up_leg_middle_s;
  std::vector<double> down_leg_middle_s;
  double window_s = 0.0;
  double duration_s = 0.0;
};

// min_rad, max_rad: each joint's limits (+-inf where it has none). Throws
// GravityIdentificationError when a joint's range cannot hold a sweep (names it by number).
GravityPostures plan_gravity_postures(const std::vector<double>& start_rad,
                                      const std::vector<double>& min_rad,
                                      const std::vector<double>& max_rad,
                                      const GravityPlanSettings& settings);

// Everything plan_gravity_postures needs, as one line: "gravity_plan joints N start_rad
// a,b,... min_rad ... max_rad ... postures ... spread_rad ... margin_rad ... amplitude_rad ...
// leg_s ... move_s ... seed ..." (limits without one as -inf / inf).
struct GravityPlanRequest {
  std::vector<double> start_rad, min_rad, max_rad;
  GravityPlanSettings settings;
  std::string to_line() const;
  static GravityPlanRequest from_line(const std::string& line);  // throws, naming what is bad
  GravityPostures plan() const {
    return plan_gravity_postures(start_rad, min_rad, max_rad, settings);
  }
};

}  // namespace ltp::identify
