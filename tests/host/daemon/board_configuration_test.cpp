// ltpd's parameter path end to end, in process: the daemon over the real Coordinator with
// board configuration on (CoordinatorArm, what ltpd runs), and seven real joint nodes
// (node::JointNode, the firmware's CAN side and joint module) on a memory bus. The boards boot
// with the firmware's defaults; the arm is not armed until every board runs the block the robot
// config designs, proven by read-back; a board that ends up with a different block is refused
// with the joint and the field named; a board that reboots while the arm holds stops the arm and
// gets its block again before the user may re-arm.
#include <gtest/gtest.h>

#include <unistd.h>
#include <cstdio>
#include <deque>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "ltp/crc/crc32.hpp"
#include "ltp/daemon/coordinator_arm.hpp"
#include "ltp/daemon/daemon.hpp"
#include "ltp/host/model_loader.hpp"
#include "ltp/node/joint_node.hpp"
#include "ltp/protocol/parameters.hpp"
#include "ltp/source_tree.hpp"
#include "memory_bus.hpp"

namespace {

using ltp::protocol::CanFrame;

using ltp::daemon::testing::MemoryBus;

std::size_t field_offset(const char* name) {
  for (std::size_t i = 0; i < ltp::joint::kParameterFieldCount; ++i) {
    if (std::string(ltp::joint::parameter_error_name(
            static_cast<ltp::joint::ParameterError>(i + 1))) == name)
      return 4 + 4 * i;
  }
  ADD_FAILURE() << "no field " << name;
  return 0;
}

class BoardConfigurationTest : public ::testing::Test {
 protected:
  static constexpr double kCycleS = 0.004;  // the YuMi config's 250 Hz host
  static constexpr int kTicksPerCycle = 4;  // boards at its 1 kHz

  void SetUp() override {
    robot = ltp::host::load_robot(std::string(ltp::source_tree::models_dir()) +
                                  "/yumi_arm/yumi_arm.yaml");
    ltp::coordinator::CoordinatorSettings cs;
    cs.cycle_s = kCycleS;
    cs.missing_after_cycles = 5;
    arm = std::make_unique<ltp::daemon::CoordinatorArm>(robot, cs, /*configure_boards=*/true);
    dir = std::filesystem::temp_directory_path() /
          ("ltp_board_config_" + std::to_string(::getpid()) + "_" +
           ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::create_directories(dir);
    ltp::daemon::DaemonSettings ds;
    ds.demo_dir = dir;
    ds.rate_hz = 1.0 / kCycleS;
    daemon = std::make_unique<ltp::daemon::Daemon>(
        *arm, bus, ds, [this](const std::string& s) { logs.push_back(s); });
    for (uint8_t j = 1; j <= 7; ++j)
      boards.push_back(std::make_unique<ltp::node::JointNode>(j, ltp::protocol::Profile::fd));
  }
  void TearDown() override {
    daemon.reset();
    std::filesystem::remove_all(dir);
  }

  // One host cycle: the daemon's frames reach every board (through `tamper`, a faulty wire,
  // when set), the boards tick at a standstill at q = 0 and their frames go back.
  void cycle() {
    bus.sent.clear();
    daemon->cycle(t);
    t += kCycleS;
    for (CanFrame f : bus.sent) {
      if (tamper) tamper(f);
      for (auto& b : boards) b->receive(f, tick);
    }
    for (int k = 0; k < kTicksPerCycle; ++k, ++tick) {
      ltp::joint::BoardInputs in;
      in.tick_count = tick;
      for (std::size_t i = 0; i < boards.size(); ++i) {
        auto& b = boards[i];
        // The measured current follows the command (a frozen reading is a stuck sensor).
        in.motor_current_a = last_command[i];
        last_command[i] = b->tick(in);
        CanFrame out;
        while (b->next_transmit(out)) bus.incoming.push_back(out);
      }
    }
  }
  // Cycles until pred() or `limit` cycles; returns whether pred() held.
  bool run_until(const std::function<bool()>& pred, int limit = 1000) {
    for (int i = 0; i < limit; ++i) {
      if (pred()) return true;
      cycle();
    }
    return pred();
  }
  bool verified() const { return arm->view().boards_verified == 7; }
  std::vector<uint8_t> running(int joint) const {
    std::vector<uint8_t> b(ltp::joint::kParameterBlockBytes);
    ltp::joint::serialize(boards[static_cast<std::size_t>(joint)]->module().parameters(), b.data(),
                          b.size());
    return b;
  }
  std::vector<uint8_t> designed(int joint) const {
    std::vector<uint8_t> b(ltp::joint::kParameterBlockBytes);
    ltp::joint::serialize(arm->boards()->block(joint), b.data(), b.size());
    return b;
  }
  bool logged(const std::string& text) const {
    for (const auto& l : logs) {
      if (l.find(text) != std::string::npos) return true;
    }
    return false;
  }

  ltp::host::LoadedRobot robot;
  std::unique_ptr<ltp::daemon::CoordinatorArm> arm;
  MemoryBus bus;
  std::filesystem::path dir;
  std::unique_ptr<ltp::daemon::Daemon> daemon;
  std::vector<std::unique_ptr<ltp::node::JointNode>> boards;
  std::vector<ltp::fx::Q16> last_command =
      std::vector<ltp::fx::Q16>(7);  // per board, the measured current next tick
  std::function<void(CanFrame&)> tamper;
  std::vector<std::string> logs;
  double t = 0;
  uint32_t tick = 0;
};

TEST_F(BoardConfigurationTest, EveryBoardRunsTheDesignedBlockBeforeTheArmIsArmed) {
  // Before any board answered: nothing to arm, and the status says the parameters are pending.
  cycle();
  EXPECT_NE(daemon->handle("status").find("parameters verified 0/7"), std::string::npos);
  // Every board answered within the start-up grace: the arm is in off, not safe stop.
  ASSERT_FALSE(arm->view().safe_stop);
  const std::string early = daemon->handle("mode active");
  EXPECT_NE(early.find("error refused"), std::string::npos) << early;
  EXPECT_NE(early.find("parameters"), std::string::npos) << early;

  ASSERT_TRUE(run_until([&] { return verified(); })) << daemon->handle("params");
  // 1 check + 1 begin + 35 chunks of 5 bytes + commit + read-back, one round trip per cycle.
  std::printf("download of 7 blocks over FD: %.3f s of host cycles at %.0f Hz\n", t, 1.0 / kCycleS);
  EXPECT_LT(t, 50 * kCycleS);
  for (int j = 0; j < 7; ++j) {
    EXPECT_EQ(running(j), designed(j)) << "joint " << j + 1 << " does not run the designed block";
    EXPECT_EQ(arm->boards()->status(j).writes, 1u) << "joint " << j + 1;
  }
  // The designed gains, not the firmware's defaults (k2 = 1000 /s^2).
  EXPECT_NE(boards[0]->module().parameters().kalman_k2_low_speed_per_s2.raw(),
            ltp::joint::JointParameters{}.kalman_k2_low_speed_per_s2.raw());
  EXPECT_TRUE(logged("joint 1 (CAN node 1): parameters verified"));
  EXPECT_NE(daemon->handle("status").find("parameters verified 7/7 failed 0"), std::string::npos);
  const std::string params = daemon->handle("params");
  EXPECT_NE(params.find("joint 7 node 7 verified"), std::string::npos) << params;

  const std::string r = daemon->handle("mode active");
  ASSERT_EQ(r.rfind("ok", 0), 0u) << r;
  EXPECT_TRUE(run_until(
      [&] {
        return arm->view().mode == ltp::daemon::HostMode::active && arm->view().mode_confirmed;
      },
      100));
}

TEST_F(BoardConfigurationTest, ABoardThatRunsADifferentBlockIsRefusedWithTheJointAndTheFieldNamed) {
  // A faulty path to joint 3: one byte of kp_nm_rad changed on the way, with a begin whose CRC
  // fits the changed block, so the board accepts and loads it. Only the read-back can tell.
  const std::size_t at = field_offset("kp_nm_rad");
  tamper = [&](CanFrame& f) {
    if (f.id != ltp::protocol::kIdParameterRequestBase + 3) return;
    ltp::protocol::ParameterRequest r;
    if (ltp::protocol::decode(f, r) != ltp::protocol::DecodeStatus::ok) return;
    std::vector<uint8_t> block = designed(2);
    block[at] ^= 0x01;
    if (r.op == ltp::protocol::ParameterOp::write_begin) {
      r.block_crc = ltp::crc::crc32(block.data(), block.size());
    } else if (r.op == ltp::protocol::ParameterOp::write_chunk) {
      const std::size_t first = std::size_t{r.chunk_index} * ltp::protocol::kParameterChunkBytes;
      for (std::size_t b = 0; b < ltp::protocol::kParameterChunkBytes && first + b < block.size();
           ++b)
        r.data[b] = block[first + b];
    } else {
      return;
    }
    f = ltp::protocol::encode(ltp::protocol::Profile::fd, r);
  };
  ASSERT_TRUE(run_until([&] {
    return arm->view().boards_failed > 0 && arm->view().boards_verified == 6;
  })) << daemon->handle("params");
  EXPECT_EQ(arm->boards()->status(2).state, ltp::daemon::BoardState::failed);
  const std::string why = daemon->handle("mode hold");
  EXPECT_NE(why.find("error refused"), std::string::npos) << why;
  EXPECT_NE(why.find("joint 3"), std::string::npos) << why;
  EXPECT_NE(why.find("kp_nm_rad"), std::string::npos) << why;
  EXPECT_EQ(arm->view().mode, ltp::daemon::HostMode::off);
  EXPECT_TRUE(logged("joint 3 (CAN node 3): parameter download failed"));
  // `params diff`: field by field, the designed value against what the board read back; only
  // joint 3's kp_nm_rad differs, by its lowest byte's bit (2^-16 Nm/rad).
  const std::string diff = daemon->handle("params diff");
  const double designed_kp = arm->boards()->block(2).kp_nm_rad.to_double();
  char expected[160];
  std::snprintf(expected, sizeof expected, "joint 3: kp_nm_rad designed %.9g board %.9g",
                designed_kp,
                ltp::fx::Q16::from_raw(arm->boards()->block(2).kp_nm_rad.raw() ^ 1).to_double());
  EXPECT_NE(diff.find(expected), std::string::npos) << diff;
  std::size_t joint_lines = 0;
  for (std::size_t p = 0; (p = diff.find("joint ", p)) != std::string::npos; ++p)
    joint_lines += p == 0 || diff[p - 1] == '\n';
  EXPECT_EQ(joint_lines, 7u) << diff;  // one line a joint: one field differs
  EXPECT_NE(diff.find("joint 1: same as designed (CRC 0x"), std::string::npos) << diff;

  // The wire repaired, a push writes it again and the arm can be armed.
  tamper = nullptr;
  EXPECT_EQ(daemon->handle("params push 3").rfind("ok", 0), 0u);
  ASSERT_TRUE(run_until([&] { return verified(); })) << daemon->handle("params");
  EXPECT_EQ(running(2), designed(2));
  EXPECT_EQ(daemon->handle("mode hold").rfind("ok", 0), 0u);
}

TEST_F(BoardConfigurationTest, ABoardThatRebootsIsGivenItsBlockAgainBeforeTheArmMayBeReArmed) {
  ASSERT_TRUE(run_until([&] { return verified(); }));
  ASSERT_EQ(daemon->handle("mode hold").rfind("ok", 0), 0u);
  ASSERT_TRUE(run_until(
      [&] { return arm->view().mode == ltp::daemon::HostMode::hold && arm->view().mode_confirmed; },
      100));

  // Joint 2's board resets (power glitch): it comes back at once, in off, with its defaults.
  boards[1] = std::make_unique<ltp::node::JointNode>(2, ltp::protocol::Profile::fd);
  ASSERT_TRUE(run_until([&] { return arm->view().safe_stop; }, 20))
      << "a board that reset did not stop the arm";
  EXPECT_EQ(arm->view().first_stopped_joint, 1);
  // Not re-armed on a board that runs its defaults.
  const std::string early = daemon->handle("rearm");
  EXPECT_NE(early.find("error refused"), std::string::npos) << early;

  ASSERT_TRUE(run_until([&] { return verified(); })) << daemon->handle("params");
  EXPECT_EQ(running(1), designed(1));
  EXPECT_EQ(arm->boards()->status(1).writes, 2u);  // written again
  EXPECT_EQ(arm->boards()->status(0).writes, 1u);  // checked, already right: not written
  EXPECT_EQ(arm->boards()->status(0).checks, 2u);
  EXPECT_EQ(daemon->handle("rearm").rfind("ok", 0), 0u);
}

}  // namespace
