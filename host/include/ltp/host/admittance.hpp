// Joint-space admittance of seed 000, eq. (5): the estimated external torques drive a virtual
// mechanical system whose motion becomes the joints' position and velocity references,
//
//   Mtilde qdd_ref + Dtilde qd_ref = tau_ext_hat + tau_constraint,   Mtilde = alpha M(q)
//
// with alpha >= 0.5 (the paper chose the desired inertia "higher than half of the mechanical
// one" to avoid instability) and Dtilde diagonal. Each host cycle solves for qdd_ref, limits it,
// and integrates it into (q_ref, qd_ref). On top of eq. (5):
//   - acceleration limit: qdd_ref is scaled down as a whole (its direction, i.e. the motion the
//     operator's push asks for through the coupled inertia, is kept) until every joint is within
//     its limit;
//   - velocity limit: each joint's qd_ref is clamped to its own limit;
//   - virtual walls: inside wall_width_rad of a finite position limit a spring torque of
//     wall_stiffness_nm_per_rad per rad of penetration pushes the joint back; q_ref never leaves
//     [min, max] (at a limit the velocity into the limit is cut);
//   - locked joints: a locked joint's reference stands still; the others move with the locked
//     ones rigid (the free sub-block of Mtilde, i.e. the physics of a braked joint);
//   - settings changes are validated, then ramped linearly over ramp_time_s (alpha, damping,
//     limits, walls), and a joint being locked has its velocity limit ramped to zero before it is
//     held, so no reference jumps.
//
// Integration: the velocity step is implicit in the damping and the wall springs (backward
// Euler: stable for any dt, also for wrist joints whose inertia is a thousandth of the base's),
// then the position with the new velocity (semi-implicit Euler).
//
// step() allocates nothing (every vector and matrix has the fixed capacity of kMaxCoordinates
// and the Cholesky factor is a member); a test runs it under Eigen's malloc guard.
#pragma once

#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include "ltp/host/dynamics.hpp"
#include "ltp/host/grip_damping.hpp"
#include "ltp/host/model.hpp"

namespace ltp::host {

struct AdmittanceSettings {
  double inertia_scale = 1.0;                 // alpha in Mtilde = alpha M(q); < 0.5 is rejected
  Eigen::VectorXd damping_nms_per_rad;        // Dtilde diagonal (size n), >= 0
  Eigen::VectorXd velocity_limit_rad_s;       // > 0 per joint (size n)
  Eigen::VectorXd acceleration_limit_rad_s2;  // > 0 per joint (size n)
  // Per joint (size n, or empty: none), >= 0. Not in eq. (5): an estimate of tau_ext within
  // +-deadband drives nothing, a larger one only by its excess. At rest the estimate is not
  // zero (sensor noise, friction residuals, model error: about +-0.4 Nm on the YuMi's base
  // joints in the simulator), and with eq. (5) alone a released arm wanders by it (0.15 rad in
  // 18 s seen); a deadband just above that noise keeps it still. The price: the operator must
  // push harder than the deadband to start a joint. defaults_for() sets none (the paper's law).
  Eigen::VectorXd torque_deadband_nm;
  // Virtual constraints. Repelling walls act inside wall_width_rad of every finite position
  // limit of the model (0 width: no spring, only the hard stop at the limit).
  double wall_width_rad = 0.1;
  double wall_stiffness_nm_per_rad = 50.0;
  std::vector<bool> locked;  // size n, or empty: no joint locked
  double ramp_time_s = 0.5;  // parameter changes are ramped over this time (0: at once)
  // Which velocity Dtilde damps. false (the default): the reference's own qd_ref, stepped
  // implicitly (a released reference decays whatever the arm does). true: eq. (5) as seed 000
  // writes it, Dtilde qd with qd the measured velocity (step() then needs it); the matrix keeps
  // the dt Dtilde term, so the step is eq. (5) with Mtilde + dt Dtilde as its inertia. The
  // measured comparison of the two is in docs/results.md (fig6).
  bool damp_measured_velocity = false;
  // Dtilde raised while the estimate rings in the grip mode's band (host/grip_damping.hpp);
  // max_factor 1: off. Not ramped: its own attack and release are its ramp.
  GripDampingSettings grip_damping;

  // Settings that fit a model: alpha = 1, 2 Nm s/rad of damping, half of each joint's velocity
  // limit (1 rad/s where the model has none), 5 rad/s^2, walls 0.1 rad wide at 50 Nm/rad, no
  // deadband, grip damping up to kDefaultGripDampingMaxFactor.
  static AdmittanceSettings defaults_for(const Model& model);
};

// Throws std::invalid_argument naming the field and the reason if s does not fit a model with
// joints actuated joints.
void validate(const AdmittanceSettings& s, int joints);

class AdmittanceController {
 public:
  // n = model.actuated_joints(); the position limits come from the model's joints.
  AdmittanceController(
      const Model& model,
      const AdmittanceSettings& s);  // throws std::invalid_argument naming the bad field

  // Refs start at the measured state (and any running ramp completes at once). Throws
  // std::invalid_argument on a size mismatch or non-finite value, changing nothing.
  void reset(const VectorX& q_rad, const VectorX& qd_rad_s);

  // One host cycle: qdd_ref = (Mtilde + dt Dtilde + dt^2 K_wall)^-1 (tau_ext_hat - Dtilde qd_ref
  // + constraint torques), i.e. eq. (5) stepped implicitly in the damping and walls, limited,
  // integrated into q_ref, qd_ref over dt. `inertia` is M(q) of the actuated joints
  // (the caller has it; H_g for a floating base). Throws std::invalid_argument, changing
  // nothing, on wrong sizes, non-finite input, dt <= 0, an inertia whose diagonal is not
  // positive, or one for which Mtilde + dt Dtilde is not positive definite.
  // measured_qd_rad_s: the joints' measured velocities, used (and required) only with
  // damp_measured_velocity.
  void step(const MatrixX& inertia, const VectorX& tau_ext_hat_nm, double dt_s,
            const VectorX* measured_qd_rad_s = nullptr);

  // Validated (throws std::invalid_argument, changing nothing), then ramped from the values in
  // effect now over s.ramp_time_s.
  void change_settings(const AdmittanceSettings& s);

  const VectorX& position_ref_rad() const { return q_ref_; }
  const VectorX& velocity_ref_rad_s() const { return qd_ref_; }
  const VectorX& acceleration_ref_rad_s2() const { return qdd_ref_; }
  // The virtual walls' torque of the last step.
  const VectorX& constraint_torque_nm() const { return tau_constraint_; }
  // The parameters in effect in the last step (ramped).
  double effective_inertia_scale() const { return alpha_; }
  // Dtilde of the last step: the ramped setting times the grip damping's factor.
  const VectorX& effective_damping_nms_per_rad() const { return damping_used_; }
  double grip_damping_factor() const { return grip_.factor(); }
  double grip_ringing_ratio() const { return grip_.ringing_ratio(); }
  const VectorX& effective_velocity_limit_rad_s() const { return velocity_limit_; }
  // 0 while nothing ramps, else the fraction of the ramp still to go.
  double ramp_remaining() const { return 1.0 - ramp_progress_; }
  bool is_locked(int joint) const;  // fully locked (held), not merely ramping down
  int joints() const { return n_; }

 private:
  // One set of ramped parameters (fixed capacity: copied and blended without allocation).
  struct Parameters {
    double alpha = 1.0;
    VectorX damping, velocity_limit, acceleration_limit, deadband;
    double wall_width = 0.0, wall_stiffness = 0.0;
    VectorX lock;  // 0 free .. 1 locked (blended: the velocity limit is scaled by 1 - lock)
  };
  Parameters to_parameters(const AdmittanceSettings& s) const;
  void blend(double progress);

  int n_ = 0;
  VectorX position_min_, position_max_;
  Parameters from_, to_;
  double ramp_time_s_ = 0.0;
  double ramp_progress_ = 1.0;  // 1: at to_

  // In effect (blended).
  bool damp_measured_ = false;
  double alpha_ = 1.0;
  VectorX damping_, velocity_limit_, acceleration_limit_, deadband_, lock_;
  double wall_width_ = 0.0, wall_stiffness_ = 0.0;

  GripDamping grip_;
  VectorX damping_used_;  // damping_ x the grip factor
  VectorX q_ref_, qd_ref_, qdd_ref_, tau_constraint_, rhs_;
  VectorX wall_rate_;    // per joint: the wall's spring rate this step (0 outside the walls)
  VectorX tau_driving_;  // tau_ext_hat after the deadband
  MatrixX inertia_tilde_;
  Eigen::LLT<MatrixX> llt_;
};

}  // namespace ltp::host
