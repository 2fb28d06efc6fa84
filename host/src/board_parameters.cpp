#include "ltp/host/board_parameters.hpp"

#include "ltp/host/dynamics.hpp"
#include "ltp/host/observer_gains.hpp"

#include <algorithm>
#include <cmath>

namespace ltp::host {
namespace {

template <int F>
fx::Q<F> q(double v) {
  return fx::Q<F>::from_double_saturating(v);
}

double finite_or(double v, double fallback) {
  return std::isfinite(v) ? v : fallback;
}

}  // namespace

VectorX sizing_posture_rad(const Model& model) {
  VectorX q = VectorX::Zero(model.actuated_joints());
  const std::vector<double>& given = model.board.sizing_posture_rad;
  if (static_cast<int>(given.size()) == model.actuated_joints()) {
    for (int j = 0; j < model.actuated_joints(); ++j) q[j] = given[static_cast<std::size_t>(j)];
    return q;
  }
  for (int j = 0; j < model.actuated_joints(); ++j) {
    const JointLimits& l = model.actuated(j).limits;
    if (std::isfinite(l.position_min_rad) && q[j] < l.position_min_rad) q[j] = l.position_min_rad;
    if (std::isfinite(l.position_max_rad) && q[j] > l.position_max_rad) q[j] = l.position_max_rad;
  }
  return q;
}

protocol::WireScales wire_scales_for(double torque_limit_nm, double inertia_kgm2) {
  const auto exponent = [](double v, int lo, int hi) {
    // floor(log2(v)): the largest power of two at or below v.
    const int e = std::isfinite(v) && v > 0.0 ? static_cast<int>(std::floor(std::log2(v))) : lo;
    return static_cast<int8_t>(std::clamp(e, lo, hi));
  };
  protocol::WireScales w;
  w.torque_lsb_exponent = exponent(torque_limit_nm / 4000.0, protocol::kTorqueLsbExponentMin,
                                   protocol::kTorqueLsbExponentMax);
  w.momentum_lsb_exponent = exponent(inertia_kgm2 * 1e-3, protocol::kMomentumLsbExponentMin,
                                     protocol::kMomentumLsbExponentMax);
  // M_ii in octave 3 or 4 of 0..7: 3 octaves of room below (a joint whose inertia falls as the
  // arm folds), 4 above.
  w.inertia_min_exponent = static_cast<int8_t>(std::clamp(exponent(inertia_kgm2, -100, 100) - 3,
                                                          int{protocol::kInertiaMinExponentMin},
                                                          int{protocol::kInertiaMinExponentMax}));
  return w;
}

double wire_inertia_at_sizing_posture(const Model& model, int joint) {
  Data data(model);
  VectorX q = VectorX::Zero(model.coordinates());
  q.tail(model.actuated_joints()) = sizing_posture_rad(model);
  forward_kinematics(model, data, q);
  mass_matrix(model, data);
  const int c = model.base_coordinates + joint;
  return data.M(c, c);
}

std::vector<protocol::WireScales> designed_wire_scales(const Model& model) {
  std::vector<protocol::WireScales> out;
  for (int j = 0; j < model.actuated_joints(); ++j) {
    const DriveHardware d = drive_hardware_from_config(model, j);
    out.push_back(wire_scales_for(d.torque_constant_nm_a * d.gear_ratio * d.current_limit_a,
                                  wire_inertia_at_sizing_posture(model, j)));
  }
  return out;
}

DriveHardware drive_hardware_from_config(const Model& model, int index) {
  const Joint& hj = model.actuated(index);
  const std::string where = "joint " + std::to_string(index) + " (" + hj.name + ")";
  const ActuatorConfig& a = hj.actuator;
  if (!a.current_limit_a)
    throw BoardParameterError(where +
                              ": the robot config gives no current_limit_a (the drive's limit)");
  if (!a.encoder_counts_per_rev) {
    throw BoardParameterError(
        where + ": the robot config gives no encoder_counts_per_rev (counts per joint turn)");
  }
  DriveHardware d;
  d.torque_constant_nm_a = a.torque_constant_nm_per_a;
  d.gear_ratio = a.gear_ratio;
  d.current_limit_a = *a.current_limit_a;
  d.rotor_inertia_kgm2 = a.rotor_inertia_kgm2;
  d.encoder_counts_per_rev = *a.encoder_counts_per_rev;
  return d;
}

joint::JointParameters board_parameters(const Model& model, int index, const DriveHardware& drive,
                                        double inertia_kgm2, const BoardTuning& tuning) {
  const Joint& hj = model.actuated(index);
  const std::string where = "joint " + std::to_string(index) + " (" + hj.name + ")";
  joint::JointParameters p;  // defaults for whatever is not set here
  p.tick_rate_hz = tuning.tick_rate_hz;
  p.velocity_bandwidth_rad_s = q<16>(tuning.velocity_bandwidth_rad_s.value_or(
      default_velocity_bandwidth_rad_s(tuning.tick_rate_hz)));
  const int64_t cpr = drive.encoder_counts_per_rev;
  if (cpr < 16 || cpr > (int64_t{1} << 26)) {
    throw BoardParameterError(where + ": encoder.counts_per_turn " + std::to_string(cpr) +
                              " is outside what the board takes (16 .. 2^26)");
  }
  p.encoder_counts_per_rev = static_cast<uint32_t>(cpr);
  p.encoder_zero_counts = 0;
  const DriveHardware& m = drive;
  p.torque_constant_nm_a = q<24>(m.torque_constant_nm_a);
  p.gear_ratio = q<16>(m.gear_ratio);
  p.current_limit_a = q<16>(m.current_limit_a);
  p.current_fault_a = q<16>(1.5 * m.current_limit_a);
  const double torque_limit_nm = m.torque_constant_nm_a * m.gear_ratio * m.current_limit_a;
  p.torque_limit_nm = q<16>(torque_limit_nm);
  p.velocity_limit_rad_s =
      q<20>(std::min(finite_or(hj.limits.velocity_max_rad_s, 6.0) * 1.5, 99.0));
  p.position_min_rad = q<24>(std::max(finite_or(hj.limits.position_min_rad, -99.0), -99.0));
  p.position_max_rad = q<24>(std::min(finite_or(hj.limits.position_max_rad, 99.0), 99.0));

  const FrictionModel& f = hj.actuator.friction;
  switch (f.kind) {
    case FrictionModel::Kind::two_sigmoid:
      p.friction_model = joint::FrictionModel::kTwoSigmoid;
      p.sigmoid_coulomb_min_nm = q<16>(f.coulomb_min_nm);
      p.sigmoid_coulomb_max_nm = q<16>(f.coulomb_max_nm);
      p.sigmoid_slope_s_rad = q<16>(f.sigmoid_slope_s_rad);
      p.sigmoid_width_rad_s = q<20>(f.sigmoid_offset_rad_s);
      p.sigmoid_viscous_nms_rad = q<24>(f.viscous_nm_s_rad);
      break;
    case FrictionModel::Kind::coulomb_viscous:
      p.friction_model = joint::FrictionModel::kCoulombViscous;
      p.coulomb_nm = q<16>(f.coulomb_nm);
      p.coulomb_linear_zone_rad_s = q<20>(f.linear_zone_rad_s);
      p.viscous_nms_rad = q<24>(f.viscous_nm_s_rad);
      break;
    case FrictionModel::Kind::none:
      p.friction_model = joint::FrictionModel::kNone;
      break;
    case FrictionModel::Kind::gaz_sigmoid:
      throw BoardParameterError(where + ": friction model gaz_sigmoid has no board implementation");
  }
  if (f.presliding) {
    p.friction_dynamics = joint::FrictionDynamics::kPresliding;
    p.presliding_stiffness_nm_rad = q<8>(f.presliding->stiffness_nm_rad);
    p.stiction_excess_nm = q<16>(f.presliding->breakaway_nm - f.sliding_half_band_nm());
    p.stribeck_velocity_rad_s = q<20>(f.presliding->stribeck_velocity_rad_s);
  }
  p.friction_feedforward_fraction = q<30>(tuning.friction_feedforward_fraction);
  p.dither_fraction = q<30>(tuning.dither_fraction);
  p.motion_on_velocity_rad_s = q<20>(hj.actuator.observer.moving_threshold_rad_s);
  p.motion_off_velocity_rad_s = q<20>(0.5 * hj.actuator.observer.moving_threshold_rad_s);

  const double inertia = inertia_kgm2 + m.gear_ratio * m.gear_ratio * m.rotor_inertia_kgm2;
  const double w = tuning.pd_bandwidth_rad_s;
  if (tuning.kp_nm_rad.has_value() != tuning.kd_nms_rad.has_value()) {
    throw BoardParameterError(where + ": explicit PD gains need both kp_nm_rad and kd_nms_rad");
  }
  if (tuning.kp_nm_rad) {
    if (!(std::isfinite(*tuning.kp_nm_rad) && *tuning.kp_nm_rad >= 0.0 &&
          std::isfinite(*tuning.kd_nms_rad) && *tuning.kd_nms_rad >= 0.0)) {
      throw BoardParameterError(where + ": explicit PD gains must be finite and >= 0");
    }
    p.kp_nm_rad = q<16>(*tuning.kp_nm_rad);
    p.kd_nms_rad = q<16>(*tuning.kd_nms_rad);
  } else {
    p.kp_nm_rad = q<16>(inertia * w * w);
    p.kd_nms_rad = q<16>(2.0 * tuning.pd_damping_ratio * w * inertia);
  }
  p.safe_stop_torque_limit_nm = p.torque_limit_nm;
  // The wire's scales for this joint, at the config's sizing posture (not the posture this
  // block is sized at: the scales must not change when the blocks are re-sized).
  const protocol::WireScales scales =
      wire_scales_for(torque_limit_nm, wire_inertia_at_sizing_posture(model, index));
  p.wire_torque_lsb_exponent = scales.torque_lsb_exponent;
  p.wire_momentum_lsb_exponent = scales.momentum_lsb_exponent;
  p.wire_inertia_min_exponent = scales.inertia_min_exponent;
  // The observer as the host designs it from the config's noise levels (Riccati, discrete, at
  // the tick this board runs, no faster than its velocity estimate allows): gains, switch
  // velocity, kind, cut-off.
  try {
    p = to_joint_parameters(
        design_observer(model, index, 1.0 / static_cast<double>(tuning.tick_rate_hz),
                        p.velocity_bandwidth_rad_s.to_double()),
        p);
  } catch (const GainDesignError& e) {
    throw BoardParameterError(where + ": observer design: " + e.what());
  }
  p.safe_stop_damping_nms_rad = q<16>(std::max(1.0, 20.0 * inertia));
  if (!(std::isfinite(tuning.watchdog_timeout_ms) && tuning.watchdog_timeout_ms >= 1.0 &&
        tuning.watchdog_timeout_ms <= 1000.0)) {
    throw BoardParameterError(where +
                              ": board watchdog_ms must be in 1..1000 (what the firmware takes)");
  }
  p.watchdog_timeout_us = static_cast<uint32_t>(std::lround(tuning.watchdog_timeout_ms * 1000.0));

  const joint::ParameterError e = joint::validate(p);
  if (e != joint::ParameterError::kOk) {
    throw BoardParameterError(where + ": the board rejects its parameter block at field '" +
                              joint::parameter_error_name(e) + "'");
  }
  return p;
}

}  // namespace ltp::host
