#include "ltp/coordinator/coordinator.hpp"

#include "ltp/host/board_parameters.hpp"

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>

namespace ltp::coordinator {
namespace {

std::size_t u(int i) {
  return static_cast<std::size_t>(i);
}

// A wire value from a double: non-finite values become "no value" (the joint rejects the
// command and keeps its previous one rather than acting on garbage); finite ones saturate in
// the codec to the signal's range. Q16::min() is the "no value" code, so finite values are
// kept one step above it.
template <int F = 16>
fx::Q<F> wire(double value) {
  if (!std::isfinite(value)) return fx::Q<F>::from_raw(protocol::kNoValueRaw);
  const fx::Q<F> q = fx::Q<F>::from_double_saturating(value);
  return q.raw() == protocol::kNoValueRaw ? fx::Q<F>::from_raw(protocol::kNoValueRaw + 1) : q;
}

std::string joint_field(int i, const char* field) {
  return "joint " + std::to_string(i) + ": " + field;
}

}  // namespace

protocol::JointMode joint_mode_for(HostMode mode) {
  switch (mode) {
    case HostMode::off:
      return protocol::JointMode::off;
    case HostMode::passive:
      return protocol::JointMode::passive_lead_through;
    case HostMode::active:
      return protocol::JointMode::active_lead_through;
    case HostMode::hold:
      return protocol::JointMode::position_hold;
    case HostMode::replay:
      return protocol::JointMode::trajectory_replay;
    case HostMode::safe_stop:
      return protocol::JointMode::safe_stop;
  }
  return protocol::JointMode::safe_stop;
}

void validate(const CoordinatorSettings& settings, const host::Model& model) {
  if (!(settings.cycle_s > 0.0 && settings.cycle_s <= 0.1)) {
    throw CoordinatorError("coordinator settings: cycle_s must be in (0, 0.1] s, got " +
                           std::to_string(settings.cycle_s));
  }
  if (settings.missing_after_cycles < 1 || settings.missing_after_cycles > 1000) {
    throw CoordinatorError("coordinator settings: missing_after_cycles must be in 1..1000, got " +
                           std::to_string(settings.missing_after_cycles));
  }
  if (settings.mode_command_repeats < 1 || settings.mode_command_repeats > 1000) {
    throw CoordinatorError("coordinator settings: mode_command_repeats must be in 1..1000, got " +
                           std::to_string(settings.mode_command_repeats));
  }
  if (!settings.wire_scales.empty()) {
    if (static_cast<int>(settings.wire_scales.size()) != model.actuated_joints()) {
      throw CoordinatorError("coordinator settings: wire_scales has " +
                             std::to_string(settings.wire_scales.size()) + " entries for " +
                             std::to_string(model.actuated_joints()) + " joints");
    }
    for (std::size_t j = 0; j < settings.wire_scales.size(); ++j) {
      if (!protocol::is_valid(settings.wire_scales[j])) {
        throw CoordinatorError("coordinator settings: joint " + std::to_string(j) +
                               "'s wire scales are outside the protocol's ranges");
      }
    }
  }
  const auto finite_at_least = [](double v, double lo) { return std::isfinite(v) && v >= lo; };
  if (!finite_at_least(settings.settle_rate_per_s, 0.0) ||
      settings.settle_rate_per_s * settings.cycle_s > 0.5) {
    throw CoordinatorError(
        "coordinator settings: settle_rate_per_s must be >= 0 and at most 0.5 / cycle_s, got " +
        std::to_string(settings.settle_rate_per_s));
  }
  if (!finite_at_least(settings.settle_limit_rad, 0.0) || settings.settle_limit_rad > 0.5) {
    throw CoordinatorError("coordinator settings: settle_limit_rad must be in [0, 0.5] rad, got " +
                           std::to_string(settings.settle_limit_rad));
  }
  if (!finite_at_least(settings.settle_deadband_rad, 0.0)) {
    throw CoordinatorError("coordinator settings: settle_deadband_rad must be >= 0, got " +
                           std::to_string(settings.settle_deadband_rad));
  }
  if (!finite_at_least(settings.settle_still_rad_s, 0.0)) {
    throw CoordinatorError("coordinator settings: settle_still_rad_s must be >= 0, got " +
                           std::to_string(settings.settle_still_rad_s));
  }
  if (settings.test_only_inertia_factor != 1.0 && !settings.test_only_allow_unsafe_inertia) {
    throw CoordinatorError(
        "coordinator settings: test_only_inertia_factor needs test_only_allow_unsafe_inertia");
  }
  if (!(settings.test_only_inertia_factor > 0.0 && settings.test_only_inertia_factor <= 1.0)) {
    throw CoordinatorError("coordinator settings: test_only_inertia_factor must be in (0, 1]");
  }
  const int n = model.actuated_joints();
  if (n < 1 || n > kMaxJoints) {
    throw CoordinatorError("robot '" + model.name + "': " + std::to_string(n) +
                           " actuated joints, the bus carries 1.." + std::to_string(kMaxJoints));
  }
  std::array<bool, kMaxJoints + 1> used{};
  for (int i = 0; i < n; ++i) {
    const int id = model.actuated(i).actuator.can_node_id;
    if (id < 1 || id > n) {
      throw CoordinatorError("robot '" + model.name + "': " + joint_field(i, "can_node_id") +
                             " is " + std::to_string(id) + ", must be in 1.." + std::to_string(n));
    }
    if (used[u(id)]) {
      throw CoordinatorError("robot '" + model.name + "': " + joint_field(i, "can_node_id") + " " +
                             std::to_string(id) + " is used twice");
    }
    used[u(id)] = true;
  }
}

namespace {
CoordinatorSettings completed(CoordinatorSettings s, const host::Model& model) {
  validate(s, model);
  if (s.admittance.damping_nms_per_rad.size() == 0)
    s.admittance = host::AdmittanceSettings::defaults_for(model);
  if (s.wire_scales.empty()) {
    // The scales of the blocks the config designs (what ltpd downloads and verifies). A
    // config without drive hardware designs no block: the protocol's defaults.
    try {
      s.wire_scales = host::designed_wire_scales(model);
    } catch (const host::BoardParameterError&) {
      s.wire_scales.assign(static_cast<std::size_t>(model.actuated_joints()),
                           protocol::WireScales{});
    }
  }
  return s;
}
}  // namespace

Coordinator::Coordinator(const host::LoadedRobot& robot, CoordinatorSettings settings)
    : model_(robot.model),
      settings_(completed(std::move(settings), robot.model)),
      joint_count_(model_.actuated_joints()),
      link_(static_cast<uint8_t>(joint_count_)),
      data_(model_),
      admittance_(model_, settings_.admittance),
      pending_mode_(HostMode::off) {
  for (int i = 0; i < joint_count_; ++i) {
    node_of_joint_[u(i)] = static_cast<uint8_t>(model_.actuated(i).actuator.can_node_id);
    const protocol::WireScales scales =
        settings_.wire_scales.empty() ? protocol::WireScales{} : settings_.wire_scales[u(i)];
    scales_by_node_[u(node_of_joint_[u(i)] - 1)] = scales;
    link_.set_wire_scales(node_of_joint_[u(i)], scales);
  }
  const int nc = model_.coordinates();
  q_full_ = host::VectorX::Zero(nc);
  qd_full_ = host::VectorX::Zero(nc);
  q_meas_ = host::VectorX::Zero(joint_count_);
  qd_meas_ = host::VectorX::Zero(joint_count_);
  tau_ext_ = host::VectorX::Zero(joint_count_);
  q_ref_ = host::VectorX::Zero(joint_count_);
  qd_ref_ = host::VectorX::Zero(joint_count_);
  q_hold_ = host::VectorX::Zero(joint_count_);
  settle_offset_ = host::VectorX::Zero(joint_count_);
  arm_inertia_ = host::MatrixX::Zero(joint_count_, joint_count_);
  status_.joint_count = joint_count_;
  for (int i = 0; i < joint_count_; ++i) status_.joints[u(i)].can_node_id = node_of_joint_[u(i)];
}

protocol::HostEvent Coordinator::receive(const protocol::CanFrame& frame) {
  protocol::HostEvent event = protocol::HostEvent::none;
  if (link_.receive(frame, event) != protocol::DecodeStatus::ok) return protocol::HostEvent::none;
  return event;
}

void Coordinator::set_base_state(const host::VectorX& q_base, const host::VectorX& qd_base) {
  const int nb = model_.base_coordinates;
  if (q_base.size() != nb || qd_base.size() != nb) {
    throw CoordinatorError("set_base_state: the model has " + std::to_string(nb) +
                           " base coordinates, got " + std::to_string(q_base.size()) + " and " +
                           std::to_string(qd_base.size()));
  }
  for (int k = 0; k < nb; ++k) {
    if (!std::isfinite(q_base[k]) || !std::isfinite(qd_base[k])) {
      throw CoordinatorError("set_base_state: base coordinate " + std::to_string(k) +
                             " is not finite");
    }
  }
  q_full_.head(nb) = q_base;
  qd_full_.head(nb) = qd_base;
}

bool Coordinator::request_mode(HostMode mode) {
  if (mode == HostMode::safe_stop) {
    pending_mode_ = mode;
    mode_change_pending_ = true;
    return true;
  }
  if (status_.safe_stop && mode != HostMode::off) return false;
  if (mode == HostMode::replay && !replay_plan_) return false;
  pending_mode_ = mode;
  mode_change_pending_ = true;
  return true;
}

bool Coordinator::request_rearm() {
  if (!status_.safe_stop && status_.mode != HostMode::safe_stop) return false;
  if (status_.missing_joints > 0) return false;
  status_.safe_stop = false;
  status_.first_missing_joint = -1;
  status_.first_implausible_joint = -1;
  status_.first_implausible_reason = "";
  status_.first_stopped_joint = -1;
  rearm_grace_cycles_ = settings_.missing_after_cycles;
  confirmed_mode_.fill(false);
  queue_mode_command(protocol::ModeCommandKind::rearm, protocol::JointMode::off);
  status_.mode = HostMode::off;
  status_.requested_mode = HostMode::off;
  mode_change_pending_ = false;
  return true;
}

void Coordinator::set_replay_plan(teach::ReplayPlan plan) {
  if (plan.phases.empty()) throw CoordinatorError("set_replay_plan: the plan has no phases");
  if (plan.phases.front().joint_count() != joint_count_) {
    throw CoordinatorError("set_replay_plan: the plan has " +
                           std::to_string(plan.phases.front().joint_count()) +
                           " joints, the robot " + std::to_string(joint_count_));
  }
  replay_plan_ = std::move(plan);
}

void Coordinator::change_admittance(const host::AdmittanceSettings& settings) {
  try {
    admittance_.change_settings(settings);
  } catch (const std::invalid_argument& e) {
    throw CoordinatorError(std::string("admittance: ") + e.what());
  }
  settings_.admittance = settings;
}

bool Coordinator::replay_finished() const {
  return status_.mode == HostMode::replay && replay_plan_ &&
         replay_time_s_ >= replay_plan_->duration_s();
}

void Coordinator::queue_mode_command(protocol::ModeCommandKind kind, protocol::JointMode mode) {
  protocol::ModeCommand m;
  m.joint = 0;
  m.kind = kind;
  m.mode = mode;
  mode_command_ = m;
  mode_command_left_ = settings_.mode_command_repeats;
}

const char* Coordinator::implausible(int i, const protocol::JointState& s, double time_s,
                                     double& value) const {
  const JointStatus& js = status_.joints[u(i)];
  const host::JointLimits& l = model_.actuated(i).limits;
  const double q = s.q_rad.to_double();
  const double qd = s.qd_rad_s.to_double();
  // A board answers each Sync once: more states than Syncs is a second transmitter on the
  // joint's identifier (a spoofer, a misconfigured node id). state_excess_[i] is a leaky sum of
  // (states this cycle - 1): a late state and the next one together leave it near 1, a
  // transmitter adding one frame per cycle drives it to 10, a burst of three to 3.
  if (state_excess_[u(i)] > kPlausibleStateExcess) {
    value = state_excess_[u(i)];
    return "more states than Syncs sent (a second transmitter on its identifier)";
  }
  // The boards stop a joint at 1.5 x its velocity limit; twice the limit is no state of this
  // joint (20 rad/s where the model gives none).
  const double v_limit = std::isfinite(l.velocity_max_rad_s) && l.velocity_max_rad_s > 0
                             ? 2.0 * l.velocity_max_rad_s
                             : 20.0;
  if (std::abs(qd) > v_limit) {
    value = qd;
    return "velocity beyond twice the joint's limit";
  }
  if ((std::isfinite(l.position_min_rad) && q < l.position_min_rad - kPlausibleLimitMarginRad) ||
      (std::isfinite(l.position_max_rad) && q > l.position_max_rad + kPlausibleLimitMarginRad)) {
    value = q;
    return "position beyond the joint's limits";
  }
  if (!js.seen) return nullptr;
  // The step from the last accepted state: at most the larger of the two velocities (plus a
  // margin for the acceleration in between) over the time since, plus two cycles of latency.
  const double q_last = js.state.q_rad.to_double();
  const double qd_last = js.state.qd_rad_s.to_double();
  const double dt = std::max(time_s - accepted_at_s_[u(i)], 0.0) + 2.0 * settings_.cycle_s;
  const double allowed =
      (std::max(std::abs(qd), std::abs(qd_last)) + kPlausibleVelocityMarginRadS) * dt +
      kPlausibleStepRad;
  if (std::abs(q - q_last) > allowed) {
    value = q - q_last;
    return "position jump larger than its velocity allows";
  }
  return nullptr;
}

bool Coordinator::all_joints_seen() const {
  for (int i = 0; i < joint_count_; ++i) {
    if (!status_.joints[u(i)].seen) return false;
  }
  return true;
}

void Coordinator::keep_joints_in_safe_stop() {
  // Boards powered after the host (or reset) boot in mode off, zero current, while the arm is
  // in safe stop: its safe-stop command went out before they listened. Safe stop on the joint
  // holds gravity (the references keep coming), off lets an unbraked arm fall, so a joint that
  // answers in another mode while the arm is stopped is told safe stop again in the cycle that
  // first hears it, beside that cycle's references (repeated until confirmed; re-sent at most
  // every missing_after_cycles cycles, so a board that refuses is not flooded).
  if (safe_stop_resend_cooldown_ > 0) --safe_stop_resend_cooldown_;
  if (!status_.safe_stop || status_.mode != HostMode::safe_stop || safe_stop_resend_cooldown_ > 0)
    return;
  for (int i = 0; i < joint_count_; ++i) {
    const JointStatus& js = status_.joints[u(i)];
    if (js.seen && !js.missing && js.state.mode != protocol::JointMode::safe_stop) {
      queue_mode_command(protocol::ModeCommandKind::set_mode, protocol::JointMode::safe_stop);
      safe_stop_resend_cooldown_ = settings_.missing_after_cycles;
      return;
    }
  }
}

void Coordinator::update_ages(double time_s) {
  status_.missing_joints = 0;
  status_.reset_joints = 0;
  status_.disagreeing_joints = 0;
  status_.implausible_joints = 0;
  status_.faulted_joints = 0;
  int stopped = 0;
  for (int i = 0; i < joint_count_; ++i) {
    JointStatus& js = status_.joints[u(i)];
    const uint8_t node = node_of_joint_[u(i)];
    const uint32_t received = link_.states_received(node);
    js.states_received = received;
    bool rejected = false, accepted = false;
    // One Sync per cycle, one state per Sync: the excess decays by 10 % a cycle, and a joint
    // that is silent for a while does not bank credit for a burst (floor -2).
    const double new_states = static_cast<double>(received - received_at_last_cycle_[u(i)]);
    state_excess_[u(i)] = std::max(0.9 * state_excess_[u(i)] + (new_states - 1.0), -2.0);
    if (received != received_at_last_cycle_[u(i)]) {
      received_at_last_cycle_[u(i)] = received;
      // Nothing is computed from a state that fails its check (no reference, gravity term or
      // recording sample): the last accepted one stays, and the arm stops (below).
      const protocol::JointState& s = link_.state(node);
      double value = 0.0;
      if (const char* why = implausible(i, s, time_s, value)) {
        rejected = true;
        ++js.implausible_states;
        ++status_.implausible_states_total;
        if (status_.first_implausible_joint < 0) {
          status_.first_implausible_joint = i;
          status_.first_implausible_reason = why;
          status_.first_implausible_value = value;
        }
      } else {
        js.seen = true;
        js.cycles_since_state = 0;
        js.state = s;
        accepted_at_s_[u(i)] = time_s;
        accepted = true;
      }
    }
    if (!accepted && js.cycles_since_state < 1 << 30) ++js.cycles_since_state;
    // A joint never heard from counts as missing once the start-up grace (the same N cycles)
    // has passed.
    js.missing = js.cycles_since_state > settings_.missing_after_cycles;
    if (js.missing) {
      ++status_.missing_joints;
      if (status_.first_missing_joint < 0) status_.first_missing_joint = i;
    }
    if (js.seen && js.state.fault) ++status_.faulted_joints;
    // A joint that confirmed the arm's mode and then reports off has reset (a board that
    // rebooted comes up in off, at zero current, with whatever parameters it boots with): it
    // stops the arm like a joint in safe stop, and the arm is re-armed only by the user.
    const protocol::JointMode wanted = joint_mode_for(status_.mode);
    if (js.seen && !js.missing && js.state.mode == wanted) confirmed_mode_[u(i)] = true;
    const bool reset = js.seen && !js.missing && confirmed_mode_[u(i)] &&
                       wanted != protocol::JointMode::off &&
                       js.state.mode == protocol::JointMode::off;
    if (reset) ++status_.reset_joints;
    // A joint that keeps reporting another mode than the arm's once the mode command is done
    // (its repeats sent, the rearm's grace over) disagrees: a joint still active from a host
    // that died (a restarted ltpd finds it so while its watchdog is fed by the new host's
    // references), or one that refused the mode. The arm must not pretend: it stops.
    const bool settled = !mode_command_ && rearm_grace_cycles_ == 0;
    if (js.seen && !js.missing && settled && js.state.mode != wanted &&
        js.state.mode != protocol::JointMode::safe_stop) {
      ++disagree_cycles_[u(i)];
    } else {
      disagree_cycles_[u(i)] = 0;
    }
    const bool disagrees = disagree_cycles_[u(i)] > settings_.mode_command_repeats;
    if (disagrees) ++status_.disagreeing_joints;
    if (rejected) ++status_.implausible_joints;
    if ((js.seen && !js.missing &&
         (js.state.mode == protocol::JointMode::safe_stop || reset || disagrees)) ||
        rejected) {
      ++stopped;
      if (status_.first_stopped_joint < 0 && rearm_grace_cycles_ == 0 && !status_.safe_stop)
        status_.first_stopped_joint = i;
    }
  }
  status_.stopped_joints = stopped;
  if (rearm_grace_cycles_ > 0) --rearm_grace_cycles_;
}

void Coordinator::read_states() {
  const int nb = model_.base_coordinates;
  for (int i = 0; i < joint_count_; ++i) {
    const protocol::JointState& s = status_.joints[u(i)].state;
    q_meas_[i] = s.q_rad.to_double();
    qd_meas_[i] = s.qd_rad_s.to_double();
    tau_ext_[i] = s.tau_ext_nm.to_double();
    q_full_[nb + i] = q_meas_[i];
    qd_full_[nb + i] = qd_meas_[i];
  }
}

void Coordinator::enter_mode(HostMode mode, double time_s) {
  confirmed_mode_.fill(false);
  status_.mode = mode;
  status_.requested_mode = mode;
  settle_offset_.setZero();
  settle_sign_.fill(0);
  switch (mode) {
    case HostMode::active:
      // The references start at the measured state, so switching on moves nothing.
      admittance_.reset(q_meas_, qd_meas_);
      break;
    case HostMode::hold:
      q_hold_ = q_meas_;
      break;
    case HostMode::replay:
      replay_start_s_ = time_s;
      replay_time_s_ = 0.0;
      break;
    case HostMode::safe_stop:
      status_.safe_stop = true;
      break;
    default:
      break;
  }
  queue_mode_command(protocol::ModeCommandKind::set_mode, joint_mode_for(mode));
}

void Coordinator::apply_settle_offset() {
  const double step = settings_.settle_rate_per_s * settings_.cycle_s;
  for (int i = 0; i < joint_count_; ++i) {
    const std::size_t k = u(i);
    if (std::abs(qd_ref_[i]) >= settings_.settle_still_rad_s) {
      settle_sign_[k] = 0;  // moving: the offset is kept, a new settling starts at the next stop
    } else if (step > 0.0 && settle_sign_[k] != 2) {
      const double error_rad = q_ref_[i] - q_meas_[i];
      const int sign = error_rad > 0.0 ? 1 : -1;
      if (std::abs(error_rad) <= settings_.settle_deadband_rad) {
        // Inside the band: nothing to do (the offset stays).
      } else if (settle_sign_[k] != 0 && sign != settle_sign_[k]) {
        // It slipped past the target (a stiction joint breaks free and overshoots): settled.
        // Integrating on would only make it hunt around the target.
        settle_sign_[k] = 2;
      } else {
        settle_sign_[k] = static_cast<int8_t>(sign);
        settle_offset_[i] = std::clamp(settle_offset_[i] + step * error_rad,
                                       -settings_.settle_limit_rad, settings_.settle_limit_rad);
      }
    }
    // Never past a position limit: the joints fault there (their soft limits).
    const host::JointLimits& l = model_.actuated(i).limits;
    q_ref_[i] = std::clamp(q_ref_[i] + settle_offset_[i], l.position_min_rad, l.position_max_rad);
  }
}

void Coordinator::compute_references(double time_s) {
  const int nb = model_.base_coordinates;
  switch (status_.mode) {
    case HostMode::active: {
      if (nb > 0) {
        arm_inertia_ = data_.Hg.topLeftCorner(joint_count_, joint_count_);
      } else {
        arm_inertia_ = data_.M.topLeftCorner(joint_count_, joint_count_);
      }
      if (settings_.test_only_allow_unsafe_inertia)
        arm_inertia_ *= settings_.test_only_inertia_factor;
      const bool analysis =
          settings_.analysis_only_external_torque && analysis_tau_ext_.size() == joint_count_;
      admittance_.step(arm_inertia_, analysis ? analysis_tau_ext_ : tau_ext_, settings_.cycle_s,
                       &qd_meas_);
      q_ref_ = admittance_.position_ref_rad();
      qd_ref_ = admittance_.velocity_ref_rad_s();
      break;
    }
    case HostMode::hold:
      q_ref_ = q_hold_;
      qd_ref_.setZero();
      apply_settle_offset();
      break;
    case HostMode::replay: {
      replay_time_s_ = time_s - replay_start_s_;
      const teach::TrajectoryPoint p = replay_plan_->sample(replay_time_s_);
      for (int i = 0; i < joint_count_; ++i) {
        q_ref_[i] = p.q_rad[u(i)];
        qd_ref_[i] = p.qd_rad_s[u(i)];
      }
      apply_settle_offset();
      break;
    }
    case HostMode::off:
    case HostMode::passive:
    case HostMode::safe_stop:
      // No PD runs in these modes; the reference is the measured position so that a later
      // switch to a PD mode starts from where the arm is.
      q_ref_ = q_meas_;
      qd_ref_.setZero();
      break;
  }
}

void Coordinator::fill_references() {
  // Each value is sent at its joint's wire scale (CoordinatorSettings::wire_scales, the
  // boards' blocks). A value beyond the range of its signal at that scale is saturated by the
  // codec: it is counted here, and the first one named, never clipped silently.
  int clipped_values = 0;
  for (int i = 0; i < joint_count_; ++i) {
    const host::JointCycleTerms& t = data_.cycle[u(i)];
    const uint8_t node = node_of_joint_[u(i)];
    const protocol::WireScales& scales = scales_by_node_[u(node - 1)];
    protocol::JointReference& r = references_[u(node - 1)];
    r.q_ref_rad = wire(q_ref_[i]);
    r.qd_ref_rad_s = wire(qd_ref_[i]);
    r.gravity_torque_nm = wire(t.gravity_torque_nm);
    r.model_torque_nm = wire(t.model_torque_nm);
    // Rounded once, to the minifloat (from Q40), so the joint gets M_ii within its 0.098 %.
    r.inertia_kgm2 = std::isfinite(t.inertia_kgm2) && t.inertia_kgm2 > 0.0 && t.inertia_kgm2 < 1e6
                         ? protocol::inertia_from_code(
                               protocol::inertia_code_raw(
                                   std::llround(std::ldexp(t.inertia_kgm2, 40)), 40, scales),
                               scales)
                         : wire<26>(t.inertia_kgm2);
    r.coupled_momentum_nms = wire<24>(t.coupled_momentum_nms);
    const auto beyond = [](const protocol::SignalSpec& spec, double value) {
      return value > protocol::signal_max(spec) || value < protocol::signal_min(spec);
    };
    const struct {
      const char* signal;
      bool clipped;
    } sent[] = {
        {protocol::kRefQ.name, beyond(protocol::kRefQ, q_ref_[i])},
        {protocol::kRefQd.name, beyond(protocol::kRefQd, qd_ref_[i])},
        {protocol::kRefGravity.name,
         beyond(protocol::scaled_signal(protocol::kRefGravity, scales), t.gravity_torque_nm)},
        {protocol::kRefModelTorque.name,
         beyond(protocol::scaled_signal(protocol::kRefModelTorque, scales), t.model_torque_nm)},
        {protocol::kRefInertia.name, t.inertia_kgm2 < protocol::inertia_wire_min(scales) ||
                                         t.inertia_kgm2 > protocol::inertia_wire_max(scales)},
        {protocol::kRefCoupledMomentum.name,
         beyond(protocol::scaled_signal(protocol::kRefCoupledMomentum, scales),
                t.coupled_momentum_nms)}};
    for (const auto& s : sent) {
      if (s.clipped) {
        ++clipped_values;
        if (status_.first_clipped_joint < 0) {
          status_.first_clipped_joint = i;
          status_.first_clipped_signal = s.signal;
        }
      }
    }
  }
  status_.wire_clipped_values = clipped_values;
  status_.wire_clipped_total += static_cast<uint64_t>(clipped_values);
}

std::size_t Coordinator::cycle(double time_s, std::span<protocol::CanFrame> out) {
  if (out.size() < kMaxFramesPerCycle) {
    throw CoordinatorError("cycle: the output span holds " + std::to_string(out.size()) +
                           " frames, needs " + std::to_string(kMaxFramesPerCycle));
  }
  update_ages(time_s);
  read_states();
  const bool all_seen = all_joints_seen();

  // A joint that stopped by itself (its watchdog, a limit, a fault) stops the whole arm: the
  // others must not keep pushing against it. After a rearm the joints get a grace period to
  // report that they left safe stop.
  const bool joint_stopped = status_.stopped_joints > 0 && rearm_grace_cycles_ == 0;
  if ((status_.missing_joints > 0 || joint_stopped) && !status_.safe_stop) {
    enter_mode(HostMode::safe_stop, time_s);
    mode_change_pending_ = false;
  } else if (mode_change_pending_) {
    // A mode starts from the measured state (hold position, admittance references): it waits
    // until every joint has reported one, rather than start from zeros.
    if (all_seen || pending_mode_ == HostMode::off || pending_mode_ == HostMode::safe_stop) {
      enter_mode(pending_mode_, time_s);
      mode_change_pending_ = false;
    } else {
      status_.requested_mode = pending_mode_;
    }
  }

  keep_joints_in_safe_stop();

  host::cycle_terms(model_, data_, q_full_, qd_full_);
  compute_references(time_s);
  fill_references();

  std::size_t count = 0;
  // The mode command is repeated until every joint reports the mode (or the repeats run out).
  bool confirmed = true;
  const protocol::JointMode wanted = joint_mode_for(status_.mode);
  for (int i = 0; i < joint_count_; ++i) {
    confirmed = confirmed && status_.joints[u(i)].seen && status_.joints[u(i)].state.mode == wanted;
  }
  status_.mode_confirmed = confirmed;
  if (mode_command_ && mode_command_left_ > 0) {
    const bool rearm = mode_command_->kind == protocol::ModeCommandKind::rearm;
    if (!rearm && confirmed) {
      mode_command_.reset();
    } else {
      mode_command_->sequence =
          static_cast<uint8_t>(status_.cycles & 0xFF);  // the Sync that follows
      out[count++] = protocol::encode(settings_.profile, *mode_command_);
      if (--mode_command_left_ == 0 || rearm) mode_command_.reset();
    }
  }
  const uint8_t sequence = static_cast<uint8_t>(status_.cycles & 0xFF);
  protocol::Sync sync;
  sync.sequence = sequence;
  out[count++] = protocol::encode(settings_.profile, sync);
  // No references until every joint has reported a state: the gravity and model terms depend
  // on every joint's position, and a term computed from a joint never heard from (taken as 0)
  // is a lie a board would act on (the VM test, 19 Dec: boards that booted into safe stop took
  // the first reference's gravity term, computed at q = 0, and the shoulder fell from -0.6 to
  // -3.6 rad). Until then a board runs on its own: off, or safe stop with damping and no
  // gravity term.
  if (all_seen) {
    count += protocol::encode_references(settings_.profile, sequence, references_.data(),
                                         static_cast<uint8_t>(joint_count_), &out[count],
                                         scales_by_node_.data());
  }
  status_.sequence = sequence;
  ++status_.cycles;
  status_.decode_errors = link_.errors();
  return count;
}

}  // namespace ltp::coordinator
