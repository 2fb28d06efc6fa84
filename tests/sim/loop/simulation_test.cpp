// The firmware in the loop on the YuMi arm: the boards and the host talk over the timed bus,
// the arm holds itself in passive lead-through and follows the operator's hand, frames have
// their timing, a silent joint stops the arm, and runs are deterministic.
#include <algorithm>
#include <cmath>
#include <iostream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "ltp/source_tree.hpp"
#include "ltp/teach/replay.hpp"

#include "ltp/host/dynamics.hpp"
#include "ltp/sim/loop/simulation.hpp"
#include "ltp/sim/plant/plant_config.hpp"

namespace ltp::sim {
namespace {

struct YumiSetup {
  host::LoadedRobot robot =
      host::load_robot(std::string(ltp::source_tree::models_dir()) + "/yumi_arm/yumi_arm.yaml");
  PlantParameters plant = load_plant_config(std::string(ltp::source_tree::root()) + "/sim/config" +
                                            "/yumi_arm_plant.yaml");
  Eigen::VectorXd q0 = (Eigen::VectorXd(7) << 0.0, -0.6, 0.0, 0.5, 0.0, 0.6, 0.0).finished();
};

Simulation make(const YumiSetup& s, SimulationSettings settings = {}) {
  return Simulation(s.robot, s.plant, s.q0, settings);
}

// The rotors are counted once: the plant's motors carry them (its rigid body drops the host
// config's armature), and the host's model, whose config names the same 2e-7 kg m^2 rotors,
// then has the plant's whole joint-space inertia.
TEST(SimulationLoop, ThePlantCountsTheRotorsOnceAndTheHostModelHasThem) {
  YumiSetup s;
  Simulation sim = make(s);
  const int n = s.robot.model.coordinates();
  Eigen::MatrixXd plant_links(n, n);
  sim.arm().rigid_body_model().mass_matrix(s.q0, plant_links);
  host::Data data(s.robot.model);
  host::forward_kinematics(s.robot.model, data, s.q0);
  host::mass_matrix(s.robot.model, data);
  for (int i = 0; i < n; ++i) {
    const double rotor =
        sim.arm().plant().motor(static_cast<std::size_t>(i)).reflected_inertia_kgm2();
    EXPECT_NEAR(rotor, 0.002, 1e-12);
    EXPECT_NEAR(data.M(i, i), plant_links(i, i) + rotor, 1e-12) << "joint " << i;
    for (int j = 0; j < n; ++j) {
      if (j != i) {
        EXPECT_NEAR(data.M(i, j), plant_links(i, j), 1e-12);
      }
    }
  }
}

TEST(SimulationLoop, PassiveLeadThroughHoldsTheArmAgainstGravityWithoutAHand) {
  YumiSetup s;
  s.plant.hand.reset();
  Simulation sim = make(s);
  ASSERT_TRUE(sim.coordinator().request_mode(coordinator::HostMode::passive));
  sim.run_until(1.0);
  EXPECT_EQ(sim.coordinator().status().mode, coordinator::HostMode::passive);
  EXPECT_TRUE(sim.coordinator().status().mode_confirmed);
  EXPECT_FALSE(sim.coordinator().status().safe_stop);
  const double drift = (sim.arm().plant().position() - s.q0).cwiseAbs().maxCoeff();
  std::cout << "passive, no hand, 1 s: largest joint drift " << drift << " rad\n";
  EXPECT_LT(drift, 0.02);
}

// Active lead-through with nobody touching the arm: the admittance must not walk it away,
// and the joints should not hunt. Measured at two host rates:
// 1 kHz, and 100 Hz as in the VM test, both with that test's 1 Nm torque deadband. (In the VM
// the shoulder hunts by up to +-5 mrad, most likely from the emulated processor's stalls.)
TEST(SimulationLoop, ActiveLeadThroughStaysStillWithoutAHand) {
  for (const double cycle_s : {1e-3, 1e-2}) {
    YumiSetup s;
    s.plant.hand.reset();
    SimulationSettings settings;
    settings.host_cycle_s = cycle_s;
    settings.coordinator.admittance = host::AdmittanceSettings::defaults_for(s.robot.model);
    settings.coordinator.admittance.torque_deadband_nm = Eigen::VectorXd::Constant(7, 1.0);
    Simulation sim = make(s, settings);
    ASSERT_TRUE(sim.coordinator().request_mode(coordinator::HostMode::active));
    sim.run_until(1.0);
    ASSERT_EQ(sim.coordinator().status().mode, coordinator::HostMode::active);
    ASSERT_TRUE(sim.coordinator().status().mode_confirmed);
    Eigen::VectorXd lo = sim.arm().plant().position(), hi = lo;
    const Eigen::VectorXd at_1s = lo;
    for (int k = 1; k <= 200; ++k) {
      sim.run_until(1.0 + 0.01 * k);
      lo = lo.cwiseMin(sim.arm().plant().position());
      hi = hi.cwiseMax(sim.arm().plant().position());
    }
    const double spread = (hi - lo).maxCoeff();
    const double drift = (sim.arm().plant().position() - at_1s).cwiseAbs().maxCoeff();
    Eigen::Index worst = 0;
    (hi - lo).maxCoeff(&worst);
    std::cout << "active, no hand, host cycle " << cycle_s << " s, 1 to 3 s: widest joint spread "
              << spread << " rad (joint " << worst + 1 << "), largest drift " << drift << " rad\n";
    EXPECT_FALSE(sim.coordinator().status().safe_stop);
    // Measured 18 Dec: 0.11 / 0.06 mrad at 1 kHz, 1.4 / 1.4 mrad at 100 Hz (joint 4).
    const double bound_rad = cycle_s < 5e-3 ? 0.001 : 0.005;
    EXPECT_LT(drift, bound_rad) << "cycle " << cycle_s;
    EXPECT_LT(spread, bound_rad) << "cycle " << cycle_s;
  }
}

TEST(SimulationLoop, PassiveLeadThroughFollowsTheHand) {
  YumiSetup s;
  Simulation sim = make(s);
  ASSERT_TRUE(sim.coordinator().request_mode(coordinator::HostMode::passive));
  sim.run_until(2.5);
  const Eigen::Vector3d hand =
      sim.arm().plant().hand()->hand_position_m(sim.arm().plant().time_s());
  const Eigen::Vector3d grasp = sim.arm().rigid_body_model().point_position_m(
      6, s.plant.hand->grasp.point_in_link_m, sim.arm().plant().position());
  std::cout << "passive, hand after 2.5 s: hand " << hand.transpose() << " grasp "
            << grasp.transpose() << " force " << sim.arm().plant().hand_force_n().transpose()
            << "\n";
  const double moved = (sim.arm().plant().position() - s.q0).norm();
  EXPECT_GT(moved, 0.05);
  EXPECT_LT((hand - grasp).norm(), 0.05);
  EXPECT_FALSE(sim.coordinator().status().safe_stop);
}

TEST(SimulationLoop, StatesArriveEveryCycleOverTheTimedBus) {
  YumiSetup s;
  s.plant.hand.reset();
  Simulation sim = make(s);
  ASSERT_TRUE(sim.coordinator().request_mode(coordinator::HostMode::passive));
  sim.run_until(0.2);
  // 50 us grid for 10 kHz / 4 kHz / 1 kHz.
  EXPECT_EQ(sim.grid_ns(), 50'000u);
  const coordinator::CoordinatorStatus& st = sim.coordinator().status();
  for (int i = 0; i < 7; ++i) {
    // One state per Sync: every cycle but the last (its states are still on the bus).
    EXPECT_GE(st.joints[static_cast<std::size_t>(i)].states_received,
              sim.statistics().host_cycles - 2)
        << i;
    EXPECT_LE(st.joints[static_cast<std::size_t>(i)].cycles_since_state, 1) << i;
  }
  EXPECT_EQ(st.decode_errors.total(), 0u);
  EXPECT_EQ(sim.statistics().send_rejected, 0u);
  const can::BusStatistics& bus = sim.bus()->statistics();
  // Per cycle: Sync + 2 FD reference parts + 7 states (+ a few mode commands at the start).
  EXPECT_GE(bus.frames, 10u * (sim.statistics().host_cycles - 1));
  EXPECT_LE(bus.frames, 10u * sim.statistics().host_cycles + 20u);
  std::cout << "bus load " << 100.0 * bus.load() << " %, max queueing delay "
            << bus.max_queueing_delay_ns / 1000.0 << " us\n";
  EXPECT_GT(bus.load(), 0.2);
  EXPECT_LT(bus.load(), 0.9);
}

TEST(SimulationLoop, AJointWhoseStatesAreLostStopsTheArm) {
  YumiSetup s;
  s.plant.hand.reset();
  Simulation sim = make(s);
  ASSERT_TRUE(sim.coordinator().request_mode(coordinator::HostMode::passive));
  sim.run_until(0.1);
  ASSERT_FALSE(sim.coordinator().status().safe_stop);
  can::FaultRule lose;
  lose.action = can::FaultAction::drop;
  lose.id = protocol::kIdStateBase + 3;  // joint 3's state frames never reach anybody
  sim.bus()->add_fault_rule(lose);
  const double lost_at_s = sim.time_s();
  while (!sim.coordinator().status().safe_stop && sim.time_s() < lost_at_s + 0.1)
    sim.run_host_cycle();
  const coordinator::CoordinatorStatus& st = sim.coordinator().status();
  ASSERT_TRUE(st.safe_stop);
  EXPECT_EQ(st.first_missing_joint, 2);  // model index of CAN joint 3
  const double detect_ms = (sim.time_s() - lost_at_s) * 1e3;
  std::cout << "lost joint detected after " << detect_ms << " ms\n";
  EXPECT_NEAR(detect_ms, coordinator::CoordinatorSettings{}.missing_after_cycles + 1.0, 1.0);
  sim.run_until(sim.time_s() + 0.02);
  for (std::size_t j = 0; j < 7; ++j) {
    EXPECT_EQ(sim.arm().node(j).module().state().mode, joint::Mode::kSafeStop) << j;
  }
}

TEST(SimulationLoop, AHostModelWithOtherJointsIsRefused) {
  YumiSetup s;
  const host::LoadedRobot other =
      host::load_robot(std::string(ltp::source_tree::models_dir()) +
                       "/air_floating_planar/air_floating_planar_fixed_base.yaml");
  try {
    Simulation sim(s.robot, other, s.plant, s.q0, SimulationSettings{});
    ADD_FAILURE() << "a 3-joint host model was accepted for the 7-joint arm";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("3 actuated joints"), std::string::npos) << e.what();
  }
}

// Plant joints are matched by position; one named for another joint is refused (issue 14:
// the names were never checked).
TEST(SimulationLoop, APlantJointNamedForAnotherJointIsRefused) {
  YumiSetup s;
  std::swap(s.plant.joints[2].name, s.plant.joints[3].name);
  try {
    make(s);
    ADD_FAILURE() << "a plant with two joints swapped was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("plant joint 3 is named 'yumi_joint_3'"),
              std::string::npos)
        << e.what();
  }
}

TEST(SimulationLoop, TheSameSeedGivesTheSameRunAndAnotherSeedAnother) {
  auto run = [](uint64_t seed) {
    YumiSetup s;
    s.plant.seed = seed;
    Simulation sim = make(s);
    sim.coordinator().request_mode(coordinator::HostMode::passive);
    sim.run_until(0.3);
    // The position and the boards' estimates of tau_ext (which see the current sensors' noise).
    Eigen::VectorXd out(14);
    for (int j = 0; j < 7; ++j) {
      out[j] = sim.arm().plant().position()[j];
      out[7 + j] = sim.arm()
                       .node(static_cast<std::size_t>(j))
                       .module()
                       .state()
                       .external_torque_nm.to_double();
    }
    return out;
  };
  const Eigen::VectorXd a = run(7), b = run(7), c = run(8);
  EXPECT_EQ(a, b);
  EXPECT_NE(a.tail(7), c.tail(7));  // the current sensors' noise differs
}

}  // namespace
// Fault campaign (issue 13, docs/reliability.md): a fault rule on every frame of the bus with
// probability p, active lead-through with the hand guiding the arm for 3 s (or without a
// hand). What the user feels: the hand's force, the arm's distance from the fault-free run,
// whether and when it stops, and how far it moves after.
namespace {

struct BusFaultRun {
  double force_rms_n = 0, worst_deviation_rad = 0, stop_s = -1, moved_after_stop_rad = 0;
  uint64_t error_frames = 0, bus_off_events = 0;
};

BusFaultRun run_with_bus_fault(can::FaultAction action, double p, bool hand,
                               std::vector<Eigen::VectorXd>* fault_free) {
  YumiSetup s;
  if (!hand) s.plant.hand.reset();
  Simulation sim = make(s);
  if (p > 0) {
    can::FaultRule rule;
    rule.action = action;
    rule.probability = p;
    sim.bus()->add_fault_rule(rule);
  }
  EXPECT_TRUE(sim.coordinator().request_mode(coordinator::HostMode::active));
  BusFaultRun r;
  double force2 = 0;
  int n = 0;
  Eigen::VectorXd at_stop;
  for (int k = 1; k <= 300; ++k) {
    sim.run_until(0.01 * k);
    const Eigen::VectorXd q = sim.arm().plant().position();
    if (hand && p == 0) {
      fault_free->push_back(q);
    } else if (hand) {
      r.worst_deviation_rad =
          std::max(r.worst_deviation_rad,
                   (q - (*fault_free)[static_cast<std::size_t>(k - 1)]).cwiseAbs().maxCoeff());
    }
    force2 += sim.arm().plant().hand_force_n().squaredNorm();
    ++n;
    if (sim.coordinator().status().safe_stop && r.stop_s < 0) {
      r.stop_s = sim.time_s();
      at_stop = q;
    }
    if (r.stop_s >= 0)
      r.moved_after_stop_rad =
          std::max(r.moved_after_stop_rad, (q - at_stop).cwiseAbs().maxCoeff());
  }
  r.force_rms_n = std::sqrt(force2 / n);
  r.error_frames = sim.bus()->statistics().error_frames;
  r.bus_off_events = sim.bus()->node_statistics(sim.host_node()).bus_off_events;
  for (std::size_t j = 0; j < 7; ++j)
    r.bus_off_events += sim.bus()->node_statistics(sim.joint_node(j)).bus_off_events;
  std::cout << "FAULT " << (action == can::FaultAction::drop ? "lost" : "corrupted") << " frames "
            << p * 100 << " %" << (hand ? ", hand guiding" : ", no hand") << ": hand force RMS "
            << r.force_rms_n << " N, worst joint off the fault-free run " << r.worst_deviation_rad
            << " rad, safe stop "
            << (r.stop_s < 0 ? std::string("none") : "at " + std::to_string(r.stop_s) + " s")
            << ", moved after the stop " << r.moved_after_stop_rad << " rad, error frames "
            << r.error_frames << ", bus-off events " << r.bus_off_events << ", implausible states "
            << sim.coordinator().status().implausible_states_total << " (first stopped joint "
            << sim.coordinator().status().first_stopped_joint << ", first missing "
            << sim.coordinator().status().first_missing_joint << ", joint modes";
  for (std::size_t j = 0; j < 7; ++j)
    std::cout << " " << static_cast<int>(sim.arm().node(j).module().state().mode) << "/f"
              << sim.arm().node(j).module().state().fault_flags;
  std::cout << ")\n";
  return r;
}

}  // namespace

// Every frame lost with probability p (acknowledged, never delivered: states, references, mode
// commands alike).
TEST(FaultCampaign, LostFramesAtOneTenAndFiftyPercent) {
  std::vector<Eigen::VectorXd> fault_free;
  const BusFaultRun clean = run_with_bus_fault(can::FaultAction::drop, 0.0, true, &fault_free);
  EXPECT_LT(clean.stop_s, 0.0);
  for (const double p : {0.01, 0.10, 0.50}) {
    const BusFaultRun r = run_with_bus_fault(can::FaultAction::drop, p, true, &fault_free);
    if (p <= 0.10) {
      // A frame in ten lost: the arm keeps following the hand as it did, no stop.
      EXPECT_LT(r.stop_s, 0.0) << p;
      EXPECT_LT(r.force_rms_n, 1.5 * clean.force_rms_n) << p;
    }
    // Without a hand, an arm that stops stays where it stopped: damped, its gravity held (a
    // hand still moves a stopped arm: safe stop is damping, not a brake).
    const BusFaultRun alone = run_with_bus_fault(can::FaultAction::drop, p, false, nullptr);
    if (alone.stop_s >= 0) {
      EXPECT_LT(alone.moved_after_stop_rad, 0.01) << p;
    }
  }
}

// Every transmission attempt corrupted with probability p: the receivers see a CRC error, an
// error frame destroys the attempt and the sender retransmits (CAN's own recovery), so frames
// arrive late rather than not at all; the error counters climb by 8 per error and fall by 1
// per good frame, and at 50 % the senders go bus-off and recover.
TEST(FaultCampaign, CorruptedFramesAtOneTenAndFiftyPercent) {
  std::vector<Eigen::VectorXd> fault_free;
  const BusFaultRun clean = run_with_bus_fault(can::FaultAction::corrupt, 0.0, true, &fault_free);
  EXPECT_LT(clean.stop_s, 0.0);
  EXPECT_EQ(clean.error_frames, 0u);
  for (const double p : {0.01, 0.10, 0.50}) {
    const BusFaultRun r = run_with_bus_fault(can::FaultAction::corrupt, p, true, &fault_free);
    EXPECT_GT(r.error_frames, 0u) << p;
    if (p <= 0.10) {
      EXPECT_LT(r.stop_s, 0.0) << p;
      EXPECT_LT(r.force_rms_n, 1.5 * clean.force_rms_n) << p;
    }
    const BusFaultRun alone = run_with_bus_fault(can::FaultAction::corrupt, p, false, nullptr);
    if (alone.stop_s >= 0) {
      EXPECT_LT(alone.moved_after_stop_rad, 0.01) << p;
    }
  }
}

// Fault campaign: the host stalls (ltpd descheduled) for 5, 20 and 100 ms at 1 s, active lead-
// through with the hand guiding, host at 1 kHz, the boards' 20 ms watchdog. What the arm does:
// a stall shorter than the watchdog is ridden through; a longer one stops every joint on its
// own watchdog (safe stop: damped, gravity held), and the host, back, finds them stopped.
TEST(FaultCampaign, HostStallsOf5_20And100ms) {
  for (const double stall_s : {0.005, 0.020, 0.100}) {
    for (const bool hand : {true, false}) {
      YumiSetup s;
      if (!hand) s.plant.hand.reset();
      SimulationSettings settings;
      settings.host_stalls.push_back({1.0, stall_s});
      Simulation sim = make(s, settings);
      ASSERT_TRUE(sim.coordinator().request_mode(coordinator::HostMode::active));
      sim.run_until(0.99);
      const Eigen::VectorXd before = sim.arm().plant().position();
      double worst_speed = 0, moved = 0;
      for (int k = 1; k <= 100; ++k) {  // 0.99 .. 1.49 s
        sim.run_until(0.99 + 0.005 * k);
        worst_speed = std::max(worst_speed, sim.arm().plant().velocity().cwiseAbs().maxCoeff());
        moved = std::max(moved, (sim.arm().plant().position() - before).cwiseAbs().maxCoeff());
      }
      bool joint_stopped = false;
      for (std::size_t j = 0; j < 7; ++j)
        joint_stopped =
            joint_stopped || sim.arm().node(j).module().state().mode == joint::Mode::kSafeStop;
      const auto& st = sim.coordinator().status();
      std::cout << "FAULT host stall " << stall_s * 1e3 << " ms"
                << (hand ? ", hand guiding" : ", no hand") << ": arm stopped "
                << (st.safe_stop ? "yes" : "no") << " (boards "
                << (joint_stopped ? "in safe stop" : "running") << "), worst joint moved " << moved
                << " rad in 0.5 s, fastest joint " << worst_speed << " rad/s\n";
      if (stall_s < 0.02) {
        EXPECT_FALSE(st.safe_stop) << stall_s;  // shorter than the watchdog: ridden through
      }
      if (stall_s > 0.05) {
        EXPECT_TRUE(st.safe_stop)
            << stall_s;  // the boards stopped on their watchdog; the host says so
        EXPECT_TRUE(joint_stopped) << stall_s;
        if (!hand) {
          EXPECT_LT(moved, 0.01) << stall_s;  // and the arm stays
        }
      }
    }
  }
}

// Fault campaign: the host dies in the middle of a replay (its cycle stops for good, as when
// ltpd is killed). The boards stop on their watchdog, hold the gravity term they stopped with,
// and the arm stays near where the replay left it: it neither runs on nor falls.
TEST(FaultCampaign, TheHostDiesInTheMiddleOfAReplay) {
  YumiSetup s;
  s.plant.hand.reset();
  SimulationSettings settings;
  settings.host_stalls.push_back({1.5, 100.0});  // from 1.5 s on, no host cycle at all
  Simulation sim = make(s, settings);
  ASSERT_TRUE(
      sim.coordinator().request_mode(coordinator::HostMode::hold));  // not off: the arm would fall
  sim.run_until(0.2);
  // Joints 2 and 4 (the shoulder and the elbow, which carry gravity) move 0.3 rad in 2 s.
  std::vector<teach::Waypoint> waypoints(2);
  teach::JointArray start{};
  for (int i = 0; i < 7; ++i) {
    const auto u = static_cast<std::size_t>(i);
    start[u] = sim.arm().plant().position()[i];
    waypoints[0].q_rad[u] = start[u];
    waypoints[1].q_rad[u] = start[u] + (i == 1 || i == 3 ? 0.3 : 0.0);
  }
  waypoints[1].time_s = 2.0;
  teach::JointLimits limits;
  limits.joint_count = 7;
  for (std::size_t i = 0; i < 7; ++i) {
    limits.velocity_rad_s[i] = 1.0;
    limits.acceleration_rad_s2[i] = 5.0;
  }
  sim.coordinator().set_replay_plan(teach::plan_replay(start, waypoints, limits, {}));
  ASSERT_TRUE(sim.coordinator().request_mode(coordinator::HostMode::replay));
  sim.run_until(1.5);
  const Eigen::VectorXd at_death = sim.arm().plant().position();
  const double speed_at_death = sim.arm().plant().velocity().cwiseAbs().maxCoeff();
  ASSERT_GT(speed_at_death, 0.1) << "the replay was moving the arm when the host died";
  double moved = 0, stopped_s = -1;
  for (int k = 1; k <= 400; ++k) {  // 2 s
    sim.run_until(1.5 + 0.005 * k);
    moved = std::max(moved, (sim.arm().plant().position() - at_death).cwiseAbs().maxCoeff());
    bool all_stopped = true;
    for (std::size_t j = 0; j < 7; ++j)
      all_stopped =
          all_stopped && sim.arm().node(j).module().state().mode == joint::Mode::kSafeStop;
    if (all_stopped && stopped_s < 0)
      stopped_s = 0.005 * k;  // (time_s() is the host's last cycle: it stopped at 1.5 s)
  }
  const double still_speed = sim.arm().plant().velocity().cwiseAbs().maxCoeff();
  std::cout << "FAULT host dies mid-replay (arm at " << speed_at_death
            << " rad/s): every board in safe stop "
            << (stopped_s < 0 ? std::string("never")
                              : "after " + std::to_string(stopped_s * 1e3) + " ms")
            << ", worst joint moved " << moved << " rad in the 2 s after, fastest joint at the end "
            << still_speed << " rad/s\n";
  EXPECT_GE(stopped_s, 0.0);
  EXPECT_LT(stopped_s, 0.05);  // the boards' 20 ms watchdog (run_until's 5 ms steps)
  EXPECT_LT(moved, 0.02);  // coasts on the PD's last reference, then safe stop's damping holds it
  EXPECT_LT(still_speed, 0.005);
}

// Fault campaign: a board's sensors fail at 1 s in active lead-through without a hand: joint 2's
// encoder jumps by 0.05 rad for good, or its current sensor sticks. What the arm does, how far
// the worst joint moves in the 1 s after, and who says so.
TEST(FaultCampaign, AnEncoderJumpAndAStuckCurrentSensor) {
  struct Case {
    const char* name;
    SimulatedArmSettings::SensorFault fault;
  };
  const double counts_per_rad = 1638400.0 / (2.0 * 3.14159265358979);
  const std::vector<Case> cases{
      {"encoder jump 0.05 rad", {1, 1.0, static_cast<int64_t>(0.05 * counts_per_rad), false}},
      {"current sensor stuck", {1, 1.0, 0, true}}};
  for (const Case& c : cases) {
    YumiSetup s;
    s.plant.hand.reset();
    SimulationSettings settings;
    settings.arm.sensor_faults.push_back(c.fault);
    Simulation sim = make(s, settings);
    ASSERT_TRUE(sim.coordinator().request_mode(coordinator::HostMode::active));
    sim.run_until(1.0);
    const Eigen::VectorXd before = sim.arm().plant().position();
    double moved = 0, stop_s = -1;
    Eigen::Index worst_joint = 0;
    for (int k = 1; k <= 200; ++k) {
      sim.run_until(1.0 + 0.005 * k);
      Eigen::Index j = 0;
      const double m = (sim.arm().plant().position() - before).cwiseAbs().maxCoeff(&j);
      if (m > moved) {
        moved = m;
        worst_joint = j;
      }
      if (stop_s < 0 && sim.coordinator().status().safe_stop) stop_s = sim.time_s();
    }
    const auto& st = sim.coordinator().status();
    std::cout << "FAULT " << c.name << " (joint 2): arm stopped "
              << (stop_s < 0 ? std::string("no") : "at " + std::to_string(stop_s) + " s")
              << ", implausible states " << st.implausible_states_total << " (first "
              << (st.first_implausible_joint >= 0 ? st.first_implausible_reason : "none")
              << "), board fault flags " << sim.arm().node(1).module().state().fault_flags
              << ", worst joint (" << worst_joint + 1 << ") moved " << moved << " rad in 1 s\n";
    if (c.fault.encoder_jump_counts != 0) {
      // The jump is no motion of the arm: rejected, the arm stopped, and it stays where it was.
      EXPECT_GE(stop_s, 0.0) << c.name;
      EXPECT_LT(moved, 0.01) << c.name;
    } else {
      // The frozen reading while the command moves is a current-sensor fault on joint 2's
      // board: safe stop there, then the whole arm (before the check the arm drifted 0.25 rad
      // in this second: the observer took the frozen current for the motor's torque).
      EXPECT_NE(sim.arm().node(1).module().state().fault_flags & joint::fault::kCurrentSensor, 0u)
          << c.name;
      EXPECT_GE(stop_s, 0.0) << c.name;
      EXPECT_LT(stop_s, 1.2)
          << c.name;  // measured 1.105 s: the command must move by limit / 32 first
      EXPECT_LT(moved, 0.01) << c.name;
    }
  }
}

}  // namespace ltp::sim
