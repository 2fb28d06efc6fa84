// The host's per-cycle logic, shared by the simulator (ltp-sim) and the daemon (ltpd).
//
// Between cycles the caller hands every received frame to receive(); the newest state of each
// joint wins. Once per host cycle, cycle() does, in order:
//   1. ages: a joint whose newest state is older than `missing_after_cycles` cycles is missing;
//      one missing joint puts the whole arm into safe stop (a broadcast mode command) and is
//      reported in status() until the user re-arms (request_rearm()); in safe stop a joint
//      that answers in another mode (a board that booted, in off) is told safe stop again at
//      once, so that it holds gravity instead of letting an unbraked arm fall;
//   2. the arm model at the measured state: cycle_terms() gives M, C^T qd, G and per joint
//      G_i, M_ii, sum_{j!=i} M_ij qd_j and the observer's model torque;
//   3. the references of the host mode: passive (q_ref = q, qd_ref = 0: the boards run no PD),
//      active (the admittance of seed 000 eq. 5 driven by the joints' estimated tau_ext),
//      hold (the position where hold began), replay (a planned trajectory);
//   4. the frames to send, in bus priority order: a pending mode command, the Sync with the
//      cycle's sequence, then the packed reference frames (protocol::encode_references) once
//      every joint has reported a state (the model terms need every joint's position; none
//      is computed from a position the host never heard).
//
// Joint i of the model (actuated order) is CAN joint number can_node_id; the node ids must be
// 1..n, each once. Nothing is allocated per cycle: Data, the admittance and every buffer are
// sized in the constructor.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>

#include "ltp/coordinator/host_mode.hpp"
#include "ltp/host/admittance.hpp"
#include "ltp/host/dynamics.hpp"
#include "ltp/host/model.hpp"
#include "ltp/host/model_loader.hpp"
#include "ltp/protocol/links.hpp"
#include "ltp/protocol/messages.hpp"
#include "ltp/teach/replay.hpp"

namespace ltp::coordinator {

// Protocol mode the joints are commanded into for a host mode.
protocol::JointMode joint_mode_for(HostMode mode);

class CoordinatorError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

struct CoordinatorSettings {
  protocol::Profile profile = protocol::Profile::fd;
  double cycle_s = 1e-3;          // host period, used by the admittance integration
  int missing_after_cycles = 20;  // 20 ms at 1 kHz: the boards' watchdog time
  // Mode commands are repeated every cycle until every joint reports the mode, at most this
  // many times (a joint may miss one frame; a joint that refuses is reported, not spammed).
  int mode_command_repeats = 10;
  // An empty damping vector stands for host::AdmittanceSettings::defaults_for(model).
  host::AdmittanceSettings admittance;
  // Settling in hold and replay: the joints' PD has no integral (firmware/joint/pd.hpp), so a
  // joint held by its PD stops where Kp e balances static friction and the model's gravity
  // error: on the simulated YuMi's wrist (Kp about 11 Nm/rad, stiction 0.28 Nm) 0.015 to
  // 0.029 rad from the taught end point of a replay. Where the reference stands still
  // (|qd_ref| below settle_still_rad_s: in hold, and in replay after the end or in a pause)
  // the host integrates the position error into an offset added to the reference,
  //   offset += settle_rate_per_s * cycle_s * (q_ref - q), clamped to +-settle_limit_rad,
  // pauses within settle_deadband_rad of the target, and stops for good (until the reference
  // moves again or the mode changes) once the joint has slipped past it: a stiction joint that
  // breaks
  // free overshoots by about (stiction - Coulomb) / Kp, and integrating on makes it hunt
  // (seen: +-0.017 rad on the simulated YuMi's joint 6). The offset is kept while the
  // reference moves and cleared on every mode change. 0 rate: off.
  double settle_rate_per_s = 2.0;
  double settle_limit_rad = 0.05;
  double settle_deadband_rad = 0.001;
  double settle_still_rad_s = 1e-3;
  // How each actuated joint's values are scaled on the wire: the wire_* fields of the block
  // its board runs. Empty: the scales of the blocks the robot config designs
  // (host::designed_wire_scales, what ltpd downloads and verifies), or, for a config without
  // drive hardware, the protocol's defaults (the default block's). wire_scales() says which.
  std::vector<protocol::WireScales> wire_scales;
  // TEST ONLY: multiplies the M(q) handed to the admittance, so that Mtilde = alpha * factor * M
  // can go below the M/2 that AdmittanceSettings enforces (the stiff-wall scenario shows why
  // the rule exists). Honoured only with the flag set; validate() rejects it otherwise.
  bool test_only_allow_unsafe_inertia = false;
  double test_only_inertia_factor = 1.0;
  // ANALYSIS ONLY (the simulation's "true torque" runs): the admittance is driven by the
  // torque handed to set_analysis_external_torque() before each cycle instead of the boards'
  // estimates, to tell what the admittance delivers from what the estimate costs.
  bool analysis_only_external_torque = false;
};

// Throws CoordinatorError naming the field.
void validate(const CoordinatorSettings& settings, const host::Model& model);

inline constexpr int kMaxJoints = protocol::kMaxJoints;
// State plausibility (Coordinator::implausible): a state beyond its joint's limits by more
// than this, or a step from the last accepted state larger than
// (max(|qd|, |qd_last|) + velocity margin) x (time since + 2 cycles) + step, is rejected.
inline constexpr double kPlausibleLimitMarginRad = 0.2;
inline constexpr double kPlausibleVelocityMarginRadS = 0.5;
inline constexpr double kPlausibleStepRad = 0.01;
// More states than Syncs: the leaky excess (coordinator.cpp) above this is a second transmitter.
inline constexpr double kPlausibleStateExcess = 2.5;
// Frames cycle() may write: one mode command, the Sync, the reference frames.
inline constexpr std::size_t kMaxFramesPerCycle = 2 + protocol::kClassicReferenceChunks;

struct JointStatus {
  uint8_t can_node_id = 0;
  bool seen = false;     // at least one valid state arrived
  bool missing = false;  // newest state older than missing_after_cycles
  int cycles_since_state = 0;
  uint32_t states_received = 0;
  uint32_t implausible_states = 0;  // rejected by the plausibility check
  protocol::JointState state{};     // the newest accepted
};

struct CoordinatorStatus {
  HostMode mode = HostMode::off;
  HostMode requested_mode = HostMode::off;  // differs from mode while joints have not followed
  uint64_t cycles = 0;
  uint8_t sequence = 0;  // of the last cycle sent
  bool safe_stop = false;
  int missing_joints = 0;        // how many joints are missing now
  int first_missing_joint = -1;  // model index of the first joint found missing (since rearm)
  int faulted_joints = 0;        // joints reporting a fault flag
  int stopped_joints = 0;        // joints reporting safe stop, or reset (below)
  int reset_joints = 0;          // joints that confirmed the arm's mode and now report off
  // Joints reporting another mode than the arm's for more than mode_command_repeats cycles
  // after the mode command was done (counted in stopped_joints: the arm stops).
  int disagreeing_joints = 0;
  // States that failed their plausibility check (Coordinator::implausible): rejected (nothing
  // is computed from them) and the arm stops. This cycle, since start, and the first one.
  int implausible_joints = 0;
  uint64_t implausible_states_total = 0;
  int first_implausible_joint = -1;
  const char* first_implausible_reason = "";
  double first_implausible_value = 0.0;
  int first_stopped_joint = -1;  // model index of the first joint that stopped by itself
  bool mode_confirmed = false;   // every joint reports the commanded mode
  // Reference values beyond their wire signal's range at the joint's wire scales
  // (protocol::WireScales, docs/protocol.md: gravity and model torque, coupled momentum, q_ref,
  // qd_ref, the inertia's minifloat), saturated by the codec: counted, never silent. This
  // cycle, since start, and the first one seen (model joint index, the signal's name; -1 and ""
  // while none).
  int wire_clipped_values = 0;
  uint64_t wire_clipped_total = 0;
  int first_clipped_joint = -1;
  const char* first_clipped_signal = "";
  protocol::DecodeErrors decode_errors{};
  int joint_count = 0;
  std::array<JointStatus, kMaxJoints> joints{};
};

class Coordinator {
 public:
  // Copies the model. Throws CoordinatorError for bad settings or node ids.
  Coordinator(const host::LoadedRobot& robot, CoordinatorSettings settings);

  // One received frame; frames meant for the joints are ignored, bad ones counted. Returns
  // what it was; a parameter response is then in parameter_response() (the coordinator itself
  // does not use them: daemon/board_configuration.hpp does).
  protocol::HostEvent receive(const protocol::CanFrame& frame);
  const protocol::ParameterResponse& parameter_response() const {
    return link_.parameter_response();
  }

  // One host cycle at time_s; writes the frames to send into out (capacity at least
  // kMaxFramesPerCycle, else CoordinatorError) and returns how many.
  std::size_t cycle(double time_s, std::span<protocol::CanFrame> out);
  // With settings.analysis_only_external_torque: the admittance's input for the next cycle.
  void set_analysis_external_torque(const host::VectorX& tau_nm) { analysis_tau_ext_ = tau_nm; }

  // Mode changes take effect at the next cycle. Returns false (and changes nothing) when the
  // mode cannot be entered now: replay without a plan, anything but off while in safe stop.
  bool request_mode(HostMode mode);
  // Leaves safe stop (to off) once every joint answers again; sends the joints' rearm command.
  bool request_rearm();
  // The plan to follow in replay mode; replay time starts when replay mode is entered.
  void set_replay_plan(teach::ReplayPlan plan);
  // Admittance parameters, validated (CoordinatorError) and ramped by the controller.
  void change_admittance(const host::AdmittanceSettings& settings);
  // A floating base's coordinates are not measured by the joints; the caller may provide them
  // (default zero). Size: the model's base coordinates.
  void set_base_state(const host::VectorX& q_base, const host::VectorX& qd_base);

  const CoordinatorStatus& status() const { return status_; }
  const host::Model& model() const { return model_; }
  const host::Data& data() const { return data_; }
  int joint_count() const { return joint_count_; }
  // Measured joint state of the last cycle (actuated order), references sent, estimated tau_ext.
  const host::VectorX& measured_position_rad() const { return q_meas_; }
  const host::VectorX& measured_velocity_rad_s() const { return qd_meas_; }
  const host::VectorX& estimated_external_torque_nm() const { return tau_ext_; }
  const host::VectorX& position_ref_rad() const { return q_ref_; }
  const host::VectorX& velocity_ref_rad_s() const { return qd_ref_; }
  // The settling offset included in position_ref_rad() (see CoordinatorSettings::settle_*).
  const host::VectorX& settle_offset_rad() const { return settle_offset_; }
  const std::array<protocol::JointReference, kMaxJoints>& references() const { return references_; }
  // The scales each actuated joint's values travel at.
  const protocol::WireScales& wire_scales(int joint) const {
    return settings_.wire_scales.at(static_cast<std::size_t>(joint));
  }
  double replay_time_s() const { return replay_time_s_; }
  bool replay_finished() const;
  // The admittance's grip damping (host/grip_damping.hpp): the factor on Dtilde in effect and
  // the ringing share it was set from (1 and 0 outside active mode's first cycle).
  double grip_damping_factor() const { return admittance_.grip_damping_factor(); }
  double grip_ringing_ratio() const { return admittance_.grip_ringing_ratio(); }

 private:
  bool all_joints_seen() const;  // every joint has reported at least one valid state
  void update_ages(double time_s);
  void keep_joints_in_safe_stop();
  // Why joint i's new state s cannot be its state (nullptr: plausible); value: the figure.
  const char* implausible(int i, const protocol::JointState& s, double time_s, double& value) const;
  void read_states();
  void enter_mode(HostMode mode, double time_s);
  void compute_references(double time_s);
  void apply_settle_offset();
  void fill_references();
  void queue_mode_command(protocol::ModeCommandKind kind, protocol::JointMode mode);

  host::Model model_;
  CoordinatorSettings settings_;
  int joint_count_;
  std::array<uint8_t, kMaxJoints> node_of_joint_{};  // model index -> CAN joint number
  protocol::HostLink link_;
  host::Data data_;
  host::AdmittanceController admittance_;

  host::VectorX q_full_, qd_full_;  // base coordinates (given) + measured joints
  host::VectorX q_meas_, qd_meas_, tau_ext_, analysis_tau_ext_;
  host::VectorX q_ref_, qd_ref_, q_hold_;
  host::VectorX settle_offset_;  // added to q_ref_ in hold and replay
  // Per joint: 0 not settling, +-1 settling (the error's sign when it began), 2 settled.
  std::array<int8_t, kMaxJoints> settle_sign_{};
  host::MatrixX arm_inertia_;  // M (or Hg) of the actuated joints
  std::array<uint32_t, kMaxJoints> received_at_last_cycle_{};
  std::array<protocol::JointReference, kMaxJoints> references_{};
  std::array<protocol::WireScales, kMaxJoints> scales_by_node_{};

  HostMode pending_mode_;
  bool mode_change_pending_ = false;
  std::optional<protocol::ModeCommand> mode_command_;
  int mode_command_left_ = 0;
  int rearm_grace_cycles_ = 0;
  int safe_stop_resend_cooldown_ = 0;  // cycles until a joint found outside safe stop is told again
  std::array<bool, kMaxJoints>
      confirmed_mode_{};  // each joint reported the mode since it was entered
  std::array<int, kMaxJoints> disagree_cycles_{};  // cycles in another mode than the arm's, settled
  std::array<double, kMaxJoints> accepted_at_s_{};  // host time of each joint's last accepted state
  std::array<double, kMaxJoints>
      state_excess_{};  // leaky sum of (states per cycle - 1), see implausible()
  std::optional<teach::ReplayPlan> replay_plan_;
  double replay_start_s_ = 0.0;
  double replay_time_s_ = 0.0;
  CoordinatorStatus status_;
};

}  // namespace ltp::coordinator
