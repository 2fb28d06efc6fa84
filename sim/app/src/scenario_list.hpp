// The scenarios that live in their own files (internal to sim/app); scenarios.cpp lists them
// with the others.
#pragma once

#include "ltp/sim/app/scenarios.hpp"

namespace ltp::sim::app {

ScenarioResult run_identify(const RunOptions& o);  // identify_scenario.cpp

}  // namespace ltp::sim::app
