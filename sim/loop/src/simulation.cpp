#include "ltp/sim/loop/simulation.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numeric>
#include <stdexcept>
#include <string>
#include <utility>

#include <time.h>

namespace ltp::sim {
namespace {
uint64_t thread_cpu_ns() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<uint64_t>(ts.tv_sec) * 1000000000u + static_cast<uint64_t>(ts.tv_nsec);
}
}  // namespace

Simulation::Simulation(const host::LoadedRobot& robot, const PlantParameters& plant,
                       const Eigen::VectorXd& initial_position, SimulationSettings settings)
    : Simulation(robot, robot, plant, initial_position, std::move(settings)) {}

Simulation::Simulation(const host::LoadedRobot& robot, const host::LoadedRobot& host_robot,
                       const PlantParameters& plant, const Eigen::VectorXd& initial_position,
                       SimulationSettings settings)
    : settings_(std::move(settings)) {
  if (&host_robot != &robot) {
    const int n = robot.model.actuated_joints();
    if (host_robot.model.actuated_joints() != n) {
      throw std::invalid_argument("host robot '" + host_robot.model.name + "' has " +
                                  std::to_string(host_robot.model.actuated_joints()) +
                                  " actuated joints, robot '" + robot.model.name + "' " +
                                  std::to_string(n));
    }
    for (int i = 0; i < n; ++i) {
      if (host_robot.model.actuated(i).actuator.can_node_id !=
          robot.model.actuated(i).actuator.can_node_id) {
        throw std::invalid_argument(
            "host robot joint " + std::to_string(i) + " has CAN node id " +
            std::to_string(host_robot.model.actuated(i).actuator.can_node_id) + ", the robot " +
            std::to_string(robot.model.actuated(i).actuator.can_node_id));
      }
    }
  }
  const double host_ns = std::round(settings_.host_cycle_s * 1e9);
  if (!(host_ns >= 1e4 && host_ns <= 1e8) ||
      std::abs(host_ns - settings_.host_cycle_s * 1e9) > 1e-3) {
    throw std::invalid_argument("host_cycle_s = " + std::to_string(settings_.host_cycle_s) +
                                ": must be a whole number of nanoseconds between 10 us and 100 ms");
  }
  host_ns_ = static_cast<uint64_t>(host_ns);
  settings_.coordinator.cycle_s = settings_.host_cycle_s;
  settings_.coordinator.profile = settings_.profile;
  settings_.arm.profile = settings_.profile;
  settings_.bus.fd = settings_.profile == protocol::Profile::fd;

  arm_ = std::make_unique<SimulatedArm>(robot.model, plant, initial_position, settings_.arm);
  // The host scales each joint's values as the block its board runs says (as ltpd does with
  // the blocks it verified).
  if (settings_.coordinator.wire_scales.empty()) {
    for (std::size_t j = 0; j < arm_->joint_count(); ++j) {
      settings_.coordinator.wire_scales.push_back(node::wire_scales(arm_->board_parameters_of(j)));
    }
  }
  coordinator_ = std::make_unique<coordinator::Coordinator>(host_robot, settings_.coordinator);
  grid_ns_ = std::gcd(std::gcd(arm_->tick_period_ns(), arm_->step_period_ns()), host_ns_);
  if (!settings_.ideal_bus) {
    bus_ = std::make_unique<can::VirtualBus>(settings_.bus);
    host_node_ = bus_->attach("host");
    for (std::size_t j = 0; j < arm_->joint_count(); ++j) {
      joint_nodes_.push_back(bus_->attach(
          "joint" +
          std::to_string(robot.model.actuated(static_cast<int>(j)).actuator.can_node_id)));
    }
  }
  host_frames_.resize(coordinator::kMaxFramesPerCycle);
}

void Simulation::send_from_host(const protocol::CanFrame* frames, std::size_t count) {
  for (std::size_t k = 0; k < count; ++k) {
    if (bus_) {
      if (bus_->send(host_node_, frames[k]) != can::SendStatus::queued) ++stats_.send_rejected;
    } else {
      arm_->deliver(frames[k]);
      ++stats_.frames_to_joints;
    }
  }
}

bool Simulation::host_stalled_at(uint64_t t_ns) const {
  const double t_s = static_cast<double>(t_ns) * 1e-9;
  for (const SimulationSettings::HostStall& s : settings_.host_stalls) {
    if (t_s >= s.start_s && t_s < s.start_s + s.duration_s) return true;
  }
  return false;
}

void Simulation::grid_step() {
  const uint64_t t = now_ns_;
  const bool stalled = host_stalled_at(t);
  if (bus_ && stalled) bus_->advance_to(t);  // the bus goes on; the host reads nothing
  if (bus_ && !stalled) {
    bus_->advance_to(t);
    can::RxFrame rx;
    while (bus_->receive(host_node_, rx)) {
      coordinator_->receive(rx.frame);
      ++stats_.frames_to_host;
    }
    for (std::size_t j = 0; j < joint_nodes_.size(); ++j) {
      while (bus_->receive(joint_nodes_[j], rx)) {
        arm_->deliver_to(j, rx.frame);
        ++stats_.frames_to_joints;
      }
    }
  }
  if (bus_ && stalled) {
    // The joints still receive what is on the bus (nothing new from the host).
    can::RxFrame rx;
    for (std::size_t j = 0; j < joint_nodes_.size(); ++j) {
      while (bus_->receive(joint_nodes_[j], rx)) {
        arm_->deliver_to(j, rx.frame);
        ++stats_.frames_to_joints;
      }
    }
  }
  if (t % host_ns_ == 0 && !stalled) {
    const uint64_t cpu_start = thread_cpu_ns();
    const auto wall_start = std::chrono::steady_clock::now();
    if (settings_.coordinator.analysis_only_external_torque) {
      host::VectorX tau(coordinator_->joint_count());
      for (int j = 0; j < tau.size(); ++j)
        tau[j] = arm_->plant()
                     .hand_torque_nm()[arm_->plant().joint_coordinate(static_cast<std::size_t>(j))];
      coordinator_->set_analysis_external_torque(tau);
    }
    const std::size_t n = coordinator_->cycle(static_cast<double>(t) * 1e-9, host_frames_);
    const auto wall_ns = static_cast<uint64_t>(std::chrono::duration_cast<std::chrono::nanoseconds>(
                                                   std::chrono::steady_clock::now() - wall_start)
                                                   .count());
    const uint64_t cpu_ns = thread_cpu_ns() - cpu_start;
    stats_.host_cycle_work_max_ns = std::max(stats_.host_cycle_work_max_ns, cpu_ns);
    stats_.host_cycle_work_total_ns += cpu_ns;
    if (cpu_ns > host_ns_) ++stats_.host_cycles_over_period;
    stats_.host_cycle_wall_max_ns = std::max(stats_.host_cycle_wall_max_ns, wall_ns);
    if (wall_ns > host_ns_) ++stats_.host_cycles_wall_over_period;
    send_from_host(host_frames_.data(), n);
    last_cycle_ns_ = t;
    cycled_ = true;
    ++stats_.host_cycles;
  }
  arm_->advance_to(t + grid_ns_);
  TimedFrame out;
  while (arm_->next_transmit(out)) {
    if (bus_) {
      // The bus is at t; the frame was queued at a tick in [t, t + G), i.e. at t on this grid.
      if (bus_->send(joint_nodes_[static_cast<std::size_t>(out.joint)], out.frame) !=
          can::SendStatus::queued) {
        ++stats_.send_rejected;
      }
    } else {
      coordinator_->receive(out.frame);
      ++stats_.frames_to_host;
    }
  }
  now_ns_ = t + grid_ns_;
}

void Simulation::run_host_cycle() {
  // Up to and including the next host cycle; while the host is stalled, no cycle runs and the
  // call ends at the next cycle time instead (so that run_until can stop inside a stall and a
  // test can watch the arm during it).
  cycled_ = false;
  bool stepped = false;
  while (!cycled_) {
    if (stepped && now_ns_ % host_ns_ == 0 && host_stalled_at(now_ns_)) break;
    grid_step();
    stepped = true;
  }
}

void Simulation::run_until(double t_s) {
  while (static_cast<double>(now_ns_) * 1e-9 < t_s) {
    run_host_cycle();
  }
}

}  // namespace ltp::sim
