// Which estimator of tau_ext a joint's board runs: one definition for the board's parameter
// block (joint::JointParameters::observer) and the host's robot model
// (host::ObserverDesign::kind), so that no layer maps one enum onto another.
#pragma once

#include <cstdint>

namespace ltp::joint {

enum class ObserverKind : uint32_t {
  kKalman = 0,         // seed 000: stationary Kalman filter on the generalized momentum
  kReactionForce = 1,  // seed 001: low-pass filter with pseudo-differentiator
};

}  // namespace ltp::joint
