// A joint's drive: a motor with its current loop, behind a gear.
//
// The joint board commands a current (what its field-oriented current loop would get). The
// loop is modelled as first order, i1 = ic + (i0 - ic) exp(-h / T), with the command clamped
// to the current limit; T = 0 makes it ideal. The joint torque is gear_ratio * kt * i (no
// gear losses: gear friction is in the joint's LuGre model). The rotor's inertia is reflected
// to the joint as gear_ratio^2 * J_rotor and added to M(q)'s diagonal by the plant.
#pragma once

namespace ltp::sim {

struct MotorParameters {
  double torque_constant_nm_a = 0.0;          // kt, motor side
  double gear_ratio = 1.0;                    // motor turns per joint turn
  double current_limit_a = 0.0;               // |command| is clamped to this
  double current_loop_time_constant_s = 0.0;  // 0: the current follows the command at once
  double rotor_inertia_kgm2 = 0.0;            // motor side
};

// Throws std::invalid_argument naming the offending field.
void validate(const MotorParameters& parameters);

class Motor {
 public:
  explicit Motor(const MotorParameters& parameters);

  // Throws std::invalid_argument for a non-finite command; the previous command is kept.
  void command_current_a(double current_a);
  // Advances the current loop by one plant step.
  void advance(double step_s);

  double commanded_current_a() const { return commanded_current_a_; }
  double current_a() const { return current_a_; }
  double joint_torque_nm() const;
  double reflected_inertia_kgm2() const;
  const MotorParameters& parameters() const { return parameters_; }

 private:
  MotorParameters parameters_;
  double commanded_current_a_ = 0.0;  // after the limit
  double current_a_ = 0.0;
};

}  // namespace ltp::sim
