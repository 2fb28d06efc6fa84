// ltpd's start-up against the simulated arm in one process: what ltpd runs (CoordinatorArm,
// with the boards' parameter download) and the plant with the real firmware on every joint
// (sim/loop SimulatedArm), frames passed between them each host cycle. The arm has no brakes:
// its boards boot in mode off, at zero current, and only the host can make them hold it. These
// are the VM test's first seconds (tests/vm/daemon_vcan.sh), without the VM's timing.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "ltp/daemon/coordinator_arm.hpp"
#include "ltp/host/model_loader.hpp"
#include "ltp/sim/loop/simulated_arm.hpp"
#include "ltp/sim/plant/plant_config.hpp"
#include "ltp/source_tree.hpp"

namespace {

constexpr double kCycleS = 0.01;  // the VM test's 100 Hz host cycle

struct StartUp {
  StartUp()
      : robot(ltp::host::load_robot(std::string(ltp::source_tree::models_dir()) +
                                    "/yumi_arm/yumi_arm.yaml")) {
    ltp::coordinator::CoordinatorSettings cs;
    cs.cycle_s = kCycleS;
    cs.missing_after_cycles = 25;
    host = std::make_unique<ltp::daemon::CoordinatorArm>(robot, cs, /*configure_boards=*/true);
    plant = ltp::sim::load_plant_config(std::string(ltp::source_tree::root()) +
                                        "/tests/vm/daemon_plant.yaml");
    hand = plant.hand;   // the VM test's: 6 N sideways on the flange for about 1 s
    plant.hand.reset();  // nobody touches the arm, unless a test says so
    q0 = Eigen::VectorXd::Zero(robot.model.coordinates());
    const double posture[] = {0.0, -0.6, 0.0, 0.5,
                              0.0, 0.6,  0.0};  // the VM test's; gravity on the shoulder
    for (int j = 0; j < 7; ++j) q0[robot.model.base_coordinates + j] = posture[j];
  }
  // The boards are powered now: the arm (plant and firmware) starts at q0.
  void power_boards() {
    ltp::sim::SimulatedArmSettings s;
    s.board = robot.model.board;
    if (board_pd_bandwidth_rad_s > 0) s.board.pd_bandwidth_rad_s = board_pd_bandwidth_rad_s;
    arm = std::make_unique<ltp::sim::SimulatedArm>(robot.model, plant, q0, s);
    arm_start_ns = static_cast<uint64_t>(std::llround(t_s * 1e9));
  }
  // One host cycle at t_s; the arm (when powered) runs up to the next one. The states of
  // joint `unheard` (model index; -1: none) do not reach the host (a board that is late).
  void cycle(int unheard = -1) {
    std::vector<ltp::protocol::CanFrame> out(64);
    const std::size_t n = host->cycle(t_s, out);
    if (arm) {
      for (std::size_t k = 0; k < n; ++k) arm->deliver(out[k]);
      const uint64_t next_ns =
          static_cast<uint64_t>(std::llround((t_s + kCycleS) * 1e9)) - arm_start_ns;
      arm->advance_to(next_ns);
      ltp::sim::TimedFrame f;
      while (arm->next_transmit(f)) {
        if (f.joint != unheard) host->receive(f.frame);
      }
    }
    t_s += kCycleS;
  }
  double largest_fall_rad() const {
    double m = 0;
    for (int j = 0; j < 7; ++j) {
      const int c = robot.model.base_coordinates + j;
      m = std::max(m, std::abs(arm->plant().position()[c] - q0[c]));
    }
    return m;
  }

  ltp::host::LoadedRobot robot;
  std::unique_ptr<ltp::daemon::CoordinatorArm> host;
  ltp::sim::PlantParameters plant;
  std::optional<ltp::sim::OperatorHandParameters> hand;
  Eigen::VectorXd q0;
  std::unique_ptr<ltp::sim::SimulatedArm> arm;
  uint64_t arm_start_ns = 0;
  double board_pd_bandwidth_rad_s = 0;  // > 0: the boards' blocks differ from the config's design
  double t_s = 0;
};

// The host comes up first and waits in safe stop; the boards are powered 0.5 s later, with
// blocks from an older download (their position loop at 80 rad/s, as in the VM test), so the
// host writes and verifies every one. Powered, the arm falls until the host's first gravity
// term arrives (the host cycle after the boards' first states carries safe stop and the terms:
// 6.9 mrad at the shoulder at 100 Hz, 20 mrad when safe stop came a cycle after the terms); from
// then on it stays where it is through the download and the user's rearm to hold (19 Dec: the
// host sent references computed with the unheard joints at 0 before the first state, the
// boards kept that gravity term in safe stop, and the shoulder fell from -0.6 to -3.6 rad).
TEST(DaemonStartUp, BoardsPoweredAfterTheHostHoldTheUnbrakedArmThroughTheDownload) {
  StartUp s;
  for (int k = 0; k < 50; ++k) s.cycle();  // 0.5 s, nothing on the bus
  ASSERT_TRUE(s.host->view().safe_stop);
  s.board_pd_bandwidth_rad_s = 80.0;
  s.power_boards();
  for (int k = 0; k < 10; ++k) s.cycle();
  const double before_gravity_rad = s.largest_fall_rad();
  EXPECT_LT(before_gravity_rad, 0.01);
  const Eigen::VectorXd q_held = s.arm->plant().position();
  int cycles = 0;
  while (s.host->request_rearm() != "" && cycles < 1000) {  // refused until every block is verified
    s.cycle();
    ++cycles;
  }
  ASSERT_LT(cycles, 1000) << "the boards' blocks were never verified";
  ASSERT_GT(cycles, 10) << "nothing was written: the test would not cover the download";
  EXPECT_LT((s.arm->plant().position() - q_held).cwiseAbs().maxCoeff(), 1e-3)
      << "through the download (" << cycles * kCycleS << " s)";
  for (int k = 0; k < 200; ++k) s.cycle();  // 2 s in hold
  EXPECT_EQ(s.host->view().mode, ltp::daemon::HostMode::hold);
  EXPECT_FALSE(s.host->view().safe_stop);
  EXPECT_LT((s.arm->plant().position() - q_held).cwiseAbs().maxCoeff(), 2e-3) << "in hold";
  std::printf("fall before the first gravity term %.4f rad; download %.2f s\n", before_gravity_rad,
              cycles * kCycleS);
}

// A board whose states the host has not heard yet (its supply came up late): no board gets a
// reference, since no gravity term can be computed without that joint's position (the old code
// took it as 0). Meanwhile the others are in safe stop, damped, without a gravity term; an
// unbraked arm sinks then, and this test does not pretend otherwise (it checks the terms, not
// the posture). Once the board answers, every board gets the gravity term at the posture.
TEST(DaemonStartUp, NoBoardGetsAGravityTermUntilEveryJointHasAnswered) {
  StartUp s;
  for (int k = 0; k < 50; ++k) s.cycle();  // the host first: safe stop, joints never heard
  ASSERT_TRUE(s.host->view().safe_stop);
  s.power_boards();
  const int late = 2;  // joint 3
  for (int k = 0; k < 10; ++k) s.cycle(late);
  for (std::size_t j = 0; j < 7; ++j) {
    EXPECT_EQ(s.arm->node(j).module().terms().gravity_nm.to_double(), 0.0) << "joint " << j + 1;
    EXPECT_EQ(s.arm->node(j).module().state().mode, ltp::joint::Mode::kSafeStop)
        << "joint " << j + 1;
  }
  s.cycle();  // joint 3's state reaches the host
  s.cycle();  // the host's first references, from the states it heard: the boards take them
  // The shoulder's term is the one at the posture the host heard, held since (safe stop).
  ltp::host::Data data(s.robot.model);
  const Eigen::VectorXd q = s.host->coordinator().measured_position_rad();
  ltp::host::cycle_terms(s.robot.model, data, q, Eigen::VectorXd::Zero(7));
  const double expected_nm = data.cycle[1].gravity_torque_nm;
  EXPECT_GT(std::abs(expected_nm), 1.0);
  const double step_nm = std::ldexp(1.0, s.host->coordinator().wire_scales(1).torque_lsb_exponent);
  EXPECT_NEAR(s.arm->node(1).module().terms().gravity_nm.to_double(), expected_nm, step_nm);
}

// A person pushes the stopped arm (safe stop, not re-armed) with 6 N for about a second and
// lets go. The arm moves, so the gravity term of the moment it stopped no longer fits: the
// boards take the host's term for the posture they are at (it agrees with their own position)
// and the arm stays where it was left. With the term of the moment it stopped (the rule until
// 19 Dec) it fell to its limits after such a push in the VM.
TEST(DaemonStartUp, AnArmPushedInSafeStopStaysWhereItIsLeft) {
  StartUp s;
  for (int k = 0; k < 50; ++k) s.cycle();
  s.plant.hand = s.hand;
  for (auto& w : s.plant.hand->waypoints) w.time_s += 1.0;  // from 1 s after power-up
  s.power_boards();
  for (int k = 0; k < 300; ++k) s.cycle();  // push 1.0 to 2.2 s, then 0.8 s at rest
  ASSERT_TRUE(s.host->view().safe_stop);
  const double pushed_rad = s.largest_fall_rad();
  EXPECT_GT(pushed_rad, 0.05) << "the push moved nothing: the test would show nothing";
  const Eigen::VectorXd q_left = s.arm->plant().position();
  for (int k = 0; k < 300; ++k) s.cycle();  // 3 s more, nobody touching it
  const double drift_rad = (s.arm->plant().position() - q_left).cwiseAbs().maxCoeff();
  std::printf("pushed %.3f rad; drift in the 3 s after %.4f rad\n", pushed_rad, drift_rad);
  EXPECT_LT(drift_rad, 0.01);
}

}  // namespace
