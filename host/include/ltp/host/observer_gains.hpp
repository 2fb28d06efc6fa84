// Observer gain design for the joints' estimators of tau_ext, and their conversion into the
// boards' fixed-point parameter block (firmware/joint/include/ltp/joint/parameters.hpp).
//
// Kalman observer (seed 000, eqs. 14-19, A_tau = 0). Per joint, the 2-state model
//
//   d/dt [p; tau] = [0 1; 0 0] [p; tau] + [1; 0] w + noise,   y = p + v
//
// (p the generalized momentum, tau the external torque, w the known input torque) with process
// noise intensity Q = diag(Q_p, Q_tau) and measurement noise intensity R. Seed 000 uses two
// noise levels, a larger Q_p at low speed (the friction model is least certain around zero
// velocity) and a smaller one above a velocity threshold; the board switches between the two
// gain sets by velocity (kalman_switch_velocity_rad_s).
//
// Continuous time: the stationary gain K = P C^T R^-1 with P from the algebraic Riccati
// equation A P + P A^T - P C^T R^-1 C P + Q = 0, solved numerically (stable invariant subspace
// of the Hamiltonian) and, for this 2-state case, in closed form:
//   k2 = sqrt(Q_tau / R),  k1 = sqrt(Q_p / R + 2 k2)
// (an observer with natural frequency sqrt(k2) and damping k1 / (2 sqrt(k2))).
//
// Discrete time at the board tick T: the exact discretization A_d = e^{AT} = [1 T; 0 1],
// B_d = [T; 0] (w held over the tick), Q_d = int_0^T e^{As} Q e^{A^T s} ds, R_d = R / T; the
// a-priori covariance P from the discrete Riccati equation (structure-preserving doubling), the
// filter gain K_f = P C^T (C P C^T + R_d)^-1 and the predictor gain L = A_d K_f. The board runs
// exactly that predictor,
//   e = p - p_hat;  p_hat += T (w + tau_hat) + T k1 e;  tau_hat += T k2 e
// (firmware/joint/include/ltp/joint/observers.hpp), so its gains are k = L / T, which tend to
// the continuous ones as T -> 0.
//
// Reaction force observer (seed 001): its only parameter, the low-pass cut-off g, comes from the
// model config per joint.
#pragma once

#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "ltp/host/model.hpp"
#include "ltp/joint/parameters.hpp"

namespace ltp::host {

using Matrix2 = Eigen::Matrix2d;
using Vector2 = Eigen::Vector2d;

class GainDesignError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct KalmanNoise {
  double process_noise = 1.0;       // Q_p [Nm^2 s]
  double torque_noise = 10.0;       // Q_tau [Nm^2 / s]
  double measurement_noise = 1e-4;  // R [(Nm s)^2 s]
};

struct KalmanGains {
  double k1_per_s = 0.0;                 // momentum innovation gain
  double k2_per_s2 = 0.0;                // torque innovation gain
  Matrix2 covariance = Matrix2::Zero();  // P (continuous) or the a-priori P (discrete)
  // Error dynamics: continuous eigenvalues of A - K C [1/s]; for a discrete design the
  // eigenvalues of A_d - L C mapped back by log(z) / T, so both compare directly.
  Eigen::Vector2cd poles_per_s = Eigen::Vector2cd::Zero();
};

// Throws GainDesignError naming the field if a noise intensity is not finite and > 0.
void check(const KalmanNoise& noise);

KalmanGains continuous_kalman_gains(const KalmanNoise& noise);               // numerical ARE
KalmanGains continuous_kalman_gains_closed_form(const KalmanNoise& noise);   // 2-state formula
KalmanGains discrete_kalman_gains(const KalmanNoise& noise, double tick_s);  // DARE at the tick

// Residuals of the Riccati equations for a solution (0 for an exact one), relative to |Q|.
double continuous_riccati_residual(const KalmanNoise& noise, const Matrix2& p);
double discrete_riccati_residual(const KalmanNoise& noise, double tick_s, const Matrix2& p);

// The design of one actuated joint.
struct JointObserverDesign {
  std::string joint;
  ObserverKind kind = ObserverKind::kKalman;
  double tick_s = 1e-3;
  double switch_velocity_rad_s = 0.0;
  // [0] low speed (Q_p = process_noise_still), [1] high speed (Q_p = process_noise_moving).
  KalmanNoise noise[2];
  KalmanGains continuous[2];
  KalmanGains discrete[2];
  double rfob_cutoff_rad_s = 0.0;
  // The observer is never designed faster than its input: the board's velocity estimate (the
  // momentum p = M qd is built from it) lags by about 1 / velocity_bandwidth. When the
  // config's torque_noise would put the natural frequency (Q_tau / R)^(1/4) above
  // velocity_bandwidth / kObserverBelowVelocityLoop, Q_tau is lowered to that frequency here.
  double velocity_bandwidth_rad_s = 0.0;
  double configured_natural_frequency_rad_s = 0.0;  // (Q_tau / R)^(1/4) of the config
  bool natural_frequency_capped = false;
};

// How far below the velocity estimate's bandwidth the observer's natural frequency stays.
// Measured (docs/results.md, "A faster observer"): with 1 kHz boards (velocity loop 250 rad/s)
// a 71 rad/s observer (ratio 3.5) read a worst error / true of 0.82 against 0.46 at 50 rad/s
// (ratio 5); with 4 kHz boards (1000 rad/s) 71 rad/s is the better of the two.
inline constexpr double kObserverBelowVelocityLoop = 5.0;

// Every actuated joint of the model, at its board tick (the config's board_tick_s, or tick_s
// when given: the tick the boards really run). Throws GainDesignError naming the joint and
// field for an unusable design.
// velocity_bandwidth_rad_s: the boards' velocity estimator (default: the config's board
// section, or default_velocity_bandwidth_rad_s of the tick).
std::vector<JointObserverDesign> design_observers(
    const Model& model, std::optional<double> tick_s = std::nullopt,
    std::optional<double> velocity_bandwidth_rad_s = std::nullopt);
// The same for one actuated joint.
JointObserverDesign design_observer(const Model& model, int joint,
                                    std::optional<double> tick_s = std::nullopt,
                                    std::optional<double> velocity_bandwidth_rad_s = std::nullopt);

// The observer fields of a joint's parameter block from a design: tick_rate_hz (1 / tick),
// observer, the four Kalman gains (the discrete design, which is what the board runs),
// kalman_switch_velocity_rad_s and rfob_cutoff_rad_s; every other field is taken from `base`.
// The block is then validated with the firmware's own joint::validate(). Throws
// GainDesignError naming the joint and the field if a value does not fit its fixed-point
// format or the firmware's range.
joint::JointParameters to_joint_parameters(const JointObserverDesign& design,
                                           const joint::JointParameters& base = {});

}  // namespace ltp::host
