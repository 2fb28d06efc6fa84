// What the two identification scenarios (identify_scenario.cpp, identify_gravity_scenario.cpp)
// share: the boards' identification block and starting a planned experiment as a replay.
#pragma once

#include <vector>

#include "ltp/host/model.hpp"
#include "ltp/sim/app/sim_config.hpp"
#include "ltp/sim/loop/simulation.hpp"
#include "ltp/teach/replay.hpp"

namespace ltp::sim::app {

// What the boards run during identification (the block ltpd would download for it): no
// friction model, so that the momentum observer's estimate is the friction itself at constant
// velocity (plus any gravity the host's model lacks), no feedforward and no dither, the PD at
// the given bandwidth; nobody touches the arm (the demo's plant has a hand on it).
SimConfig identification_config(SimConfig c, double pd_bandwidth_rad_s);

// The replay's limits for an identification plan: each joint's velocity limit (2 rad/s where
// the model gives none) and 50 rad/s^2.
teach::JointLimits identification_limits(const host::Model& model);

// Hands the waypoints to the coordinator as a one-phase replay at speed 1 and starts it;
// returns the plan's duration. Throws ScenarioError when the coordinator refuses replay.
double start_identification_replay(Simulation& sim, const std::vector<teach::Waypoint>& waypoints,
                                   const host::Model& model);

}  // namespace ltp::sim::app
