// Runs the benchmark's traffic scenario for a given simulated time and prints what it carried:
// for counting instructions per frame under valgrind, which repeats exactly from run to run
// (wall-clock benchmarks on this shared 2-core machine vary by tens of percent):
//   valgrind --tool=callgrind --callgrind-out-file=/dev/null sim_can_traffic 7 1000 1 0 100
//   valgrind --tool=callgrind --callgrind-out-file=/dev/null sim_can_traffic 7 1000 1 0 200
// and divide the difference of the two instruction totals by the difference in frames.
#include <cstdio>
#include <cstdlib>
#include <string>

#include "traffic_scenario.hpp"

int main(int argc, char** argv) {
  if (argc != 6) {
    std::fprintf(
        stderr, "usage: %s <joints 1..63> <cycle Hz> <fd 0|1> <joint filters 0|1> <simulated ms>\n",
        argv[0]);
    return 2;
  }
  ltp::sim::can::testing::TrafficScenario s;
  const long joints = std::strtol(argv[1], nullptr, 10);
  const long hz = std::strtol(argv[2], nullptr, 10);
  const long ms = std::strtol(argv[5], nullptr, 10);
  if (joints < 1 || joints > 63 || hz < 1 || hz > 100'000 || ms < 0) {
    std::fprintf(stderr, "%s: joints must be 1..63, cycle Hz 1..100000, simulated ms >= 0\n",
                 argv[0]);
    return 2;
  }
  s.joints = static_cast<int>(joints);
  s.cycle_hz = static_cast<uint32_t>(hz);
  s.fd = std::string(argv[3]) == "1";
  s.joint_filters = std::string(argv[4]) == "1";
  ltp::sim::can::testing::TrafficRunner runner(s);
  const uint64_t received = runner.run_for(static_cast<uint64_t>(ms) * 1'000'000);
  const auto& st = runner.bus.statistics();
  std::printf("frames %llu received %llu load %.4f\n", static_cast<unsigned long long>(st.frames),
              static_cast<unsigned long long>(received), st.load());
  return 0;
}
