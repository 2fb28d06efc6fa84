// The arm's modes as the host sees them: one definition for the coordinator (which maps each
// to a joint-module mode, joint_mode_for()) and the daemon (whose ArmControl interface and
// control protocol speak them). The wire's modes (protocol::JointMode) and the module's
// (joint::Mode) are the boards' own: docs/architecture.md, "Which type belongs to which layer".
// Header only (the ltp_host_mode interface library), so that the daemon's logic needs no
// coordinator.
#pragma once

#include <cstdint>

namespace ltp::coordinator {

// What the host asks of the arm.
enum class HostMode : uint8_t {
  off,        // zero current
  passive,    // passive lead-through: gravity + friction feedforward + dither, no PD
  active,     // active lead-through: passive + PD on the admittance references
  hold,       // PD on the position where hold began
  replay,     // PD on a planned trajectory (set_replay_plan first)
  safe_stop,  // entered on a missing joint or a joint's fault; left by request_rearm()
};

// The names the daemon's control protocol and ltp use.
constexpr const char* to_string(HostMode mode) {
  switch (mode) {
    case HostMode::off:
      return "off";
    case HostMode::passive:
      return "passive";
    case HostMode::active:
      return "active";
    case HostMode::hold:
      return "hold";
    case HostMode::replay:
      return "replay";
    case HostMode::safe_stop:
      return "safe_stop";
  }
  return "?";
}

}  // namespace ltp::coordinator
