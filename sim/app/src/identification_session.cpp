// The identification scenarios' shared parts (identification_session.hpp).
#include "identification_session.hpp"

#include <cmath>
#include <utility>

#include "scenario_output.hpp"

namespace ltp::sim::app {

SimConfig identification_config(SimConfig c, double pd_bandwidth_rad_s) {
  for (host::Joint& joint : c.robot.model.joints) joint.actuator.friction = host::FrictionModel{};
  c.settings.arm.board.friction_feedforward_fraction = 0.0;
  c.settings.arm.board.dither_fraction = 0.0;
  c.settings.arm.board.pd_bandwidth_rad_s = pd_bandwidth_rad_s;
  c.plant.hand.reset();
  c.plant.walls.clear();
  return c;
}

teach::JointLimits identification_limits(const host::Model& model) {
  teach::JointLimits limits;
  limits.joint_count = model.actuated_joints();
  for (int i = 0; i < limits.joint_count; ++i) {
    const host::JointLimits& l = model.actuated(i).limits;
    limits.velocity_rad_s[static_cast<std::size_t>(i)] =
        std::isfinite(l.velocity_max_rad_s) ? l.velocity_max_rad_s : 2.0;
    limits.acceleration_rad_s2[static_cast<std::size_t>(i)] = 50.0;
  }
  return limits;
}

double start_identification_replay(Simulation& sim, const std::vector<teach::Waypoint>& waypoints,
                                   const host::Model& model) {
  teach::ReplayPlan plan;
  plan.phases.emplace_back(waypoints, identification_limits(model), 1.0);
  const double duration_s = plan.duration_s();
  sim.coordinator().set_replay_plan(std::move(plan));
  if (!sim.coordinator().request_mode(coordinator::HostMode::replay))
    throw ScenarioError("the coordinator refused replay");
  return duration_s;
}

}  // namespace ltp::sim::app
