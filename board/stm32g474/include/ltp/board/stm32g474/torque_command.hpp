// The torque command handed from the joint's control tick to a field-oriented current loop.
//
// The control tick (4 kHz) runs the joint module, whose output is already a q-axis current
// command; the current loop (PWM rate, typically 20-40 kHz, its own higher-priority interrupt)
// turns a q-axis current setpoint into phase voltages. Between them sits this interface: the
// command clamped to the power stage's limit, handed over through a DoubleBuffer (writer: the
// tick; reader: the current loop, which preempts the tick, as DoubleBuffer requires).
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
//   * the motor's pole pairs (the torque constant and gear ratio are the joint block's).
// This repository has no power stage yet: the image computes and publishes the setpoint, keeps
// the PWM outputs off, and reports the commanded (not a measured) torque. See docs/board.md.
#pragma once

#include <cstdint>

#include "ltp/fx/q.hpp"

namespace ltp::board::stm32g474 {

struct CurrentSetpoint {
  fx::Q16 iq_a{};  // q-axis (torque-producing) current
  fx::Q16 id_a{};  // d-axis current, 0 below base speed
  bool bridge_enabled = false;
};

// The board's last word on the current: the joint module already turned its torque into a
// q-axis current (JointParameters: torque constant, gear ratio, current limit); the board
// clamps that command to its power stage's limit (BoardParameters::current_limit_a), so a
// joint block written for a bigger motor can never overdrive this stage. `saturated` tells the
// caller the command was cut.
struct CurrentCommand {
  fx::Q16 iq_a;
  bool saturated;
};

constexpr CurrentCommand clamp_to_power_stage(fx::Q16 iq_a, fx::Q16 power_stage_limit_a) {
  const fx::Q16 limit = fx::abs(power_stage_limit_a);
  const fx::Q16 clamped = fx::clamp(iq_a, fx::neg(limit), limit);
  return {clamped, clamped != iq_a};
}

}  // namespace ltp::board::stm32g474
