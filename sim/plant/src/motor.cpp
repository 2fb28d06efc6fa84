#include "ltp/sim/plant/motor.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace ltp::sim {

namespace {
void require(bool condition, const std::string& field, double value, const char* rule) {
  if (!condition) {
    throw std::invalid_argument("motor." + field + " = " + std::to_string(value) + ": " + rule);
  }
}
}  // namespace

void validate(const MotorParameters& p) {
  require(std::isfinite(p.torque_constant_nm_a) && p.torque_constant_nm_a > 0.0,
          "torque_constant_nm_a", p.torque_constant_nm_a, "must be finite and > 0");
  require(std::isfinite(p.gear_ratio) && p.gear_ratio > 0.0, "gear_ratio", p.gear_ratio,
          "must be finite and > 0");
  require(std::isfinite(p.current_limit_a) && p.current_limit_a > 0.0, "current_limit_a",
          p.current_limit_a, "must be finite and > 0");
  require(std::isfinite(p.current_loop_time_constant_s) && p.current_loop_time_constant_s >= 0.0,
          "current_loop_time_constant_s", p.current_loop_time_constant_s,
          "must be finite and >= 0");
  require(std::isfinite(p.rotor_inertia_kgm2) && p.rotor_inertia_kgm2 >= 0.0, "rotor_inertia_kgm2",
          p.rotor_inertia_kgm2, "must be finite and >= 0");
}

Motor::Motor(const MotorParameters& parameters) : parameters_(parameters) {
  validate(parameters_);
}

void Motor::command_current_a(double current_a) {
  if (!std::isfinite(current_a)) {
    throw std::invalid_argument("motor current command must be finite, got " +
                                std::to_string(current_a));
  }
  commanded_current_a_ =
      std::clamp(current_a, -parameters_.current_limit_a, parameters_.current_limit_a);
}

void Motor::advance(double step_s) {
  if (parameters_.current_loop_time_constant_s == 0.0) {
    current_a_ = commanded_current_a_;
    return;
  }
  const double decay = std::exp(-step_s / parameters_.current_loop_time_constant_s);
  current_a_ = commanded_current_a_ + (current_a_ - commanded_current_a_) * decay;
}

double Motor::joint_torque_nm() const {
  return parameters_.gear_ratio * parameters_.torque_constant_nm_a * current_a_;
}

double Motor::reflected_inertia_kgm2() const {
  return parameters_.gear_ratio * parameters_.gear_ratio * parameters_.rotor_inertia_kgm2;
}

}  // namespace ltp::sim
