// One firmware-in-the-loop simulation: the simulated arm (plant + one JointNode per joint at
// its tick rate), the host coordinator at its cycle, and every frame between them over the
// timed virtual CAN bus (sim/can: arbitration, exact frame times with stuffing, latency,
// fault injection). One bus node for the host, one per joint.
//
// Time runs on a grid of G = gcd(plant step, board tick, host cycle) nanoseconds (50 us for
// 10 kHz / 4 kHz / 1 kHz). At each grid point t, in this order:
//   1. the bus runs to t; every frame delivered by then goes to its receiver (the host's
//      coordinator, or the joint node attached to that bus node);
//   2. at a host cycle, the coordinator's cycle(t) and its frames go onto the bus at t;
//   3. the arm runs its ticks and plant steps in [t, t + G); frames the joints queue at a tick
//      go onto the bus at that tick's time.
// Deliveries only matter at the receiver's next tick or cycle, both on the grid, so the grid
// loses no timing: a frame delivered at 240 us is used by the tick at 250 us, exactly as on a
// board.
//
// `ideal_bus` replaces the bus by a zero-latency, zero-duration hand-over (for comparisons and
// tests of the loop itself; marked as such in every output).
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include <Eigen/Core>

#include "ltp/coordinator/coordinator.hpp"
#include "ltp/host/model_loader.hpp"
#include "ltp/sim/can/virtual_bus.hpp"
#include "ltp/sim/loop/simulated_arm.hpp"
#include "ltp/sim/plant/plant.hpp"

namespace ltp::sim {

struct SimulationSettings {
  double host_cycle_s = 1e-3;
  coordinator::CoordinatorSettings coordinator;  // its cycle_s and profile are set from here
  SimulatedArmSettings arm;                      // its profile is set from here
  protocol::Profile profile = protocol::Profile::fd;
  can::BusSettings bus;  // bus.fd follows the profile
  bool ideal_bus = false;
  // Fault injection: windows [start_s, start_s + duration_s) in which the host stalls (a
  // descheduled ltpd): it neither reads the bus (frames wait in its receive queue) nor runs its
  // cycle; it resumes at the first cycle time after the window, as ltpd's deadline clock does.
  // (On the timed bus; with ideal_bus the joints' frames still reach the host at once.)
  struct HostStall {
    double start_s = 0;
    double duration_s = 0;
  };
  std::vector<HostStall> host_stalls;
};

struct LoopStatistics {
  uint64_t host_cycles = 0;
  uint64_t frames_to_joints = 0;
  uint64_t frames_to_host = 0;
  uint64_t send_rejected = 0;  // bus refused a frame (queue full, bus-off)
  // Time of the coordinator's cycle (what ltpd's cycle thread computes each period; the
  // frames' reception is not in it): the thread's CPU time, which a real-time thread that is
  // not preempted would need, and the wall clock, which on a shared machine includes being
  // descheduled. Measured, so they vary with the machine; the simulation does not depend on them.
  uint64_t host_cycle_work_max_ns = 0;    // CPU time
  uint64_t host_cycle_work_total_ns = 0;  // CPU time
  uint64_t host_cycles_over_period = 0;   // CPU time longer than the host period: a missed deadline
  uint64_t host_cycle_wall_max_ns = 0;
  uint64_t host_cycles_wall_over_period = 0;
};

class Simulation {
 public:
  Simulation(const host::LoadedRobot& robot, const PlantParameters& plant,
             const Eigen::VectorXd& initial_position, SimulationSettings settings);
  // The host's coordinator runs host_robot's model instead of the plant's robot (a model error
  // on purpose, e.g. seed 001's fixed-base model of a floating robot). The boards still get
  // their parameters from robot. host_robot must have the same actuated joints with the same
  // CAN node ids (std::invalid_argument otherwise).
  Simulation(const host::LoadedRobot& robot, const host::LoadedRobot& host_robot,
             const PlantParameters& plant, const Eigen::VectorXd& initial_position,
             SimulationSettings settings);

  // Runs up to and including the next host cycle (the coordinator's cycle at time_s()); while
  // the host is stalled (host_stalls), one host period without a cycle.
  void run_host_cycle();
  // Whether the host is stalled (host_stalls) at t_ns.
  bool host_stalled_at(uint64_t t_ns) const;
  // Runs host cycles while their time is below t_s.
  void run_until(double t_s);

  // Time of the last host cycle run [s], and the grid time reached [ns].
  double time_s() const { return static_cast<double>(last_cycle_ns_) * 1e-9; }
  uint64_t now_ns() const { return now_ns_; }
  uint64_t grid_ns() const { return grid_ns_; }
  uint64_t host_cycle_ns() const { return host_ns_; }

  coordinator::Coordinator& coordinator() { return *coordinator_; }
  const coordinator::Coordinator& coordinator() const { return *coordinator_; }
  SimulatedArm& arm() { return *arm_; }
  const SimulatedArm& arm() const { return *arm_; }
  // Null with ideal_bus.
  can::VirtualBus* bus() { return bus_.get(); }
  const can::VirtualBus* bus() const { return bus_.get(); }
  can::NodeId host_node() const { return host_node_; }
  can::NodeId joint_node(std::size_t joint) const { return joint_nodes_.at(joint); }
  const LoopStatistics& statistics() const { return stats_; }
  const SimulationSettings& settings() const { return settings_; }

 private:
  void grid_step();
  void send_from_host(const protocol::CanFrame* frames, std::size_t count);

  SimulationSettings settings_;
  std::unique_ptr<coordinator::Coordinator> coordinator_;
  std::unique_ptr<SimulatedArm> arm_;
  std::unique_ptr<can::VirtualBus> bus_;
  can::NodeId host_node_ = 0;
  std::vector<can::NodeId> joint_nodes_;
  uint64_t grid_ns_ = 0;
  uint64_t host_ns_ = 0;
  uint64_t now_ns_ = 0;  // next grid point to run
  uint64_t last_cycle_ns_ = 0;
  bool cycled_ = false;
  std::vector<protocol::CanFrame> host_frames_;
  LoopStatistics stats_;
};

}  // namespace ltp::sim
