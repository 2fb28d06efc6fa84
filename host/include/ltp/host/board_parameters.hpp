// The parameter block each joint board runs (joint::JointParameters), from what the host knows
// about the joint: its drive hardware (torque constant, gear, current limit, encoder
// resolution), the identified models of the robot config (friction, presliding, observer
// design, limits) and the board tuning (tick rate, PD bandwidth, dither, feedforward
// fraction). One rule for every user: ltpd downloads these blocks to real boards, the
// firmware-in-the-loop simulation and ltp-joint-sim to simulated ones (both over the CAN
// parameter transfer, coordinator/parameter_download.hpp).
#pragma once

#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "ltp/host/dynamics.hpp"
#include "ltp/host/model.hpp"
#include "ltp/joint/parameters.hpp"
#include "ltp/protocol/messages.hpp"

namespace ltp::host {

// The motor and encoder of one joint as the board drives them.
struct DriveHardware {
  double torque_constant_nm_a = 0.0;   // motor side
  double gear_ratio = 0.0;             // motor turns per joint turn
  double current_limit_a = 0.0;        // the drive's continuous limit (the command saturates here)
  double rotor_inertia_kgm2 = 0.0;     // motor side (its reflection sizes the PD)
  int64_t encoder_counts_per_rev = 0;  // joint-side counts per joint turn
};

// BoardTuning (the robot config's board section) is defined in model.hpp.

class BoardParameterError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

// The drive hardware the robot config states for actuated joint `joint` (torque constant,
// gear and rotor from the actuator; current limit and encoder resolution from its optional
// fields). Throws BoardParameterError naming the joint and the missing field.
DriveHardware drive_hardware_from_config(const Model& model, int joint);

// Where a joint's values are sized: the config's board.sizing_posture_rad, else every joint at
// 0 clamped into its limits (actuated joints, radians).
VectorX sizing_posture_rad(const Model& model);

// The wire scales of a joint (docs/protocol.md, "Wire scales"): torque steps of at most 1/4000
// of torque_limit_nm with a range beyond it; coupled momentum steps of at most M_ii x 1e-3
// rad/s; the inertia minifloat's 8 octaves, at least M_ii / 8 .. M_ii x 15.9. inertia_kgm2 is
// the M_ii the wire carries (with the reflected rotor) at the sizing posture. Clamped to the
// protocol's ranges (a joint beyond them is reported by the coordinator as clipped values).
protocol::WireScales wire_scales_for(double torque_limit_nm, double inertia_kgm2);
// The M_ii the wire carries for actuated joint `joint` at sizing_posture_rad(model).
double wire_inertia_at_sizing_posture(const Model& model, int joint);
// The scales each actuated joint's designed block states (board_parameters(), from the
// config's drive hardware). Throws BoardParameterError where the config lacks it.
std::vector<protocol::WireScales> designed_wire_scales(const Model& model);

// joint: actuated index in the model; inertia_kgm2: the links' M_ii at the posture the PD is
// sized for, without the rotor (the reflected N^2 J_rotor is added here: a model whose M has
// the armature on its diagonal would count it twice).
// The observer gains are the host's discrete design at tuning.tick_rate_hz. Throws
// BoardParameterError naming the joint and the field the firmware rejects.
joint::JointParameters board_parameters(const Model& model, int joint, const DriveHardware& drive,
                                        double inertia_kgm2, const BoardTuning& tuning);

}  // namespace ltp::host
