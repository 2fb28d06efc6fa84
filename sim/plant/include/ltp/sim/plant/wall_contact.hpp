// A stiff wall: the half-space n . x < offset is solid. A point on a link that penetrates it
// by d = offset - n . p > 0 feels the penalty force F = n (k d - c n . v), never pulling (the
// plant drops a contact whose force would come out negative and solves the step again).
#pragma once

#include <optional>

#include <Eigen/Core>

#include "ltp/sim/plant/point_force.hpp"

namespace ltp::sim {

struct WallParameters {
  AttachmentPoint contact;
  Eigen::Vector3d normal = Eigen::Vector3d::UnitX();  // unit, pointing out of the wall
  double offset_m = 0.0;                              // the surface is n . x = offset
  double stiffness_n_m = 0.0;
  double damping_ns_m = 0.0;
};

// Throws std::invalid_argument naming the offending field (unit normal within 1e-9, finite,
// stiffness > 0, damping >= 0).
void validate(const WallParameters& parameters);

class WallContact {
 public:
  explicit WallContact(const WallParameters& parameters);
  double penetration_m(const Eigen::Vector3d& point_position_m) const;
  // The contact force over the next step, or nothing if the point is not in the wall.
  std::optional<LinearizedPointForce> linearize(double step_s,
                                                const Eigen::Vector3d& point_position_m) const;
  const WallParameters& parameters() const { return parameters_; }

 private:
  WallParameters parameters_;
};

}  // namespace ltp::sim
