// The host's parameter download against the real joint side (node::JointNode and its
// ParameterServer, the same code the boards run): a block is written, loaded and verified by
// read-back; a board that runs something else is named with the field; an active joint, a
// lost answer and a silent joint each end as stated.
#include "ltp/coordinator/parameter_download.hpp"

#include <cstring>
#include <functional>

#include <gtest/gtest.h>

#include "ltp/node/joint_node.hpp"

namespace ltp::coordinator {
namespace {

using joint::JointParameters;

// A block unlike the defaults in several fields (as the host would build it).
JointParameters designed_block() {
  JointParameters p;
  p.friction_dynamics = joint::FrictionDynamics::kPresliding;
  p.presliding_stiffness_nm_rad = joint::Q8::from_real(1.0e4);
  p.kalman_k1_low_speed_per_s = joint::Q12::from_real(92.88);
  p.kalman_k2_low_speed_per_s2 = joint::Q12::from_real(2384.2);
  p.kalman_switch_velocity_rad_s = joint::Q20::from_real(0.02);
  p.kp_nm_rad = fx::Q16::from_real(12.5);
  return p;
}

std::vector<uint8_t> bytes_of(const JointParameters& p) {
  std::vector<uint8_t> b(joint::kParameterBlockBytes);
  joint::serialize(p, b.data(), b.size());
  return b;
}

// Runs the download against the node until it finishes. drop(n): whether to lose the n-th
// answer; before_answer(request): a hook run on the node before it answers (a faulty board).
struct Exchange {
  int answers = 0;
  int timeouts = 0;
  int requests = 0;
};
Exchange run(ParameterDownload& download, node::JointNode& board,
             const std::function<bool(int)>& drop = {},
             const std::function<void(const protocol::ParameterRequest&)>& before_answer = {}) {
  Exchange x;
  uint32_t tick = 0;
  for (int step = 0; step < 2000 && !download.finished(); ++step) {
    const std::optional<protocol::CanFrame> request = download.next_request();
    if (!request) break;
    ++x.requests;
    protocol::ParameterRequest decoded;
    EXPECT_EQ(protocol::decode(*request, decoded), protocol::DecodeStatus::ok);
    if (before_answer) before_answer(decoded);
    board.receive(*request, tick++);
    protocol::CanFrame answer;
    bool answered = false;
    while (board.next_transmit(answer)) {
      protocol::ParameterResponse response;
      if (protocol::decode(answer, response) != protocol::DecodeStatus::ok) continue;
      if (drop && drop(x.answers++)) continue;
      download.on_response(response);
      answered = true;
    }
    if (!answered) {
      ++x.timeouts;
      download.on_timeout();
    }
  }
  return x;
}

TEST(ParameterDownload, WritesTheBlockAndVerifiesItByReadBack) {
  node::JointNode board(3, protocol::Profile::fd);
  const JointParameters block = designed_block();
  ParameterDownload download(3, block, protocol::Profile::fd);
  const Exchange x = run(download, board);
  ASSERT_EQ(download.state(), ParameterDownload::State::verified) << download.error();
  EXPECT_EQ(bytes_of(board.module().parameters()), bytes_of(block));
  // begin, 37 chunks of 184 bytes, commit, read_begin: one request each, no read-back needed.
  static_assert(joint::kParameterBlockBytes == 184);
  EXPECT_EQ(x.requests, 1 + 37 + 1 + 1);
  EXPECT_EQ(x.timeouts, 0);
}

TEST(ParameterDownload, ABoardRunningADifferentBlockIsNamedWithTheField) {
  node::JointNode board(2, protocol::Profile::fd);
  const JointParameters block = designed_block();
  ParameterDownload download(2, block, protocol::Profile::fd);
  // A faulty board: after the commit it runs the block with one field flipped.
  run(download, board, {}, [&](const protocol::ParameterRequest& r) {
    if (r.op != protocol::ParameterOp::read_begin) return;
    JointParameters flipped = block;
    flipped.stiction_excess_nm = fx::Q16::from_real(0.25);
    ASSERT_EQ(board.module().load_parameters(flipped), joint::ParameterError::kOk);
  });
  ASSERT_EQ(download.state(), ParameterDownload::State::failed);
  EXPECT_NE(download.error().find("joint 2"), std::string::npos) << download.error();
  EXPECT_NE(download.error().find("first differing field: stiction_excess_nm"), std::string::npos)
      << download.error();
}

TEST(ParameterDownload, AnActiveJointRefusesAndSaysWhy) {
  node::JointNode board(1, protocol::Profile::fd);
  joint::HostCommand c;
  c.inertia_kgm2 = fx::Q<26>::from_real(0.01);
  ASSERT_EQ(board.module().accept_host_command(c, 0), joint::CommandError::kOk);
  board.tick({0, fx::Q16::zero(), 0});
  ASSERT_EQ(board.module().request_mode(joint::Mode::kPositionHold), joint::ModeError::kOk);
  ParameterDownload download(1, designed_block(), protocol::Profile::fd);
  run(download, board);
  ASSERT_EQ(download.state(), ParameterDownload::State::failed);
  EXPECT_NE(download.error().find("joint 1: the board refuses a new block while it is active"),
            std::string::npos)
      << download.error();
  EXPECT_NE(bytes_of(board.module().parameters()), bytes_of(designed_block()));
}

TEST(ParameterDownload, ALostAnswerIsRetriedAndTheWriteRestartsFromBegin) {
  node::JointNode board(4, protocol::Profile::classic);
  ParameterDownload download(4, designed_block(), protocol::Profile::classic);
  const Exchange x = run(download, board, [](int n) { return n == 10 || n == 37; });
  ASSERT_EQ(download.state(), ParameterDownload::State::verified) << download.error();
  EXPECT_EQ(x.timeouts, 2);
  EXPECT_EQ(bytes_of(board.module().parameters()), bytes_of(designed_block()));
}

TEST(ParameterDownload, ASilentJointFailsAfterTheRetries) {
  node::JointNode board(5, protocol::Profile::fd);
  ParameterDownload download(5, designed_block(), protocol::Profile::fd);
  const Exchange x = run(download, board, [](int) { return true; });
  ASSERT_EQ(download.state(), ParameterDownload::State::failed);
  EXPECT_EQ(x.timeouts, ParameterDownload::kMaxRetries + 1);
  EXPECT_NE(download.error().find("joint 5: no answer"), std::string::npos) << download.error();
}

TEST(ParameterDownload, StaleAndForeignAnswersChangeNothing) {
  ParameterDownload download(6, designed_block(), protocol::Profile::fd);
  ASSERT_TRUE(download.next_request().has_value());
  protocol::ParameterResponse foreign;
  foreign.joint = 7;
  foreign.op = protocol::ParameterOp::write_begin;
  download.on_response(foreign);
  protocol::ParameterResponse wrong_op;
  wrong_op.joint = 6;
  wrong_op.op = protocol::ParameterOp::read_chunk;
  download.on_response(wrong_op);
  EXPECT_EQ(download.state(), ParameterDownload::State::writing);
  EXPECT_FALSE(download.next_request().has_value());  // still waiting for the begin's answer
}

TEST(ParameterDownload, AnInvalidHostBlockIsRefusedBeforeAnythingIsSent) {
  JointParameters bad = designed_block();
  bad.tick_rate_hz = 50;
  ParameterDownload download(1, bad, protocol::Profile::fd);
  EXPECT_EQ(download.state(), ParameterDownload::State::failed);
  EXPECT_NE(download.error().find("tick_rate_hz"), std::string::npos) << download.error();
  EXPECT_FALSE(download.next_request().has_value());
}

TEST(ParameterDownload, FirstDifferingFieldNamesFieldsInOrder) {
  const std::vector<uint8_t> a = bytes_of(JointParameters{});
  JointParameters changed;
  changed.kd_nms_rad = fx::Q16::from_real(3.0);
  changed.watchdog_timeout_us = 5000;
  const std::vector<uint8_t> b = bytes_of(changed);
  EXPECT_EQ(first_differing_field(a.data(), b.data(), a.size()), "kd_nms_rad");
  EXPECT_EQ(first_differing_field(a.data(), a.data(), a.size()), "");
}

}  // namespace
}  // namespace ltp::coordinator
