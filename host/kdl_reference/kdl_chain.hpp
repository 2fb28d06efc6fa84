// Orocos KDL chain of a fixed-base Model, from the root to a frame: the independent reference
// the tests and the benchmark compare the dynamics against. Test-only dependency (KDL is not
// linked into ltp_host).
#pragma once

#include <kdl/chain.hpp>

#include "ltp/host/model.hpp"

namespace ltp::host::reference {

// Throws std::invalid_argument for a floating base or a frame not on a single chain of all
// the model's joints (KDL has neither floating bases nor trees in its dynamics solvers).
KDL::Chain kdl_chain_to_frame(const Model& model, int frame);

}  // namespace ltp::host::reference
