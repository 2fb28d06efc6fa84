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

// configured: the joint's friction in the config (which keys its line has). sample_period_s:
// the samples' spacing (the host cycle), for the uncertainty levels' correlation time.
FrictionAnalysis analyse_friction(const JointPlan& plan, const std::vector<Sample>& samples,
                                  const ExperimentSettings& settings,
                                  const host::ActuatorConfig& configured, double sample_period_s);

}  // namespace ltp::identify
