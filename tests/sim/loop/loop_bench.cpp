// The demo's simulation loop without logging: the YuMi arm, 7 joint nodes at 4 kHz, the plant
// at 10 kHz, the coordinator at 1 kHz in active lead-through, the timed CAN FD bus, the
// operator's hand on its path. One iteration = 0.5 s of simulated time; the counter
// real_time_factor = simulated time / CPU time. Figures in docs/simulation.md were taken with
// --benchmark_min_time=2.
#include <string>

#include <benchmark/benchmark.h>

#include "ltp/sim/loop/simulation.hpp"
#include "ltp/sim/plant/plant_config.hpp"
#include "ltp/source_tree.hpp"

namespace {

using namespace ltp;

void DemoLoop(benchmark::State& state) {
  const bool ideal = state.range(0) != 0;
  const host::LoadedRobot robot =
      host::load_robot(std::string(ltp::source_tree::models_dir()) + "/yumi_arm/yumi_arm.yaml");
  const sim::PlantParameters plant = sim::load_plant_config(std::string(ltp::source_tree::root()) +
                                                            "/sim/config" + "/yumi_arm_plant.yaml");
  const Eigen::VectorXd q0 = (Eigen::VectorXd(7) << 0.0, -0.6, 0.0, 0.5, 0.0, 0.6, 0.0).finished();
  sim::SimulationSettings settings;
  settings.ideal_bus = ideal;
  sim::Simulation s(robot, plant, q0, settings);
  s.coordinator().request_mode(coordinator::HostMode::active);
  const double chunk_s = 0.5;
  double simulated = 0.0;
  for (auto _ : state) {
    simulated += chunk_s;
    s.run_until(simulated);
  }
  state.counters["real_time_factor"] =
      benchmark::Counter(chunk_s, benchmark::Counter::kIsIterationInvariantRate);
  state.SetLabel(ideal ? "ideal hand-over" : "timed CAN FD bus");
}
BENCHMARK(DemoLoop)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
