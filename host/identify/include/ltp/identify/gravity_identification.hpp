// Gravity and payload identification (issue 15, `identify gravity`): the arm passes through a
// set of postures, sweeping slowly through each one in both directions, while its boards'
// observers run with no friction model; the payload at the flange is fitted to what they
// estimate. Independent of what runs the experiment (ltp-sim, or ltpd: `ltp identify gravity`;
// docs/identification.md). The plan itself: gravity_plan.hpp.
//
// Why the sweeps, not holds: held still, a joint's static friction takes any torque up to its
// breakaway, so what the motors hold says little about gravity. Sliding through the posture at
// the same speed up and down, the friction flips sign and the mean of the two legs cancels it
// (exactly for a friction that is odd in the velocity, as the plant's LuGre and seed 000's
// model are), leaving the gravity the host's model does not know: the payload's.
//
// The fit. A point mass m at c (the flange frame) held against gravity g needs the joint
// torques Delta G = -J_c^T m g, with J_c the Jacobian of the point c. The boards' observers,
// given the host's gravity without the payload, see it as an external torque: tau_hat =
// -Delta G (seed 000 eq. (8)-(11), no hand on the arm) = m J_v^T g + J_w^T ((R m c) x g)
// = A(q) [m, m c], linear in the four unknowns (J_v, J_w the flange's Jacobian rows, R its
// rotation). Least squares over every posture and joint; c = (m c) / m.
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "ltp/host/dynamics.hpp"
#include "ltp/host/model.hpp"
#include "ltp/identify/gravity_plan.hpp"
#include "ltp/teach/demonstration.hpp"

namespace ltp::identify {

struct GravityPlan {
  // Joint positions of the experiment's waypoints (the first is the start) and their times.
  std::vector<double> waypoint_times_s;
  std::vector<host::VectorX> waypoint_positions_rad;
  std::vector<host::VectorX> postures_rad;
  // For posture k: the middle of its up leg and of its down leg (plan time). The samples
  // within window_s / 2 of each are averaged.
  std::vector<double> up_leg_middle_s;
  std::vector<double> down_leg_middle_s;
  double window_s = 0.0;
  double duration_s = 0.0;
};

// plan_gravity_postures with the model's limits (gravity_plan.hpp), in Eigen vectors. Throws
// GravityIdentificationError when a joint's range cannot hold a sweep (names it).
GravityPlan plan_gravity(const host::Model& model, const host::VectorX& start_rad,
                         const GravityPlanSettings& settings);
// The same conversion for a plan rebuilt from ltpd's answer.
GravityPlan to_gravity_plan(const GravityPostures& postures);

struct GravitySample {
  double time_s = 0.0;         // plan time
  host::VectorX position_rad;  // measured
  host::VectorX external_nm;   // the boards' tau_hat
};

// The samples of what ltpd recorded during `identify gravity` (the plan's time, every joint's
// position and estimate of tau_ext). Throws GravityIdentificationError when the recording's
// joint count is not the robot's.
std::vector<GravitySample> gravity_samples(const teach::Demonstration& recording, int joints);

struct PayloadFit {
  double mass_kg = 0.0;
  host::Vector3 com_m = host::Vector3::Zero();  // in the frame given to fit_payload
  double mass_std_kg = 0.0;                     // one sigma, from the fit's residual
  // Whether the residual says a payload is there: the mass is at least 3 sigma and 10 g.
  bool payload_found = false;
  double residual_before_rms_nm = 0.0;  // tau_hat over every posture and joint, no payload
  double residual_after_rms_nm = 0.0;   // what the fitted payload leaves of it
  int postures_used = 0;
};

// Throws GravityIdentificationError when a posture has no samples in one of its legs or the
// postures do not determine the four unknowns.
PayloadFit fit_payload(const host::Model& model, int frame, const GravityPlan& plan,
                       const std::vector<GravitySample>& samples);

}  // namespace ltp::identify
