// Double-precision reference of the firmware joint module (host-only test code). The same
// algorithm as firmware/joint, written independently in floating point from the formulas in
// docs/firmware.md: parameters converted to double, derived constants computed in double,
// std::exp for the sigmoids, a closed form for the dither edges (not an accumulator), double
// states. Tests drive it and the module with the same inputs and bound the difference.
//
// Discrete decisions (moving or still, which Kalman gain set) are thresholds on the velocity:
// where the two implementations' velocities straddle a threshold by a rounding error, their
// decisions differ for a tick. decisions()/adopt_decisions() let a test see such a split, check
// that the velocity was within rounding distance of the threshold, and continue with the
// module's decision instead of comparing two legitimately different control laws.
#pragma once

#include <cstdint>

#include "ltp/joint/joint_module.hpp"

namespace ltp::joint::reference {

struct Command {
  double position_ref_rad = 0;
  double velocity_ref_rad_s = 0;
  double gravity_torque_nm = 0;
  double inertia_kgm2 = 0;
  double coupled_momentum_nms = 0;
  double model_torque_nm = 0;
};

Command to_reference(const HostCommand& c);

struct Output {
  double current_command_a = 0;
  double torque_command_nm = 0;
  double external_torque_nm = 0;
  double velocity_rad_s = 0;
  double friction_mean_nm = 0;
  double friction_uncertainty_nm = 0;
  bool dither_positive = true;
  Mode mode = Mode::kOff;
  uint16_t fault_flags = 0;
};

struct Decisions {
  bool moving = false;
  bool high_speed = false;
};

// The friction model of the parameters, exact (std::exp): mean and uncertainty at a velocity.
struct Friction {
  double mean_nm;
  double uncertainty_nm;
};
Friction friction(const JointParameters& p, double velocity_rad_s);

class JointReference {
 public:
  explicit JointReference(const JointParameters& p);

  // Same rules as the module's (the block is assumed valid: the module validates it).
  void accept_host_command(const Command& c, uint32_t arrival_tick);
  void request_mode(Mode m);
  void rearm();

  // The tick, split in two so that a test can inspect and adopt decisions in between:
  // begin_tick() computes position, velocity, faults and decisions; finish_tick() the rest.
  void begin_tick(int32_t encoder_counts, double motor_current_a, uint32_t tick_count);
  Output finish_tick();
  Decisions decisions() const { return decisions_; }
  void adopt_decisions(const Decisions& d) { decisions_ = d; }
  double velocity_rad_s() const { return velocity_; }

 private:
  bool host_fresh() const;

  JointParameters p_;
  double f_ = 0;
  double rad_per_count_ = 0;
  // Velocity estimator (tracking loop), rad and rad/tick.
  double pll_position_ = 0, pll_velocity_ = 0;
  bool pll_started_ = false;
  // Observers.
  double kalman_p_ = 0, kalman_tau_ = 0;
  bool kalman_started_ = false;
  double rfob_z_ = 0;
  bool rfob_started_ = false;
  // Presliding bristle torque [Nm] and this tick's encoder step [counts].
  double bristle_nm_ = 0;
  int64_t step_counts_ = 0;
  // Time, encoder, host.
  bool started_ = false;
  uint32_t last_tick_count_ = 0;
  int32_t last_encoder_counts_ = 0;
  int64_t encoder_counts_ = 0;
  uint64_t ticks_since_load_ = 0;
  Command command_{};
  bool have_command_ = false;
  void enter_safe_stop() { mode_ = Mode::kSafeStop; }
  uint32_t command_tick_ = 0;
  Mode mode_ = Mode::kOff;
  uint16_t faults_ = 0;
  // Per tick.
  double position_ = 0, velocity_ = 0, motor_current_ = 0;
  Decisions decisions_{};
};

}  // namespace ltp::joint::reference
