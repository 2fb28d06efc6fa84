// The simulated boards' parameter blocks come from the host's rule (host/board_parameters.hpp)
// with the plant's motor and encoder as the drive hardware (in the simulation the plant is the
// hardware). Nothing of the plant's true friction (LuGre) reaches a board: its friction model is
// the robot config's identified one, as on a robot.
#pragma once

#include "ltp/host/board_parameters.hpp"
#include "ltp/sim/plant/plant.hpp"

namespace ltp::sim {

using host::BoardParameterError;
using host::BoardTuning;

// The plant joint's motor and encoder as DriveHardware.
inline host::DriveHardware drive_hardware(const PlantJoint& plant_joint) {
  host::DriveHardware d;
  d.torque_constant_nm_a = plant_joint.motor.torque_constant_nm_a;
  d.gear_ratio = plant_joint.motor.gear_ratio;
  d.current_limit_a = plant_joint.motor.current_limit_a;
  d.rotor_inertia_kgm2 = plant_joint.motor.rotor_inertia_kgm2;
  d.encoder_counts_per_rev = plant_joint.encoder.counts_per_turn;
  return d;
}

}  // namespace ltp::sim
