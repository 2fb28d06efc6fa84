// What ltpd does before it lets the arm move: every joint board runs the parameter block the
// robot config designs for it (host/board_parameters.hpp), proven over CAN with the chunked,
// CRC-checked transfer (coordinator/parameter_download.hpp).
//
//   - The blocks are a function of the robot config alone: the PD is sized (kp = M_ii w^2) at
//     the config's sizing posture (board.sizing_posture_rad; default every joint at 0 clamped
//     into its limits), not where the arm happens to stand, so that a board that
//     already runs its block (from flash, an earlier ltpd) is verified without a write, and
//     `ltp params` compares like with like.
//   - A board is checked (read its block's length and CRC; write ours only if they differ, then
//     read back) when it is first seen, whenever the arm enters safe stop (a board that went
//     missing may have rebooted into defaults) and on `ltp params push`. Boards accept a block
//     only in off or safe stop, so a check waits for that.
//   - ready() is what arming waits for: every joint verified. A board whose block differs after
//     the write (it changes or refuses a field) is failed, with the joint and the first
//     differing field named, and the arm is not armed until a push succeeds.
//
// Runs in the daemon's cycle: no request is sent while another to the same joint is
// outstanding; an unanswered request is repeated after answer_timeout_cycles (the download
// gives up after its retries). Allocates only when a check starts (not in a cycle that moves
// the arm: checks run in off or safe stop).
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "ltp/coordinator/coordinator.hpp"
#include "ltp/coordinator/parameter_download.hpp"
#include "ltp/host/model.hpp"

namespace ltp::daemon {

enum class BoardState : uint8_t {
  unchecked,  // not checked since it was seen, or since the last safe stop
  checking,   // a download (check, write, verify) is under way
  verified,   // it runs the block designed for it
  failed,     // the download failed: error() says why
};
const char* to_string(BoardState state);

struct BoardStatus {
  BoardState state = BoardState::unchecked;
  uint32_t block_crc = 0;            // of the designed block (0 until the blocks are sized)
  uint32_t checks = 0;               // downloads finished (verified or failed)
  uint32_t writes = 0;               // of them, the ones that had to write the block
  std::string error;                 // the last failure, naming the joint and the field
  std::vector<uint8_t> board_block;  // what the board runs, read back when it differed (else empty)
};

class BoardConfiguration {
 public:
  // Throws host::BoardParameterError (naming the joint and the field) when the robot config
  // cannot give a board its block (missing drive hardware, a block the firmware rejects), so
  // that ltpd refuses to start rather than never arm.
  BoardConfiguration(const host::Model& model,
                     const std::array<uint8_t, coordinator::kMaxJoints>& can_node_of_joint,
                     protocol::Profile profile, int answer_timeout_cycles);

  // A parameter response from the bus (Coordinator::receive said so).
  void on_response(const protocol::ParameterResponse& response);

  // After the coordinator's cycle: starts the checks that are due, handles timeouts and writes
  // the requests due into out (at most one per joint). Returns how many. log receives one line
  // per finished check.
  std::size_t cycle(const coordinator::CoordinatorStatus& status, std::span<protocol::CanFrame> out,
                    const std::function<void(const std::string&)>& log);

  // Every joint is verified.
  bool ready() const;
  // Why not ready, naming the first joint that is not verified ("" when ready).
  std::string not_ready_reason() const;
  // Check again (write when the board differs), every joint (-1) or one (model index).
  void push(int joint = -1);

  int joint_count() const { return joint_count_; }
  const BoardStatus& status(int joint) const { return boards_[static_cast<std::size_t>(joint)]; }
  // The designed block.
  const joint::JointParameters& block(int joint) const {
    return blocks_[static_cast<std::size_t>(joint)];
  }

 private:
  void size_blocks(const host::VectorX& measured_q_rad);
  std::vector<joint::JointParameters> blocks_at(const host::VectorX& q_rad) const;

  host::Model model_;
  std::array<uint8_t, coordinator::kMaxJoints> node_of_joint_{};
  protocol::Profile profile_;
  int timeout_cycles_;
  int joint_count_;
  bool was_safe_stop_ = false;
  std::vector<joint::JointParameters> blocks_;
  std::array<BoardStatus, coordinator::kMaxJoints> boards_{};
  std::array<std::optional<coordinator::ParameterDownload>, coordinator::kMaxJoints> downloads_{};
  std::array<bool, coordinator::kMaxJoints> force_write_{};
  std::array<int, coordinator::kMaxJoints> waited_cycles_{};
};

}  // namespace ltp::daemon
