// ArmControl over the project's Coordinator (host/coordinator): what ltpd runs. Maps the
// coordinator's modes and status to the daemon's view, and its admittance settings to named
// parameters:
//   inertia_scale, wall_width_rad, wall_stiffness_nm_per_rad, ramp_time_s,
//   grip_damping_max_factor (host/grip_damping.hpp; 1: off)   (scalars)
//   damping_nms_per_rad, velocity_limit_rad_s, acceleration_limit_rad_s2   (set every joint)
//   damping_nms_per_rad.J, velocity_limit_rad_s.J, acceleration_limit_rad_s2.J   (joint J, 1-based)
// Rearm: the coordinator leaves safe stop to off (zero current); CoordinatorArm commands position
// hold at the measured positions in the same cycle, so that an arm without brakes does not fall.
// (In safe stop, a joint that answers in another mode is told safe stop again by the
// coordinator itself: coordinator.hpp.)
// Board parameters (when constructed with configure_boards): a BoardConfiguration checks and
// downloads every board's designed block; no mode but off and no rearm is accepted until every
// board is verified (the refusal names the joint and why).
// Replay limits: each joint's velocity limit from the model (1 rad/s where it has none) and the
// admittance's acceleration limit.
#pragma once

#include <memory>
#include <optional>

#include "ltp/coordinator/coordinator.hpp"
#include "ltp/daemon/arm_control.hpp"
#include "ltp/daemon/board_configuration.hpp"
#include "ltp/host/model_loader.hpp"

namespace ltp::daemon {

class CoordinatorArm final : public ArmControl {
 public:
  // Throws coordinator::CoordinatorError for settings that do not fit the robot, and
  // host::BoardParameterError when configure_boards is asked for and the config cannot give a
  // board its block.
  CoordinatorArm(const host::LoadedRobot& robot, coordinator::CoordinatorSettings settings,
                 bool configure_boards = false);

  int joint_count() const override { return coordinator_.joint_count(); }
  std::string robot_name() const override { return coordinator_.model().name; }
  teach::JointLimits limits() const override;
  void receive(const protocol::CanFrame& frame) override;
  std::size_t cycle(double time_s, std::span<protocol::CanFrame> out) override;
  std::string request_mode(HostMode mode) override;
  std::string request_rearm() override;
  std::string start_replay(teach::ReplayPlan plan) override;
  std::vector<std::pair<std::string, double>> admittance() const override;
  std::string set_admittance(const std::vector<std::pair<std::string, double>>& changes) override;
  const ArmView& view() const override { return view_; }
  std::string board_parameters_report() const override;
  std::string board_parameters_diff() const override;
  std::string push_board_parameters(int joint) override;
  std::vector<std::string> take_log_lines() override;

  const coordinator::Coordinator& coordinator() const { return coordinator_; }
  const BoardConfiguration* boards() const { return boards_ ? &*boards_ : nullptr; }

 private:
  void update_view();

  coordinator::CoordinatorSettings settings_;
  coordinator::Coordinator coordinator_;
  std::optional<BoardConfiguration> boards_;
  std::vector<std::string> log_lines_;
  double replay_duration_s_ = 0;
  bool hold_after_rearm_ = false;  // a rearm was accepted; its cycle also commands hold
  ArmView view_{};
};

}  // namespace ltp::daemon
