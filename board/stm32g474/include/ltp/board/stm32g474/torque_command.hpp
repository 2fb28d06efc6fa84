// The torque command handed from the joint's control tick to a field-oriented current loop.
//
// The control tick (1 kHz) decides a joint torque; the current loop (PWM rate, typically
// 20-40 kHz, its own higher-priority interrupt) turns a q-axis current setpoint into phase
// voltages. Between them sits this interface: joint torque -> q-axis current, clamped to the
// board's current limit, handed over through a DoubleBuffer (writer: tick; reader: the current
// loop, which preempts the tick, as DoubleBuffer requires).
//
// What a power stage must provide to implement the current loop behind this interface:
//   * a three-phase bridge driven by TIM1 (or HRTIM) complementary PWM with dead time, and a
//     break input wired to the gate driver's fault line so the hardware disables the bridge
//     without software;
//   * phase current sensing of at least two phases, sampled by the ADC in sync with the PWM
//     (injected conversions triggered at the centre of the low-side on-time);
//   * the rotor's electrical angle: from this board's encoder if it sits on the motor shaft, or
//     a separate motor-side sensor when the absolute encoder is on the output (our assumption);
//   * Clarke/Park transforms, d and q PI controllers with anti-windup, inverse Park and space
//     vector modulation, at the PWM rate;
//   * the motor's torque constant, pole pairs and gear ratio (BoardParameters).
// This repository has no power stage yet: the image computes and publishes the setpoint, keeps
// the PWM outputs off, and reports the commanded (not a measured) torque. See docs/board.md.
#pragma once

#include <cstdint>

#include "ltp/fx/q.hpp"

namespace ltp::board::stm32g474 {

struct CurrentSetpoint {
  fx::Q16 iq_a{};           // q-axis (torque-producing) current
  fx::Q16 id_a{};           // d-axis current, 0 below base speed
  bool bridge_enabled = false;
};

struct TorqueToCurrent {
  fx::Q24 amps_per_joint_nm{};   // 1 / (torque constant [Nm/A] * gear ratio)
  fx::Q16 current_limit_a{};     // symmetric limit on iq
};

// The q-axis current for a joint torque, clamped to +-current_limit_a. `saturated` tells the
// caller the torque could not be delivered (it reports the clamped torque, not the asked one).
struct CurrentCommand {
  fx::Q16 iq_a;
  bool saturated;
};

constexpr CurrentCommand current_for_torque(fx::Q16 torque_nm, const TorqueToCurrent& conversion) {
  const fx::Q16 iq = fx::mul<16, 16, 24>(torque_nm, conversion.amps_per_joint_nm);
  const fx::Q16 limit = fx::abs(conversion.current_limit_a);
  const fx::Q16 clamped = fx::clamp(iq, fx::neg(limit), limit);
  return {clamped, clamped != iq};
}

// The joint torque a q-axis current produces: iq / amps_per_joint_nm, computed with the
// reciprocal constant the parameter block also stores (torque_nm_per_amp).
constexpr fx::Q16 torque_for_current(fx::Q16 iq_a, fx::Q24 joint_nm_per_amp) {
  return fx::mul<16, 16, 24>(iq_a, joint_nm_per_amp);
}

}  // namespace ltp::board::stm32g474
