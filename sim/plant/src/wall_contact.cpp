#include "ltp/sim/plant/wall_contact.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace ltp::sim {

void validate(const WallParameters& p) {
  if (!p.normal.allFinite() || std::abs(p.normal.norm() - 1.0) > 1e-9) {
    throw std::invalid_argument("wall.normal must be a finite unit vector");
  }
  if (!std::isfinite(p.offset_m)) {
    throw std::invalid_argument("wall.offset_m must be finite");
  }
  if (!(std::isfinite(p.stiffness_n_m) && p.stiffness_n_m > 0.0)) {
    throw std::invalid_argument("wall.stiffness_n_m = " + std::to_string(p.stiffness_n_m) +
                                ": must be finite and > 0");
  }
  if (!(std::isfinite(p.damping_ns_m) && p.damping_ns_m >= 0.0)) {
    throw std::invalid_argument("wall.damping_ns_m = " + std::to_string(p.damping_ns_m) +
                                ": must be finite and >= 0");
  }
  if (p.contact.link < 0 || !p.contact.point_in_link_m.allFinite()) {
    throw std::invalid_argument("wall: contact link must be >= 0 and its point finite");
  }
}

WallContact::WallContact(const WallParameters& parameters) : parameters_(parameters) {
  validate(parameters_);
}

double WallContact::penetration_m(const Eigen::Vector3d& point_position_m) const {
  return parameters_.offset_m - parameters_.normal.dot(point_position_m);
}

std::optional<LinearizedPointForce> WallContact::linearize(
    double step_s, const Eigen::Vector3d& point_position_m) const {
  const double depth_m = penetration_m(point_position_m);
  if (depth_m <= 0.0) return std::nullopt;
  const Eigen::Vector3d& n = parameters_.normal;
  LinearizedPointForce force;
  // d1 = d0 - h n . v:  n (k d0 - (c + h k) n . v).
  force.offset_n = parameters_.stiffness_n_m * depth_m * n;
  force.velocity_gain_ns_m =
      (parameters_.damping_ns_m + step_s * parameters_.stiffness_n_m) * (n * n.transpose());
  return force;
}

}  // namespace ltp::sim
