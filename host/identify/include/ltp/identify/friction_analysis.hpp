// One joint's friction identification from what it measured, whoever ran it (ltp-sim's
// scenario, or `ltp identify friction` on what ltpd recorded): the points, the fits, the
// breakaway, the uncertainty levels and what of them goes into the robot config. One
// implementation, so that the simulation's figures are the client's.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "ltp/host/model.hpp"
#include "ltp/identify/config_update.hpp"
#include "ltp/identify/friction_identification.hpp"
#include "ltp/teach/demonstration.hpp"

namespace ltp::identify {

struct FrictionAnalysis {
  std::vector<FrictionPoint> points;
  int stick_slip_moves = 0;
  Breakaway breakaway;
  double breakaway_nm = 0.0;            // mean of both directions; NaN unless both broke away
  std::optional<JointFrictionFit> fit;  // none: not identified (not_identified says why)
  std::string not_identified;
  UncertaintyLevels levels;
  FrictionUpdate update;  // what goes into the config (empty without a fit)
};

// The plan's samples from what ltpd recorded while it ran it ("identification.ltpdemo": the
// plan's time, each joint's position, velocity and estimate of tau_ext), the boards on their
// designed block, the joint's board configured as `board` (DesignedBlockSampler). Samples
// outside the plan's time are dropped.
//
// The gravity term a board uses is the host's, computed from a state one host cycle old and
// applied for the next cycle: on average gravity_lag_s = 1.5 host cycles behind the joint. At
// constant velocity v that is an error of v * gravity_lag_s * dG_j/dq_j in the board's
// estimate, odd in v like the friction: without a correction it reads as viscous friction
// (YuMi joint 2 at -0.6 rad, 100 Hz host: -16 % of the viscous coefficient). With a model
// (the robot config's) the samples are corrected for it; nullptr: not corrected.
std::vector<Sample> friction_samples(const JointPlan& plan, const teach::Demonstration& recording,
                                     const host::ActuatorConfig& board,
                                     const host::Model* model = nullptr,
                                     double gravity_lag_s = 0.0);

// configured: the joint's friction in the config (which keys its line has). sample_period_s:
// the samples' spacing (the host cycle), for the uncertainty levels' correlation time.
FrictionAnalysis analyse_friction(const JointPlan& plan, const std::vector<Sample>& samples,
                                  const ExperimentSettings& settings,
                                  const host::ActuatorConfig& configured, double sample_period_s);

}  // namespace ltp::identify
