#include "ltp/identify/friction_analysis.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace ltp::identify {

FrictionAnalysis analyse_friction(const JointPlan& plan, const std::vector<Sample>& samples,
                                  const ExperimentSettings& settings,
                                  const host::ActuatorConfig& configured, double sample_period_s) {
  FrictionAnalysis a;
  a.points = friction_points(plan, samples, settings, &a.stick_slip_moves);
  a.breakaway = breakaway_from_rest(plan, samples);
  a.breakaway_nm = a.breakaway.positive_moves && a.breakaway.negative_moves
                       ? 0.5 * (a.breakaway.positive_nm + a.breakaway.negative_nm)
                       : std::numeric_limits<double>::quiet_NaN();
  try {
    a.fit = fit_joint(a.points);
  } catch (const IdentificationError& e) {
    a.not_identified = e.what();
    return a;
  }
  const JointFrictionFit& fit = *a.fit;
  a.levels = uncertainty_levels(plan, samples, fit, settings,
                                configured.observer.moving_threshold_rad_s, sample_period_s);
  const host::FrictionModel& f = configured.friction;
  if (f.kind == host::FrictionModel::Kind::two_sigmoid) {
    a.update.coulomb_min_nm = fit.coulomb_min_nm;
    a.update.coulomb_max_nm = fit.coulomb_max_nm;
    a.update.viscous_nm_s_rad = fit.viscous_nms_rad;
  } else if (f.kind == host::FrictionModel::Kind::coulomb_viscous) {
    a.update.coulomb_nm = fit.coulomb_nm;
    a.update.viscous_nm_s_rad = fit.viscous_nms_rad;
  }
  if (f.presliding) {
    if (std::isfinite(a.breakaway_nm)) a.update.breakaway_nm = a.breakaway_nm;
    // The Stribeck velocity only where the sliding points reach into its zone and the fit's
    // excess over the sliding level agrees with the breakaway measured from rest (at least
    // half of it): a joint that stuck at the slow speeds has a fitted "zone" that is only
    // curvature in the noise (the YuMi wrists: 0.17 rad/s, excess 0.005 Nm against 0.13), and
    // keeps the config's.
    double slowest_point = std::numeric_limits<double>::infinity();
    for (const FrictionPoint& p : a.points)
      slowest_point = std::min(slowest_point, std::abs(p.velocity_rad_s));
    const double fitted_excess = fit.breakaway_nm - fit.coulomb_nm,
                 measured_excess = a.breakaway_nm - fit.coulomb_nm;
    if (slowest_point < fit.stribeck_velocity_rad_s && std::isfinite(measured_excess) &&
        fitted_excess >= 0.5 * measured_excess) {
      a.update.stribeck_velocity_rad_s = fit.stribeck_velocity_rad_s;
    }
  }
  return a;
}

}  // namespace ltp::identify
