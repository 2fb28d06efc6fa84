// What the daemon needs of the host's per-cycle logic. The daemon's own code (cycle, control
// requests, teach and replay) is written against this interface; coordinator_arm.hpp adapts
// the project's Coordinator (host/coordinator) to it, the only implementation ltpd uses. Tests
// of the daemon's own logic may substitute a stand-in.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "ltp/coordinator/host_mode.hpp"
#include "ltp/protocol/frame.hpp"
#include "ltp/protocol/messages.hpp"
#include "ltp/teach/demonstration.hpp"
#include "ltp/teach/replay.hpp"

namespace ltp::daemon {

// The arm's modes: the host's one definition (ltp/coordinator/host_mode.hpp).
using coordinator::HostMode;
using coordinator::to_string;

// The frames one cycle of any ArmControl may write: the interface's capacity, above what the
// project's Coordinator needs (coordinator::kMaxFramesPerCycle; coordinator_arm.cpp asserts it),
// with room for an implementation that sends more (a stand-in, a second bus's frames).
inline constexpr std::size_t kMaxFramesPerCycle = 24;

struct JointView {
  uint8_t can_node_id = 0;
  bool seen = false;     // a valid state arrived at least once
  bool missing = false;  // it stopped answering
  double q_rad = 0, qd_rad_s = 0, tau_ext_nm = 0;
  protocol::JointMode mode = protocol::JointMode::off;
  bool fault = false;
  uint32_t states_received = 0;
};

// The arm as the last cycle saw it. Plain fixed-size data: taken every cycle for the recording.
struct ArmView {
  int joint_count = 0;
  HostMode mode = HostMode::off;
  HostMode requested_mode = HostMode::off;
  bool mode_confirmed = false;
  bool safe_stop = false;
  int first_missing_joint = -1;  // model index, since the last rearm
  int first_stopped_joint = -1;  // model index of a joint that stopped by itself
  int missing_joints = 0;
  std::array<JointView, teach::kMaxJoints> joints{};
  teach::Wrench wrench{};
  bool wrench_valid = false;  // false: the wrench is not estimated (recorded as zeros)
  double replay_time_s = 0, replay_duration_s = 0;
  // Active lead-through's damping that follows the grip (host/grip_damping.hpp): the factor on
  // Dtilde in effect and the ringing share it follows (1 and 0 when the arm has none). The
  // operator feels the arm heavier while it is above 1; `ltp status` says so.
  double grip_damping_factor = 1.0, grip_ringing_ratio = 0.0;
  bool replay_finished = false;
  uint64_t decode_errors = 0;
  // Host values beyond the wire's range, saturated (coordinator.hpp): since start, and the
  // first (model joint index, signal name; -1 while none).
  uint64_t wire_clipped_total = 0;
  int first_clipped_joint = -1;
  const char* first_clipped_signal = "";
  // Boards proven to run the parameters the robot config designs (board_configuration.hpp);
  // -1: this arm does not manage the boards' parameters.
  int boards_verified = -1;
  int boards_failed = 0;
  // Joint states rejected by the plausibility check (coordinator.hpp): since start, and the
  // first since the last rearm (model joint index, why, the figure; -1 while none).
  uint64_t implausible_states = 0;
  int first_implausible_joint = -1;
  const char* first_implausible_reason = "";
  double first_implausible_value = 0.0;
};

class ArmControl {
 public:
  virtual ~ArmControl() = default;
  virtual int joint_count() const = 0;
  virtual std::string robot_name() const = 0;
  virtual teach::JointLimits limits() const = 0;
  virtual void receive(const protocol::CanFrame& frame) = 0;
  // Writes at most kMaxFramesPerCycle frames.
  virtual std::size_t cycle(double time_s, std::span<protocol::CanFrame> out) = 0;
  // Each returns "" when accepted, else why not (nothing changed).
  virtual std::string request_mode(HostMode mode) = 0;
  virtual std::string request_rearm() = 0;
  virtual std::string start_replay(teach::ReplayPlan plan) = 0;
  // Parameters of the active lead-through admittance, by name.
  virtual std::vector<std::pair<std::string, double>> admittance() const = 0;
  // All of the changes or none: "" when applied, else why not (an unknown name, a bad value).
  virtual std::string set_admittance(
      const std::vector<std::pair<std::string, double>>& changes) = 0;
  virtual const ArmView& view() const = 0;
  // The boards' parameters: one line per joint (what each runs against what the config
  // designs), and a new check-and-write of one joint (model index) or all (-1). An arm that
  // does not manage them says so.
  virtual std::string board_parameters_report() const {
    return "the boards' parameters are not managed by this arm\n";
  }
  // Field by field, what each board runs against the config's design (`ltp params diff`).
  virtual std::string board_parameters_diff() const { return board_parameters_report(); }
  virtual std::string push_board_parameters(int /*joint*/) {
    return "the boards' parameters are not managed by this arm";
  }
  // Lines for the daemon's log since the last call (called once per cycle).
  virtual std::vector<std::string> take_log_lines() { return {}; }
};

}  // namespace ltp::daemon
