// The whole host cycle as ltpd and ltp-sim run it, in active lead-through: decode every
// joint's state frame, cycle_terms at the measured state, the admittance step, the reference
// records and their frames. 7 joints (one YuMi arm) and 14 joints (a dual-arm YuMi: both arms
// on one body, one tree, one bus).
#include <array>
#include <fstream>
#include <sstream>
#include <string>

#include <benchmark/benchmark.h>

#include "ltp/coordinator/coordinator.hpp"
#include "ltp/host/model_loader.hpp"
#include "ltp/source_tree.hpp"

namespace {

using namespace ltp;

std::string read_file(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// The single-arm URDF's links and joints, renamed with a prefix, without the robot element.
std::string arm_elements(const std::string& urdf, const std::string& prefix) {
  const std::size_t begin = urdf.find('>', urdf.find("<robot")) + 1;
  const std::size_t end = urdf.rfind("</robot>");
  std::string body = urdf.substr(begin, end - begin);
  for (const char* key : {"name=\"yumi_", "link=\"yumi_"}) {
    const std::string from = key;
    const std::string to = from.substr(0, from.size() - 5) + prefix + "yumi_";
    for (std::size_t at = body.find(from); at != std::string::npos;
         at = body.find(from, at + to.size())) {
      body.replace(at, from.size(), to);
    }
  }
  return body;
}

host::LoadedRobot robot(int joints) {
  const std::string dir = std::string(ltp::source_tree::models_dir()) + "/yumi_arm";
  if (joints == 7) return host::load_robot(dir + "/yumi_arm.yaml");
  const std::string urdf = read_file(dir + "/yumi_arm.urdf");
  const std::string dual =
      "<?xml version=\"1.0\"?>\n<robot name=\"yumi_dual\">\n<link name=\"body\"/>\n" +
      arm_elements(urdf, "l_") + arm_elements(urdf, "r_") +
      "<joint name=\"l_mount\" type=\"fixed\"><origin xyz=\"0.05 0.1 0.4\" rpy=\"0.9 0 0\"/>"
      "<parent link=\"body\"/><child link=\"l_yumi_base\"/></joint>\n"
      "<joint name=\"r_mount\" type=\"fixed\"><origin xyz=\"0.05 -0.1 0.4\" rpy=\"-0.9 0 0\"/>"
      "<parent link=\"body\"/><child link=\"r_yumi_base\"/></joint>\n</robot>\n";
  host::LoadedRobot r = host::load_robot_from_urdf_text(dual, "yumi_dual (benchmark)");
  for (int i = 0; i < r.model.actuated_joints(); ++i) {
    r.model.joints[static_cast<std::size_t>(r.model.base_coordinates + i)].actuator.can_node_id =
        i + 1;
  }
  return r;
}

void HostCycleActive(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const host::LoadedRobot r = robot(n);
  if (r.model.actuated_joints() != n) {
    state.SkipWithError("model has the wrong joint count");
    return;
  }
  coordinator::Coordinator c(r, coordinator::CoordinatorSettings{});
  std::array<protocol::CanFrame, coordinator::kMaxFramesPerCycle> out{};
  std::array<protocol::CanFrame, protocol::kMaxJoints> states{};
  for (int j = 0; j < n; ++j) {
    protocol::JointState s;
    s.joint = static_cast<uint8_t>(j + 1);
    s.q_rad = fx::Q16::from_double_saturating(0.1 + 0.05 * j);
    s.qd_rad_s = fx::Q16::from_double_saturating(0.02 * j);
    s.tau_ext_nm = fx::Q16::from_double_saturating(0.01 * j);
    s.mode = protocol::JointMode::active_lead_through;
    states[static_cast<std::size_t>(j)] = protocol::encode(protocol::Profile::fd, s);
  }
  double t = 0.0;
  for (int j = 0; j < n; ++j) c.receive(states[static_cast<std::size_t>(j)]);
  c.cycle(t, out);
  c.request_mode(coordinator::HostMode::active);
  std::size_t frames = 0;
  for (auto _ : state) {
    for (int j = 0; j < n; ++j) c.receive(states[static_cast<std::size_t>(j)]);
    t += 1e-3;
    frames += c.cycle(t, out);
    benchmark::DoNotOptimize(out.data());
  }
  state.counters["frames_per_cycle"] =
      benchmark::Counter(static_cast<double>(frames) / static_cast<double>(state.iterations()));
  state.counters["joints"] = n;
}
BENCHMARK(HostCycleActive)->Arg(7)->Arg(14)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
