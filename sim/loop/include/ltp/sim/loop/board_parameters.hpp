// The parameter block each simulated joint board runs (joint::JointParameters), from what a
// real installation would download: the drive hardware (torque constant, gear, current
// limit, encoder resolution: the plant's motor and encoder, which are the hardware here) and
// the identified models the host keeps for the joint (friction model, observer kind, limits:
// the robot config). Nothing of the plant's true friction (LuGre) reaches the board: the
// board's friction model is the identified two-sigmoid or Coulomb-viscous one, as on a robot.
#pragma once

#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>

#include "ltp/host/model.hpp"
#include "ltp/joint/parameters.hpp"
#include "ltp/sim/plant/plant.hpp"

namespace ltp::sim {

struct BoardTuning {
  uint32_t tick_rate_hz = 4000;
  // PD on (q_ref, qd_ref): kp = M w^2, kd = 2 zeta w M with M the joint's inertia at the
  // initial posture plus the reflected rotor inertia (plausible; seed 000 gives no gains).
  double pd_bandwidth_rad_s = 30.0;
  double pd_damping_ratio = 1.0;
  // Explicit PD gains for every joint instead of the bandwidth rule (a paper's published gains,
  // e.g. seed 001's Figure 8 experiment). Both or neither; board_parameters() checks.
  std::optional<double> kp_nm_rad;
  std::optional<double> kd_nms_rad;
  double dither_fraction = 0.2;          // of the modelled Coulomb friction (seed 000)
  double friction_feedforward_fraction = 0.8;  // epsilon (seed 000)
  // Observer gains: designed by the host from the robot config (host/observer_gains.hpp).
};

class BoardParameterError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

// joint: actuated index in the model; inertia_kgm2: M_ii at the initial posture. Throws
// BoardParameterError naming the joint and the field the firmware rejects.
joint::JointParameters board_parameters(const host::Model& model, int joint, const JointParameters& plant_joint,
                                        double inertia_kgm2, const BoardTuning& tuning);

}  // namespace ltp::sim
