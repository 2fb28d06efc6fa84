// TEST-ONLY STAND-IN for the daemon's ArmControl: no dynamics, no control. It lets the tests of
// the daemon's own logic (requests, teach files, replay refusal, safe-stop bookkeeping) set the
// arm's view directly. ltpd never uses it: it runs CoordinatorArm (host/coordinator), which
// coordinator_arm_test.cpp exercises with real encoded joint frames.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "ltp/daemon/arm_control.hpp"

namespace ltp::daemon::testing {

class StandInArm final : public ArmControl {
 public:
  explicit StandInArm(int joints) {
    view_.joint_count = joints;
    for (int j = 0; j < joints; ++j) {
      view_.joints[static_cast<std::size_t>(j)].can_node_id = static_cast<uint8_t>(j + 1);
      view_.joints[static_cast<std::size_t>(j)].seen = true;
    }
    limits_.joint_count = joints;
    for (int j = 0; j < joints; ++j) {
      limits_.velocity_rad_s[static_cast<std::size_t>(j)] = 1.0;
      limits_.acceleration_rad_s2[static_cast<std::size_t>(j)] = 5.0;
    }
  }
  int joint_count() const override { return view_.joint_count; }
  std::string robot_name() const override { return "stand-in"; }
  teach::JointLimits limits() const override { return limits_; }
  void receive(const protocol::CanFrame& f) override { received.push_back(f.id); }
  std::size_t cycle(double time_s, std::span<protocol::CanFrame> out) override {
    last_cycle_s = time_s;
    ++cycles;
    out[0] = protocol::CanFrame{};
    out[0].id = protocol::kIdSync;
    out[0].length = 1;
    return 1;
  }
  std::string request_mode(HostMode mode) override {
    if (view_.safe_stop && mode != HostMode::off) return "stand-in: safe stop";
    view_.mode = mode;
    view_.requested_mode = mode;
    return "";
  }
  std::string request_rearm() override {
    view_.safe_stop = false;
    view_.mode = HostMode::off;
    view_.first_missing_joint = -1;
    ++rearms;
    return "";
  }
  std::string start_replay(teach::ReplayPlan plan) override {
    replay_duration_s = plan.duration_s();
    replay_phases = plan.phases.size();
    view_.mode = HostMode::replay;
    return "";
  }
  std::vector<std::pair<std::string, double>> admittance() const override { return admittance_; }
  std::string set_admittance(const std::vector<std::pair<std::string, double>>& changes) override {
    auto copy = admittance_;
    for (const auto& [name, value] : changes) {
      bool found = false;
      for (auto& p : copy) {
        if (p.first == name) {
          if (value < 0) return name + " must be >= 0";
          p.second = value;
          found = true;
        }
      }
      if (!found) return "unknown admittance parameter '" + name + "'";
    }
    admittance_ = copy;
    return "";
  }
  const ArmView& view() const override { return view_; }

  ArmView& mutable_view() { return view_; }
  std::vector<uint32_t> received;
  double last_cycle_s = -1;
  int cycles = 0;
  int rearms = 0;
  double replay_duration_s = 0;
  std::size_t replay_phases = 0;

 private:
  ArmView view_{};
  teach::JointLimits limits_{};
  std::vector<std::pair<std::string, double>> admittance_{{"inertia_scale", 1.0}, {"damping", 2.0}};
};

}  // namespace ltp::daemon::testing
