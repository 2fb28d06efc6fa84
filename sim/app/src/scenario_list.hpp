// Every scenario's entry point, one file each (internal to sim/app); scenarios.cpp lists them.
#pragma once

#include "ltp/sim/app/scenarios.hpp"

namespace ltp::sim::app {

ScenarioResult run_demo(const RunOptions& o);              // demo_scenario.cpp
ScenarioResult run_fig3(const RunOptions& o);              // wrist_bench_scenarios.cpp
ScenarioResult run_fig4(const RunOptions& o);              // wrist_bench_scenarios.cpp
ScenarioResult run_fig5(const RunOptions& o);              // fig5_scenario.cpp
ScenarioResult run_fig6(const RunOptions& o);              // fig6_scenario.cpp
ScenarioResult run_wall(const RunOptions& o);              // wall_scenario.cpp
ScenarioResult run_energy(const RunOptions& o);            // energy_scenario.cpp
ScenarioResult run_soak(const RunOptions& o);              // soak_scenario.cpp
ScenarioResult run_fig8(const RunOptions& o);              // fig8_scenario.cpp
ScenarioResult run_identify(const RunOptions& o);          // identify_scenario.cpp
ScenarioResult run_identify_gravity(const RunOptions& o);  // identify_gravity_scenario.cpp

}  // namespace ltp::sim::app
