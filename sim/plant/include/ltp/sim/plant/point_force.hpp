// A force applied at a point on a link (the operator's hand, a wall contact), in the form the
// plant's step solves: affine in the point's end-of-step velocity,
//   F = offset_n - velocity_gain_ns_m * v_point.
// A spring k and damper c contribute velocity_gain = c + h k (the spring's stretch over the
// step is h v_point): taking them implicitly keeps stiff contacts stable at the plant step.
#pragma once

#include <Eigen/Core>

namespace ltp::sim {

struct AttachmentPoint {
  int link = 0;
  Eigen::Vector3d point_in_link_m = Eigen::Vector3d::Zero();
};

struct LinearizedPointForce {
  Eigen::Vector3d offset_n = Eigen::Vector3d::Zero();
  Eigen::Matrix3d velocity_gain_ns_m = Eigen::Matrix3d::Zero();
};

}  // namespace ltp::sim
