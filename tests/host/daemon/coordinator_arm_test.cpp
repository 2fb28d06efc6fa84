// The daemon over the real Coordinator (CoordinatorArm, what ltpd runs), fed with joint state
// frames encoded by the protocol's own codec, as the bus would deliver them: the newest state
// per joint reaches the view, the coordinator's frames go out every cycle, a joint that stops
// answering puts the arm into safe stop, and only the user's rearm leaves it.
#include <gtest/gtest.h>

#include <unistd.h>
#include <cmath>
#include <deque>
#include <filesystem>
#include <numbers>
#include <string>

#include "ltp/daemon/coordinator_arm.hpp"
#include "ltp/daemon/daemon.hpp"
#include "ltp/host/model_loader.hpp"
#include "ltp/protocol/messages.hpp"
#include "ltp/source_tree.hpp"
#include "memory_bus.hpp"

namespace {

using ltp::daemon::HostMode;
using ltp::protocol::CanFrame;

using ltp::daemon::testing::MemoryBus;

class CoordinatorArmTest : public ::testing::Test {
 protected:
  void SetUp() override {
    robot = ltp::host::load_robot(std::string(ltp::source_tree::models_dir()) +
                                  "/yumi_arm/yumi_arm.yaml");
    ltp::coordinator::CoordinatorSettings cs;
    cs.cycle_s = 0.004;
    cs.missing_after_cycles = 5;
    arm = std::make_unique<ltp::daemon::CoordinatorArm>(robot, cs);
    dir = std::filesystem::temp_directory_path() /
          ("ltp_coord_arm_" + std::to_string(::getpid()) + "_" +
           ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::create_directories(dir);
    ltp::daemon::DaemonSettings ds;
    ds.demo_dir = dir;
    ds.rate_hz = 250;
    daemon = std::make_unique<ltp::daemon::Daemon>(
        *arm, bus, ds, [this](const std::string& s) { logs.push_back(s); });
  }
  void TearDown() override {
    daemon.reset();
    std::filesystem::remove_all(dir);
  }
  // One cycle; every joint but `silent` (1-based, 0: none) reports q = 0.1 * joint, in the
  // mode the coordinator last commanded (as a joint that follows would).
  void cycle(int silent = 0, uint8_t stale_sequence_q_scale = 1) {
    for (int j = 1; j <= arm->joint_count(); ++j) {
      if (j == silent) continue;
      // Two states in the first cycle (a late one and the cycle's own): the newest (the
      // second) must win. Only then: a board answers each Sync once, and more states than
      // Syncs is a second transmitter, which stops the arm (coordinator.hpp).
      for (int copy = t == 0 ? 0 : 1; copy < 2; ++copy) {
        ltp::protocol::JointState s;
        s.joint = static_cast<uint8_t>(j);
        s.q_rad = ltp::fx::Q16::from_double_saturating(
            (copy == 0 ? -1.0 : 0.1 * stale_sequence_q_scale) * j);
        s.mode = joint_mode;
        s.tau_ext_nm = ltp::fx::Q16::from_double_saturating(
            tau_ext_amplitude_nm * std::sin(2.0 * std::numbers::pi * tau_ext_hz * t));
        bus.incoming.push_back(ltp::protocol::encode(ltp::protocol::Profile::fd, s));
      }
    }
    daemon->cycle(t);
    t += 0.004;
  }

  ltp::host::LoadedRobot robot;
  std::unique_ptr<ltp::daemon::CoordinatorArm> arm;
  MemoryBus bus;
  std::filesystem::path dir;
  std::unique_ptr<ltp::daemon::Daemon> daemon;
  std::vector<std::string> logs;
  ltp::protocol::JointMode joint_mode = ltp::protocol::JointMode::off;
  double tau_ext_amplitude_nm = 0.0, tau_ext_hz = 0.0;  // every joint's reported estimate
  double t = 0;
};

TEST_F(CoordinatorArmTest, NewestStatePerJointReachesTheViewAndFramesGoOut) {
  cycle();
  const auto& v = arm->view();
  ASSERT_EQ(v.joint_count, 7);
  for (int j = 0; j < 7; ++j) {
    EXPECT_TRUE(v.joints[static_cast<std::size_t>(j)].seen);
    EXPECT_NEAR(v.joints[static_cast<std::size_t>(j)].q_rad, 0.1 * (j + 1), 1e-4)
        << "joint " << j + 1;
  }
  bool sync = false, reference = false;
  for (const auto& f : bus.sent) {
    sync = sync || f.id == ltp::protocol::kIdSync;
    reference = reference || f.id == ltp::protocol::kIdReferenceFdBase;
  }
  EXPECT_TRUE(sync);
  EXPECT_TRUE(reference);
}

TEST_F(CoordinatorArmTest, AMissingJointStopsTheArmUntilTheUserRearms) {
  for (int i = 0; i < 3; ++i) cycle();
  ASSERT_NE(daemon->handle("mode passive").rfind("ok", 0), std::string::npos);
  joint_mode = ltp::protocol::JointMode::passive_lead_through;
  for (int i = 0; i < 3; ++i) cycle();
  ASSERT_FALSE(arm->view().safe_stop);
  for (int i = 0; i < 10; ++i) cycle(3);  // joint 3 is silent for 40 ms
  EXPECT_TRUE(arm->view().safe_stop);
  EXPECT_EQ(arm->view().first_missing_joint, 2);
  bool logged = false;
  for (const auto& l : logs)
    logged = logged || l.find("joint 3 (CAN node 3) stopped answering") != std::string::npos;
  EXPECT_TRUE(logged);
  EXPECT_NE(daemon->handle("rearm").find("error refused"), std::string::npos);  // still missing
  joint_mode = ltp::protocol::JointMode::safe_stop;
  for (int i = 0; i < 10; ++i) cycle();  // it answers again
  EXPECT_TRUE(arm->view().safe_stop) << "re-armed without the user";
  EXPECT_NE(daemon->handle("mode active").find("error refused"), std::string::npos);
  const std::string r = daemon->handle("rearm");
  EXPECT_EQ(r.rfind("ok", 0), 0u) << r;
  EXPECT_FALSE(arm->view().safe_stop);
  // The rearm's cycle sends the rearm and then, after the references, position hold for every
  // joint (an unbraked arm must not fall in mode off): in this order, since a joint handles the
  // frames in order and safe stop refuses every mode but rearm.
  bus.sent.clear();
  joint_mode = ltp::protocol::JointMode::safe_stop;
  cycle();
  int rearm_at = -1, hold_at = -1, last_reference_at = -1;
  for (std::size_t i = 0; i < bus.sent.size(); ++i) {
    const auto& f = bus.sent[i];
    ltp::protocol::ModeCommand m;
    if (f.id == ltp::protocol::kIdModeCommand &&
        ltp::protocol::decode(f, m) == ltp::protocol::DecodeStatus::ok) {
      if (m.kind == ltp::protocol::ModeCommandKind::rearm && rearm_at < 0)
        rearm_at = static_cast<int>(i);
      if (m.kind == ltp::protocol::ModeCommandKind::set_mode && m.joint == 0 &&
          m.mode == ltp::protocol::JointMode::position_hold && hold_at < 0) {
        hold_at = static_cast<int>(i);
      }
    }
    if (f.id == ltp::protocol::kIdReferenceFdBase) last_reference_at = static_cast<int>(i);
  }
  ASSERT_GE(rearm_at, 0) << "no rearm sent";
  ASSERT_GT(hold_at, rearm_at) << "no position hold after the rearm in the same cycle";
  EXPECT_GT(hold_at, last_reference_at)
      << "hold must follow the references (fresh host data for the joint)";
  // The next cycle the coordinator itself is in hold, at the measured positions (0.1 * joint).
  joint_mode = ltp::protocol::JointMode::position_hold;
  cycle();
  EXPECT_EQ(arm->view().mode, HostMode::hold);
  EXPECT_EQ(arm->view().requested_mode, HostMode::hold);
  for (int i = 0; i < 3; ++i) cycle();
  EXPECT_TRUE(arm->view().mode_confirmed);
  EXPECT_FALSE(arm->view().safe_stop);
}

TEST_F(CoordinatorArmTest, ARefusedRearmCommandsNoHold) {
  for (int i = 0; i < 3; ++i) cycle();
  ASSERT_EQ(daemon->handle("mode hold").rfind("ok", 0), 0u);
  for (int i = 0; i < 3; ++i) cycle();
  EXPECT_NE(daemon->handle("rearm").find("error refused"), std::string::npos);  // not in safe stop
  bus.sent.clear();
  cycle();
  for (const auto& f : bus.sent) {
    ltp::protocol::ModeCommand m;
    if (f.id == ltp::protocol::kIdModeCommand &&
        ltp::protocol::decode(f, m) == ltp::protocol::DecodeStatus::ok) {
      EXPECT_NE(m.kind, ltp::protocol::ModeCommandKind::rearm);
    }
  }
}

TEST_F(CoordinatorArmTest, AdmittanceParametersByName) {
  const std::string shown = daemon->handle("admittance");
  EXPECT_NE(shown.find("inertia_scale 1\n"), std::string::npos) << shown;
  EXPECT_NE(shown.find("damping_nms_per_rad.7 "), std::string::npos);
  // alpha below 0.5 is the admittance's own refusal; nothing changes.
  const std::string low = daemon->handle("admittance inertia_scale 0.3");
  EXPECT_NE(low.find("error refused"), std::string::npos) << low;
  EXPECT_NE(daemon->handle("admittance damping_nms_per_rad.9 1").find("no joint 9"),
            std::string::npos);
  EXPECT_NE(daemon->handle("admittance stiffness 1").find("unknown admittance parameter"),
            std::string::npos);
  EXPECT_NE(daemon->handle("admittance").find("inertia_scale 1\n"), std::string::npos);
  ASSERT_EQ(daemon->handle("admittance inertia_scale 2 damping_nms_per_rad.2 4").rfind("ok", 0),
            0u);
  const std::string after = daemon->handle("admittance");
  EXPECT_NE(after.find("inertia_scale 2\n"), std::string::npos) << after;
  EXPECT_NE(after.find("damping_nms_per_rad.2 4\n"), std::string::npos) << after;
  // The deadband: none by default, all joints at once or one, never negative.
  EXPECT_NE(after.find("torque_deadband_nm.1 0\n"), std::string::npos) << after;
  ASSERT_EQ(
      daemon->handle("admittance torque_deadband_nm 0.5 torque_deadband_nm.7 0.1").rfind("ok", 0),
      0u);
  const std::string banded = daemon->handle("admittance");
  EXPECT_NE(banded.find("torque_deadband_nm.1 0.5\n"), std::string::npos) << banded;
  EXPECT_NE(banded.find("torque_deadband_nm.7 0.1\n"), std::string::npos) << banded;
  const std::string negative = daemon->handle("admittance torque_deadband_nm.3 -1");
  EXPECT_NE(negative.find("torque_deadband_nm: entry 2"), std::string::npos) << negative;
  EXPECT_NE(daemon->handle("admittance").find("torque_deadband_nm.3 0.5\n"), std::string::npos);
  // The grip damping (host/grip_damping.hpp): on by default, settable, 1 turns it off, below 1
  // is refused and changes nothing.
  EXPECT_NE(banded.find("grip_damping_max_factor 3\n"), std::string::npos) << banded;
  const std::string below = daemon->handle("admittance grip_damping_max_factor 0.5");
  EXPECT_NE(below.find("GripDampingSettings.max_factor"), std::string::npos) << below;
  EXPECT_NE(daemon->handle("admittance").find("grip_damping_max_factor 3\n"), std::string::npos);
  ASSERT_EQ(daemon->handle("admittance grip_damping_max_factor 1").rfind("ok", 0), 0u);
  EXPECT_NE(daemon->handle("admittance").find("grip_damping_max_factor 1\n"), std::string::npos);
}

// The grip damping reaches the user: in active lead-through `ltp status` shows the factor on
// Dtilde, 1 while the estimates are quiet and raised while every joint's estimate rings at 4 Hz.
TEST_F(CoordinatorArmTest, TheStatusSaysWhenTheGripDampingIsRaised) {
  for (int i = 0; i < 3; ++i) cycle();
  ASSERT_EQ(daemon->handle("mode active").rfind("ok", 0), 0u);
  joint_mode = ltp::protocol::JointMode::active_lead_through;
  for (int i = 0; i < 50; ++i) cycle();
  ASSERT_FALSE(arm->view().safe_stop);
  const std::string quiet = daemon->handle("status");
  EXPECT_NE(quiet.find("grip_damping factor 1.00 "), std::string::npos) << quiet;
  tau_ext_amplitude_nm = 0.5;
  tau_ext_hz = 4.0;
  for (int i = 0; i < 750; ++i) cycle();  // 3 s at 250 Hz
  ASSERT_FALSE(arm->view().safe_stop);
  EXPECT_GT(arm->view().grip_damping_factor, 2.5);
  const std::string ringing = daemon->handle("status");
  EXPECT_EQ(ringing.find("grip_damping factor 1.00 "), std::string::npos) << ringing;
  EXPECT_NE(ringing.find("grip_damping factor "), std::string::npos) << ringing;
}

TEST_F(CoordinatorArmTest, ReplayLimitsComeFromTheModel) {
  const auto l = arm->limits();
  ASSERT_EQ(l.joint_count, 7);
  for (int j = 0; j < 7; ++j) {
    EXPECT_GT(l.velocity_rad_s[static_cast<std::size_t>(j)], 0.0);
    EXPECT_TRUE(std::isfinite(l.velocity_rad_s[static_cast<std::size_t>(j)]));
    EXPECT_GT(l.acceleration_rad_s2[static_cast<std::size_t>(j)], 0.0);
  }
}

}  // namespace

namespace {

int safe_stop_commands(const std::vector<CanFrame>& sent) {
  int n = 0;
  for (const auto& f : sent) {
    ltp::protocol::ModeCommand m;
    if (f.id == ltp::protocol::kIdModeCommand &&
        ltp::protocol::decode(f, m) == ltp::protocol::DecodeStatus::ok &&
        m.kind == ltp::protocol::ModeCommandKind::set_mode &&
        m.mode == ltp::protocol::JointMode::safe_stop) {
      ++n;
    }
  }
  return n;
}

}  // namespace

// A board that boots (mode off, zero current) while the arm is in safe stop is told safe stop
// again, so an unbraked arm does not fall until the user's rearm; joints already in safe stop
// are not told again.
TEST_F(CoordinatorArmTest, AJointAnsweringInOffDuringSafeStopIsToldSafeStopAgain) {
  for (int i = 0; i < 3; ++i) cycle();
  for (int i = 0; i < 10; ++i) cycle(3);  // joint 3 silent: safe stop
  ASSERT_TRUE(arm->view().safe_stop);
  joint_mode = ltp::protocol::JointMode::safe_stop;
  for (int i = 0; i < 20; ++i) cycle();  // every joint confirms safe stop: the repeats end
  bus.sent.clear();
  for (int i = 0; i < 10; ++i) cycle();
  EXPECT_EQ(safe_stop_commands(bus.sent), 0) << "re-sent to joints already in safe stop";
  joint_mode = ltp::protocol::JointMode::off;  // as after a board reset
  bus.sent.clear();
  for (int i = 0; i < 3; ++i) cycle();
  EXPECT_GE(safe_stop_commands(bus.sent), 1);
  EXPECT_TRUE(arm->view().safe_stop);
  EXPECT_EQ(arm->view().first_missing_joint, 2) << "the reason of the stop is kept";
}
