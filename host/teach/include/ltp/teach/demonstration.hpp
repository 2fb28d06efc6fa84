// A demonstration: what the host records at its rate while the operator guides the arm.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace ltp::teach {

// A dual-arm YuMi has 14 joints, the most this stack drives on one bus.
inline constexpr int kMaxJoints = 14;

using JointArray = std::array<double, kMaxJoints>;
using Wrench = std::array<double, 6>;  // force [N] (x, y, z), then torque [Nm], base frame

// One host cycle. Fixed-size so that recording allocates nothing per cycle.
struct Sample {
  double time_s = 0;        // since the start of the recording
  JointArray q_rad{};       // measured joint positions
  JointArray qd_rad_s{};    // measured joint velocities
  JointArray tau_ext_nm{};  // estimated external (operator) joint torques
  Wrench wrench{};          // estimated end-effector wrench
};

struct DemonstrationInfo {
  int joint_count = 0;
  double rate_hz = 0;         // host cycle rate at which samples were taken
  int64_t start_unix_ns = 0;  // wall-clock time of the first sample
  std::string robot_name;     // at most 27 bytes, stored in the file header
};

struct Demonstration {
  DemonstrationInfo info;
  std::vector<Sample> samples;
};

}  // namespace ltp::teach
