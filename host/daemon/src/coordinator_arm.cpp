#include "ltp/daemon/coordinator_arm.hpp"

#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace ltp::daemon {
namespace {

// The daemon's interface writes at most its own kMaxFramesPerCycle frames per cycle.
static_assert(coordinator::kMaxFramesPerCycle <= kMaxFramesPerCycle,
              "ArmControl's frame capacity is below the coordinator's");

coordinator::CoordinatorSettings with_defaults(coordinator::CoordinatorSettings s,
                                               const host::Model& model) {
  if (s.admittance.damping_nms_per_rad.size() == 0)
    s.admittance = host::AdmittanceSettings::defaults_for(model);
  return s;
}

// Parameter requests not answered within this long are repeated (the download gives up after
// its retries): long enough for a loaded host whose cycles arrive late.
constexpr double kParameterAnswerTimeoutS = 0.25;

std::array<uint8_t, coordinator::kMaxJoints> node_ids(const coordinator::Coordinator& c) {
  std::array<uint8_t, coordinator::kMaxJoints> ids{};
  for (int j = 0; j < c.joint_count(); ++j)
    ids[static_cast<std::size_t>(j)] = c.status().joints[static_cast<std::size_t>(j)].can_node_id;
  return ids;
}

}  // namespace

CoordinatorArm::CoordinatorArm(const host::LoadedRobot& robot,
                               coordinator::CoordinatorSettings settings, bool configure_boards)
    : settings_(with_defaults(std::move(settings), robot.model)), coordinator_(robot, settings_) {
  if (configure_boards) {
    const int timeout_cycles =
        static_cast<int>(std::ceil(kParameterAnswerTimeoutS / settings_.cycle_s));
    boards_.emplace(robot.model, node_ids(coordinator_), settings_.profile, timeout_cycles);
  }
  update_view();
}

void CoordinatorArm::receive(const protocol::CanFrame& frame) {
  if (coordinator_.receive(frame) == protocol::HostEvent::parameter_response && boards_) {
    boards_->on_response(coordinator_.parameter_response());
  }
}

std::string CoordinatorArm::board_parameters_diff() const {
  if (!boards_) return ArmControl::board_parameters_diff();
  std::string d;
  for (int j = 0; j < boards_->joint_count(); ++j) {
    const BoardStatus& b = boards_->status(j);
    char line[240];
    switch (b.state) {
      case BoardState::verified:
        std::snprintf(line, sizeof line, "joint %d: same as designed (CRC 0x%08x read back)\n",
                      j + 1, static_cast<unsigned>(b.block_crc));
        d += line;
        continue;
      case BoardState::unchecked:
      case BoardState::checking:
        std::snprintf(line, sizeof line, "joint %d: not read yet (%s)\n", j + 1,
                      to_string(b.state));
        d += line;
        continue;
      case BoardState::failed:
        break;
    }
    uint8_t designed[joint::kParameterBlockBytes];
    joint::serialize(boards_->block(j), designed, sizeof designed);
    if (b.board_block.size() != sizeof designed) {
      d += "joint " + std::to_string(j + 1) + ": differs, its block was not read back: " + b.error +
           "\n";
      continue;
    }
    const auto diffs =
        coordinator::differing_fields(designed, b.board_block.data(), sizeof designed);
    if (diffs.empty()) {
      d += "joint " + std::to_string(j + 1) + ": the header differs (format version), no field\n";
      continue;
    }
    for (const coordinator::FieldDifference& f : diffs) {
      std::snprintf(line, sizeof line, "joint %d: %s designed %.9g board %.9g\n", j + 1,
                    f.field.c_str(), f.designed, f.board);
      d += line;
    }
  }
  return d;
}

std::string CoordinatorArm::board_parameters_report() const {
  if (!boards_) return ArmControl::board_parameters_report();
  std::string d;
  const auto& s = coordinator_.status();
  for (int j = 0; j < boards_->joint_count(); ++j) {
    const BoardStatus& b = boards_->status(j);
    char line[200];
    std::snprintf(line, sizeof line, "joint %d node %d %s designed_crc 0x%08x checks %u writes %u",
                  j + 1, s.joints[static_cast<std::size_t>(j)].can_node_id, to_string(b.state),
                  static_cast<unsigned>(b.block_crc), static_cast<unsigned>(b.checks),
                  static_cast<unsigned>(b.writes));
    d += line;
    {
      const joint::JointParameters& p = boards_->block(j);
      std::snprintf(
          line, sizeof line,
          " kp_nm_rad %.4g kd_nms_rad %.4g kalman_k2_low_speed_per_s2 %.4g watchdog_us %u",
          p.kp_nm_rad.to_double(), p.kd_nms_rad.to_double(),
          p.kalman_k2_low_speed_per_s2.to_double(), static_cast<unsigned>(p.watchdog_timeout_us));
      d += line;
    }
    if (b.state == BoardState::failed) d += " error " + b.error;
    d += "\n";
  }
  return d;
}

std::string CoordinatorArm::push_board_parameters(int joint) {
  if (!boards_) return ArmControl::push_board_parameters(joint);
  if (joint >= boards_->joint_count()) return "no joint " + std::to_string(joint + 1);
  boards_->push(joint);
  return "";
}

std::vector<std::string> CoordinatorArm::take_log_lines() {
  std::vector<std::string> lines;
  lines.swap(log_lines_);
  return lines;
}

teach::JointLimits CoordinatorArm::limits() const {
  teach::JointLimits l;
  l.joint_count = joint_count();
  l.has_position_limits = true;
  const host::Model& m = coordinator_.model();
  for (int j = 0; j < l.joint_count; ++j) {
    const double v = m.actuated(j).limits.velocity_max_rad_s;
    l.velocity_rad_s[static_cast<std::size_t>(j)] = std::isfinite(v) && v > 0 ? v : 1.0;
    l.acceleration_rad_s2[static_cast<std::size_t>(j)] =
        settings_.admittance.acceleration_limit_rad_s2[j];
    l.position_min_rad[static_cast<std::size_t>(j)] =
        m.actuated(j).limits.position_min_rad;  // -inf where none
    l.position_max_rad[static_cast<std::size_t>(j)] = m.actuated(j).limits.position_max_rad;
  }
  return l;
}

std::size_t CoordinatorArm::cycle(double time_s, std::span<protocol::CanFrame> out) {
  std::size_t n = coordinator_.cycle(time_s, out);
  if (boards_) {
    // After the coordinator's frames: a board handles its parameter requests between ticks,
    // and checks run only in off or safe stop.
    n += boards_->cycle(coordinator_.status(), out.subspan(n),
                        [this](const std::string& line) { log_lines_.push_back(line); });
  }
  if (hold_after_rearm_) {
    hold_after_rearm_ = false;
    // The coordinator's rearm leaves safe stop to off (zero current): an arm without brakes
    // would fall until the user's next mode arrives. So the cycle that carries the rearm also
    // carries a position-hold command after the references (whose q_ref is the measured
    // position in mode off): a joint handles the frames in order, so it goes from safe stop
    // through off to hold at the position it reported, with no tick at zero current in between.
    // The coordinator itself enters hold in the next cycle (hold position = the measured one
    // then) and repeats its own hold command until every joint confirms it.
    bool rearm_sent = false;
    uint8_t rearm_sequence = 0;
    for (std::size_t i = 0; i < n; ++i) {
      protocol::ModeCommand m;
      if (out[i].id == protocol::kIdModeCommand &&
          protocol::decode(out[i], m) == protocol::DecodeStatus::ok &&
          m.kind == protocol::ModeCommandKind::rearm) {
        rearm_sent = true;
        rearm_sequence = m.sequence;
      }
    }
    if (rearm_sent && n < out.size()) {
      protocol::ModeCommand hold;
      hold.joint = 0;  // every joint
      hold.kind = protocol::ModeCommandKind::set_mode;
      hold.mode = protocol::JointMode::position_hold;
      hold.sequence = rearm_sequence;  // this cycle's, as the rearm's
      out[n++] = protocol::encode(settings_.profile, hold);
    }
    // Refused only when the arm fell back into safe stop in this very cycle (a joint missing
    // again): it then stays stopped, which is what it must do.
    (void)coordinator_.request_mode(HostMode::hold);
  }
  update_view();
  return n;
}

void CoordinatorArm::update_view() {
  const coordinator::CoordinatorStatus& s = coordinator_.status();
  ArmView& v = view_;
  v.joint_count = coordinator_.joint_count();
  v.mode = s.mode;
  v.requested_mode = s.requested_mode;
  v.mode_confirmed = s.mode_confirmed;
  v.safe_stop = s.safe_stop;
  v.first_missing_joint = s.first_missing_joint;
  v.first_stopped_joint = s.first_stopped_joint;
  v.missing_joints = s.missing_joints;
  const auto& q = coordinator_.measured_position_rad();
  const auto& qd = coordinator_.measured_velocity_rad_s();
  const auto& tau = coordinator_.estimated_external_torque_nm();
  for (int j = 0; j < v.joint_count; ++j) {
    const auto i = static_cast<std::size_t>(j);
    const coordinator::JointStatus& js = s.joints[i];
    JointView& jv = v.joints[i];
    jv.can_node_id = js.can_node_id;
    jv.seen = js.seen;
    jv.missing = js.missing;
    jv.q_rad = j < q.size() ? q[j] : 0.0;
    jv.qd_rad_s = j < qd.size() ? qd[j] : 0.0;
    jv.tau_ext_nm = j < tau.size() ? tau[j] : 0.0;
    jv.mode = js.state.mode;
    jv.fault = js.state.fault;
    jv.states_received = js.states_received;
  }
  v.wrench_valid = false;  // the coordinator estimates no end-effector wrench: recorded as zeros
  v.replay_time_s = coordinator_.replay_time_s();
  v.grip_damping_factor = coordinator_.grip_damping_factor();
  v.grip_ringing_ratio = coordinator_.grip_ringing_ratio();
  v.replay_duration_s = replay_duration_s_;
  v.replay_finished = coordinator_.replay_finished();
  v.decode_errors = s.decode_errors.total();
  v.wire_clipped_total = s.wire_clipped_total;
  v.first_clipped_joint = s.first_clipped_joint;
  v.first_clipped_signal = s.first_clipped_signal;
  v.implausible_states = s.implausible_states_total;
  v.first_implausible_joint = s.first_implausible_joint;
  v.first_implausible_reason = s.first_implausible_reason;
  v.first_implausible_value = s.first_implausible_value;
  v.boards_verified = -1;
  v.boards_failed = 0;
  if (boards_) {
    v.boards_verified = 0;
    for (int j = 0; j < boards_->joint_count(); ++j) {
      v.boards_verified += boards_->status(j).state == BoardState::verified ? 1 : 0;
      v.boards_failed += boards_->status(j).state == BoardState::failed ? 1 : 0;
    }
  }
}

std::string CoordinatorArm::request_mode(HostMode mode) {
  if (mode == HostMode::replay) return "replay starts with a plan (replay NAME)";
  if (boards_ && mode != HostMode::off && mode != HostMode::safe_stop && !boards_->ready()) {
    return boards_->not_ready_reason();
  }
  if (!coordinator_.request_mode(mode)) {
    return coordinator_.status().safe_stop ? "the arm is in safe stop; 'ltp rearm' first"
                                           : "the coordinator refused the mode";
  }
  return "";
}

std::string CoordinatorArm::request_rearm() {
  // A rearm ends in position hold: only on boards that run their designed parameters.
  if (boards_ && !boards_->ready()) return boards_->not_ready_reason();
  if (!coordinator_.request_rearm()) {
    return coordinator_.status().missing_joints > 0 ? "a joint still does not answer"
                                                    : "the arm is not in safe stop";
  }
  hold_after_rearm_ = true;  // position hold at the measured positions: see cycle()
  update_view();
  return "";
}

std::string CoordinatorArm::start_replay(teach::ReplayPlan plan) {
  if (boards_ && !boards_->ready()) return boards_->not_ready_reason();
  const double duration = plan.duration_s();
  try {
    coordinator_.set_replay_plan(std::move(plan));
  } catch (const coordinator::CoordinatorError& e) {
    return e.what();
  }
  if (!coordinator_.request_mode(HostMode::replay)) return "the coordinator refused replay";
  replay_duration_s_ = duration;
  return "";
}

std::vector<std::pair<std::string, double>> CoordinatorArm::admittance() const {
  const host::AdmittanceSettings& a = settings_.admittance;
  std::vector<std::pair<std::string, double>> p{
      {"inertia_scale", a.inertia_scale},
      {"wall_width_rad", a.wall_width_rad},
      {"wall_stiffness_nm_per_rad", a.wall_stiffness_nm_per_rad},
      {"ramp_time_s", a.ramp_time_s},
      {"grip_damping_max_factor", a.grip_damping.max_factor},
  };
  for (int j = 0; j < a.damping_nms_per_rad.size(); ++j) {
    const std::string s = "." + std::to_string(j + 1);
    p.emplace_back("damping_nms_per_rad" + s, a.damping_nms_per_rad[j]);
    p.emplace_back("velocity_limit_rad_s" + s, a.velocity_limit_rad_s[j]);
    p.emplace_back("acceleration_limit_rad_s2" + s, a.acceleration_limit_rad_s2[j]);
    p.emplace_back("torque_deadband_nm" + s,
                   a.torque_deadband_nm.size() == 0 ? 0.0 : a.torque_deadband_nm[j]);
  }
  return p;
}

std::string CoordinatorArm::set_admittance(
    const std::vector<std::pair<std::string, double>>& changes) {
  host::AdmittanceSettings a = settings_.admittance;
  const int n = static_cast<int>(a.damping_nms_per_rad.size());
  if (a.torque_deadband_nm.size() == 0) a.torque_deadband_nm = Eigen::VectorXd::Zero(n);
  for (const auto& [name, value] : changes) {
    const std::size_t dot = name.find('.');
    const std::string base = name.substr(0, dot);
    Eigen::VectorXd* vec = nullptr;
    if (base == "damping_nms_per_rad")
      vec = &a.damping_nms_per_rad;
    else if (base == "velocity_limit_rad_s")
      vec = &a.velocity_limit_rad_s;
    else if (base == "acceleration_limit_rad_s2")
      vec = &a.acceleration_limit_rad_s2;
    else if (base == "torque_deadband_nm")
      vec = &a.torque_deadband_nm;
    if (vec) {
      if (dot == std::string::npos) {
        vec->setConstant(value);
        continue;
      }
      int joint = 0;
      try {
        std::size_t used = 0;
        joint = std::stoi(name.substr(dot + 1), &used);
        if (used != name.size() - dot - 1) joint = 0;
      } catch (const std::exception&) {
        joint = 0;
      }
      if (joint < 1 || joint > n)
        return "'" + name + "': no joint " + name.substr(dot + 1) + " (1.." + std::to_string(n) +
               ")";
      (*vec)[joint - 1] = value;
      continue;
    }
    if (dot != std::string::npos) return "unknown admittance parameter '" + name + "'";
    if (name == "inertia_scale")
      a.inertia_scale = value;
    else if (name == "wall_width_rad")
      a.wall_width_rad = value;
    else if (name == "wall_stiffness_nm_per_rad")
      a.wall_stiffness_nm_per_rad = value;
    else if (name == "ramp_time_s")
      a.ramp_time_s = value;
    else if (name == "grip_damping_max_factor")
      a.grip_damping.max_factor = value;
    else {
      return "unknown admittance parameter '" + name +
             "' (inertia_scale, wall_width_rad, wall_stiffness_nm_per_rad, ramp_time_s, "
             "grip_damping_max_factor, damping_nms_per_rad[.J], "
             "velocity_limit_rad_s[.J], acceleration_limit_rad_s2[.J], torque_deadband_nm[.J])";
    }
  }
  try {
    coordinator_.change_admittance(a);
  } catch (const coordinator::CoordinatorError& e) {
    return e.what();
  }
  settings_.admittance = a;
  return "";
}

}  // namespace ltp::daemon
