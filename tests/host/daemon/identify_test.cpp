// `identify friction` through the daemon, against the simulated arm in one process: the
// Daemon with what ltpd runs (CoordinatorArm) on a bus to the plant with the real firmware on
// every joint (sim/loop SimulatedArm), the VM test's plant (tests/vm/daemon_plant.yaml: LuGre
// friction that the identification never reads). The fit is the client's (`ltp identify
// friction`: identify::friction_samples and analyse_friction on the recorded file).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <deque>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include <unistd.h>

#include <Eigen/Core>

#include "ltp/daemon/coordinator_arm.hpp"
#include "ltp/daemon/daemon.hpp"
#include "ltp/host/model.hpp"
#include "ltp/host/model_loader.hpp"
#include "ltp/identify/friction_analysis.hpp"
#include "ltp/identify/friction_plan.hpp"
#include "ltp/identify/gravity_identification.hpp"
#include "ltp/sim/loop/simulated_arm.hpp"
#include "ltp/sim/plant/lugre_friction.hpp"
#include "ltp/sim/plant/plant_config.hpp"
#include "ltp/source_tree.hpp"
#include "ltp/teach/recording_file.hpp"
#include "ltp/test_paths.hpp"

namespace {

using ltp::daemon::HostMode;

constexpr double kCycleS = 0.01;                        // the VM test's 100 Hz host cycle
const ltp::host::Vector3 kToolComM{0.02, -0.01, 0.05};  // issue 15's tool, as ltp-sim's

// The daemon's bus to the simulated boards: what the daemon sends reaches the boards at once;
// what they send in a cycle is received by the daemon in the next one.
class SimBus final : public ltp::daemon::FrameIo {
 public:
  explicit SimBus(ltp::sim::SimulatedArm& arm) : arm_(arm) {}
  bool receive(ltp::protocol::CanFrame& f) override {
    if (incoming_.empty()) return false;
    f = incoming_.front();
    incoming_.pop_front();
    return true;
  }
  bool send(const ltp::protocol::CanFrame& f) override {
    arm_.deliver(f);
    return true;
  }
  std::string describe() const override { return "simulated\n"; }
  void run_boards_to(uint64_t t_ns) {
    arm_.advance_to(t_ns);
    ltp::sim::TimedFrame f;
    while (arm_.next_transmit(f)) incoming_.push_back(f.frame);
  }

 private:
  ltp::sim::SimulatedArm& arm_;
  std::deque<ltp::protocol::CanFrame> incoming_;
};

// A response's last line: "ok ..." or "error KIND message" (control_socket.hpp).
std::string verdict(const std::string& response) {
  std::string r = response;
  while (!r.empty() && r.back() == '\n') r.pop_back();
  const auto nl = r.rfind('\n');
  return nl == std::string::npos ? r : r.substr(nl + 1);
}
bool is_ok(const std::string& response) {
  return verdict(response).rfind("ok", 0) == 0;
}

struct Bench {
  // hand_at_s: the VM test's hand pushes the flange from then on (arm time); none by default.
  // tool_kg: a point mass that the plant carries at the flange and the robot config does not
  // know (at kToolComM in the end effector's frame).
  explicit Bench(std::optional<double> hand_at_s = std::nullopt, double tool_kg = 0.0)
      : robot(ltp::host::load_robot(std::string(ltp::source_tree::models_dir()) +
                                    "/yumi_arm/yumi_arm.yaml")),
        dir(std::filesystem::temp_directory_path() /
            ("ltp_identify_test_" + std::to_string(::getpid()) + "_" +
             ::testing::UnitTest::GetInstance()->current_test_info()->name())) {
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir);
    ltp::coordinator::CoordinatorSettings cs;
    cs.cycle_s = kCycleS;
    cs.missing_after_cycles = 25;
    host = std::make_unique<ltp::daemon::CoordinatorArm>(robot, cs, /*configure_boards=*/true);
    plant = ltp::sim::load_plant_config(std::string(ltp::source_tree::root()) +
                                        "/tests/vm/daemon_plant.yaml");
    if (hand_at_s && plant.hand) {
      for (auto& w : plant.hand->waypoints) w.time_s += *hand_at_s;
    } else {
      plant.hand.reset();
    }
    Eigen::VectorXd q0 = Eigen::VectorXd::Zero(robot.model.coordinates());
    const double posture[] = {0.0, -0.6, 0.0, 0.5, 0.0, 0.6, 0.0};  // the VM test's
    for (int j = 0; j < 7; ++j) q0[robot.model.base_coordinates + j] = posture[j];
    ltp::sim::SimulatedArmSettings s;
    s.board = robot.model.board;
    const ltp::host::Model plant_model =
        tool_kg > 0 ? ltp::host::with_point_mass(robot.model, robot.model.end_effector_frame,
                                                 tool_kg, kToolComM)
                    : robot.model;
    arm = std::make_unique<ltp::sim::SimulatedArm>(plant_model, plant, q0, s);
    bus = std::make_unique<SimBus>(*arm);
    ltp::daemon::DaemonSettings ds;
    ds.demo_dir = dir;
    ds.rate_hz = 1.0 / kCycleS;
    daemon = std::make_unique<ltp::daemon::Daemon>(*host, *bus, ds);
  }
  ~Bench() {
    daemon.reset();
    std::error_code ec;
    if (!std::getenv("LTP_KEEP")) std::filesystem::remove_all(dir, ec);
  }
  void cycle() {
    daemon->cycle(t_s);
    t_s += kCycleS;
    bus->run_boards_to(static_cast<uint64_t>(std::llround(t_s * 1e9)));
  }
  void cycles(int k) {
    for (int i = 0; i < k; ++i) cycle();
  }
  // Up and holding: the boards' blocks verified, rearmed, hold confirmed.
  void hold() {
    int k = 0;
    while (!is_ok(daemon->handle("rearm")) && k++ < 1000) cycle();
    ASSERT_LT(k, 1000) << "never rearmed";
    cycles(50);
    ASSERT_EQ(host->view().mode, HostMode::hold);
    ASSERT_TRUE(host->view().mode_confirmed);
  }
  std::string status_line(const std::string& key) {
    std::istringstream in(daemon->handle("status"));
    std::string line;
    while (std::getline(in, line))
      if (line.rfind(key, 0) == 0) return line;
    return "";
  }
  // Runs until the identification is over (or max_s): its status line.
  std::string run_identification(double max_s) {
    const int n = static_cast<int>(max_s / kCycleS);
    for (int k = 0; k < n; ++k) {
      cycle();
      if (k % 50 == 0 && status_line("identify").find(" over ") != std::string::npos) break;
    }
    return status_line("identify");
  }
  // The shipped YuMi config with its URDF named by absolute path, at `path`; its text.
  static std::string write_config_copy(const std::filesystem::path& path) {
    std::ifstream in(std::string(ltp::source_tree::models_dir()) + "/yumi_arm/yumi_arm.yaml");
    std::ostringstream text;
    text << in.rdbuf();
    std::string config = text.str();
    const auto urdf = config.find("urdf: ");
    if (urdf == std::string::npos) throw std::runtime_error("no urdf: line in yumi_arm.yaml");
    config.replace(
        urdf, config.find('\n', urdf) - urdf,
        "urdf: " + std::string(ltp::source_tree::models_dir()) + "/yumi_arm/yumi_arm.urdf");
    std::ofstream(path) << config;
    return config;
  }
  static std::string data_line(const std::string& response, const std::string& key) {
    std::istringstream in(response);
    std::string line;
    while (std::getline(in, line)) {
      if (line.rfind(key + " ", 0) == 0) return line;
    }
    return "";
  }

  ltp::host::LoadedRobot robot;
  std::filesystem::path dir;
  std::unique_ptr<ltp::daemon::CoordinatorArm> host;
  ltp::sim::PlantParameters plant;
  std::unique_ptr<ltp::sim::SimulatedArm> arm;
  std::unique_ptr<SimBus> bus;
  std::unique_ptr<ltp::daemon::Daemon> daemon;
  double t_s = 0;
};

// Joint 2 (the shoulder, gravity on it) from hold at -0.6 rad, inside [-0.9, -0.3] rad: the
// plan runs to its end, the arm holds, and the client's fit of the recording finds the plant's
// sliding Coulomb level within 5 % and its viscous coefficient within 10 % (issue 15's floors)
// although the boards ran their designed block (friction model, feedforward and dither on).
// Measured: Coulomb -0.04 %, viscous +2.4 % (-16 % without the gravity lag's correction),
// breakaway +0.7 %, 16 points, 38 s of plan.
TEST(DaemonIdentify, JointTwosFrictionFromTheRecordingMatchesThePlant) {
  Bench b;
  b.hold();
  const std::string answer = b.daemon->handle("identify friction 2 --range -0.9 -0.3");
  ASSERT_TRUE(is_ok(answer)) << answer;
  const std::string plan_line = Bench::data_line(answer, "plan");
  ASSERT_FALSE(plan_line.empty()) << answer;
  // While it runs: no mode change, no teach, no second identification.
  EXPECT_NE(b.daemon->handle("mode active").find("joint 2 is being identified"), std::string::npos);
  EXPECT_NE(b.daemon->handle("teach start").find("'ltp stop' ends it"), std::string::npos);
  EXPECT_NE(b.daemon->handle("identify friction 3 --range -0.3 0.3").find("being identified"),
            std::string::npos);
  const ltp::identify::PlanRequest request = ltp::identify::PlanRequest::from_line(plan_line);
  const ltp::identify::JointPlan plan = request.plan();
  const std::string over = b.run_identification(plan.duration_s + 5.0);
  EXPECT_NE(over.find("outcome finished"), std::string::npos) << over;
  EXPECT_EQ(over.find("could not hold"), std::string::npos) << over;
  b.cycles(5);
  EXPECT_EQ(b.host->view().mode, HostMode::hold);

  ltp::teach::ReadReport report;
  const ltp::teach::Demonstration rec = ltp::teach::read_demonstration(
      b.dir / (std::string(ltp::daemon::kIdentificationName) + ".ltpdemo"), &report);
  EXPECT_EQ(report.damaged_spans, 0);
  EXPECT_GT(rec.samples.size(), static_cast<std::size_t>(0.9 * plan.duration_s / kCycleS));
  const ltp::host::ActuatorConfig& actuator = b.robot.model.actuated(request.joint).actuator;
  const std::vector<ltp::identify::Sample> samples =
      ltp::identify::friction_samples(plan, rec, actuator, &b.robot.model, 1.5 * kCycleS);
  const ltp::identify::FrictionAnalysis a =
      ltp::identify::analyse_friction(plan, samples, request.settings, actuator, kCycleS);
  ASSERT_TRUE(a.fit) << a.not_identified;
  const ltp::sim::LuGreParameters& truth = *b.plant.joints[request.joint].friction;
  const double e_c = a.fit->coulomb_nm / truth.coulomb_nm - 1.0;
  const double e_v = a.fit->viscous_nms_rad / truth.viscous_nms_rad - 1.0;
  const double e_b = a.breakaway_nm / truth.stiction_nm - 1.0;
  std::printf(
      "joint 2 through the daemon: %zu points, %d stuck; Coulomb %.4f (%+.2f %%), "
      "viscous %.4f (%+.2f %%), breakaway %.4f (%+.2f %%), %.1f s\n",
      a.points.size(), a.stick_slip_moves, a.fit->coulomb_nm, 100 * e_c, a.fit->viscous_nms_rad,
      100 * e_v, a.breakaway_nm, 100 * e_b, plan.duration_s);
  EXPECT_LT(std::abs(e_c), 0.05);
  EXPECT_LT(std::abs(e_v), 0.10);
  EXPECT_GE(a.points.size(), 10u);
  // `ltp list` names the file for what it is.
  EXPECT_NE(b.daemon->handle("list").find("identification joints 7"), std::string::npos);
  EXPECT_NE(b.daemon->handle("list").find("(the last identification"), std::string::npos);

  // The client's report from this recording (`ltp identify friction --refit`, what the online
  // command runs once ltpd's plan is over, on the report folder it wrote): the same figures,
  // and --write changes joint 2's friction line of the config, nothing else.
  const std::filesystem::path report_dir = b.dir / "report";
  std::filesystem::create_directories(report_dir);
  std::filesystem::copy_file(b.dir / "identification.ltpdemo",
                             report_dir / "identification.ltpdemo");
  {
    std::ofstream plan_txt(report_dir / "plan.txt");
    plan_txt << plan_line << "\nrate_hz 100\noutcome finished\n";
  }
  const std::filesystem::path config = b.dir / "robot.yaml";
  const std::string original = Bench::write_config_copy(config);
  const std::string command =
      std::string(ltp::test_paths::program()) + " identify friction --robot " + config.string() +
      " --refit " + report_dir.string() + " --write > " + (b.dir / "refit.out").string() + " 2>&1";
  ASSERT_EQ(std::system(command.c_str()), 0) << command;
  for (const char* f : {"points.csv", "samples.csv", "curves.csv", "summary.md",
                        "identified_robot.yaml", "identified_robot.diff"})
    EXPECT_TRUE(std::filesystem::exists(report_dir / f)) << f;
  std::ifstream summary(report_dir / "summary.md");
  std::ostringstream summary_text;
  summary_text << summary.rdbuf();
  char coulomb[64];
  std::snprintf(coulomb, sizeof coulomb, "| %.4f Nm |", a.fit->coulomb_nm);
  EXPECT_NE(summary_text.str().find(coulomb), std::string::npos) << summary_text.str();
  std::ifstream written(config);
  std::vector<std::string> before, after;
  {
    std::istringstream in(original);
    for (std::string l; std::getline(in, l);) before.push_back(l);
    for (std::string l; std::getline(written, l);) after.push_back(l);
  }
  ASSERT_EQ(before.size(), after.size());
  int changed = 0;
  for (std::size_t k = 0; k < before.size(); ++k) {
    if (before[k] == after[k]) continue;
    ++changed;
    EXPECT_NE(after[k].find("friction:"), std::string::npos) << after[k];
  }
  EXPECT_EQ(changed, 1);
  // The config written loads, with the identified levels.
  const ltp::host::LoadedRobot identified = ltp::host::load_robot(config.string());
  EXPECT_NEAR(identified.model.actuated(1).actuator.friction.coulomb_max_nm, a.fit->coulomb_max_nm,
              1e-3);
}

// Bad requests: each refused with its reason, the arm left in hold and nothing recorded.
TEST(DaemonIdentify, BadRequestsAreRefusedWithTheirReasonAndNothingMoves) {
  Bench b;
  // Not from hold: the arm starts off.
  const std::string early = b.daemon->handle("identify friction 2 --range -0.9 -0.3");
  EXPECT_NE(early.find("identification starts from hold"), std::string::npos) << early;
  b.hold();
  auto refused = [&](const std::string& request, const std::string& why) {
    const std::string r = b.daemon->handle(request);
    EXPECT_EQ(verdict(r).rfind("error", 0), 0u) << request << ": " << r;
    EXPECT_NE(r.find(why), std::string::npos) << request << ": " << r;
  };
  refused("identify friction 2", "no --range");
  refused("identify friction 9 --range -0.9 -0.3", "is not a joint (1..7)");
  refused("identify friction 2 --range -0.3 -0.9", "MIN < MAX");
  refused("identify friction 2 --range -0.9 nan", "MIN < MAX");
  refused("identify friction 2 --range -0.9 -0.3 --speeds 1", "2..40");
  refused("identify friction 2 --range -0.9 -0.3 --hand-threshold 0", "Nm > 0");
  refused("identify friction 2 --range -0.9 -0.3 --bogus", "unexpected '--bogus'");
  refused("identify gravity --postures 1", "2..64");
  refused("identify gravity --spread 9", "[0, 1.5]");
  refused("identify gravity --bogus", "unexpected '--bogus'");
  // The range must hold the joint and stay inside its limits.
  refused("identify friction 2 --range -0.2 0.3", "joint 2: the joint is at");
  refused("identify friction 2 --range -9 -0.3", "leaves its limits");
  // Too short for even the slowest move's steady state: named.
  const double q2 = b.host->view().joints[1].q_rad;
  char tight[96];
  std::snprintf(tight, sizeof tight, "identify friction 2 --range %.6f %.6f", q2 - 0.0005,
                q2 + 0.0005);
  refused(tight, "is too short for a");
  b.cycles(20);
  EXPECT_EQ(b.host->view().mode, HostMode::hold);
  EXPECT_EQ(b.status_line("identify"), "identify idle");
  EXPECT_FALSE(std::filesystem::exists(b.dir / "identification.ltpdemo"));
  // Not a name a demonstration can be saved under.
  EXPECT_FALSE(ltp::daemon::valid_demo_name(ltp::daemon::kIdentificationName));
}

// `ltp stop` (what Ctrl-C in the client sends) ends it in hold; what was measured stays in the
// file, readable.
TEST(DaemonIdentify, StopEndsItInHoldAndKeepsWhatWasMeasured) {
  Bench b;
  b.hold();
  ASSERT_TRUE(is_ok(b.daemon->handle("identify friction 2 --range -0.9 -0.3")));
  b.cycles(500);  // 5 s into the plan
  const std::string stop = b.daemon->handle("stop");
  EXPECT_TRUE(is_ok(stop)) << stop;
  b.cycles(5);
  EXPECT_EQ(b.host->view().mode, HostMode::hold);
  const std::string st = b.status_line("identify");
  EXPECT_NE(st.find("outcome stopped: ltp stop"), std::string::npos) << st;
  ltp::teach::ReadReport report;
  const ltp::teach::Demonstration rec =
      ltp::teach::read_demonstration(b.dir / "identification.ltpdemo", &report);
  EXPECT_GE(rec.samples.size(), 490u);
  EXPECT_LE(rec.samples.size(), 501u);
  EXPECT_EQ(report.damaged_spans, 0);
}

// A hand on the arm during the identification (the VM test's 6 N push on the flange): a held
// joint's estimate passes the threshold, the daemon holds the arm and names the joint.
TEST(DaemonIdentify, AHandOnTheArmStopsItInHold) {
  constexpr double kPushAtS = 12.0;
  Bench b(kPushAtS);
  b.hold();
  ASSERT_LT(b.t_s, kPushAtS - 4.0);
  ASSERT_TRUE(is_ok(b.daemon->handle("identify friction 2 --range -0.9 -0.3")));
  double quiet_max_nm = 0.0;  // the held joints' estimates before the push
  while (b.t_s < kPushAtS) {
    b.cycle();
    const auto& v = b.host->view();
    for (int j = 0; j < 7; ++j)
      if (j != 1) quiet_max_nm = std::max(quiet_max_nm, std::abs(v.joints[j].tau_ext_nm));
  }
  ASSERT_NE(b.status_line("identify").find("running"), std::string::npos);
  const std::string over = b.run_identification(3.0);
  EXPECT_NE(over.find("a hand on the arm"), std::string::npos) << over;
  EXPECT_EQ(b.host->view().mode, HostMode::hold);
  std::printf("held joints' largest estimate before the push %.3f Nm (threshold 1 Nm); %s\n",
              quiet_max_nm, over.c_str());
  EXPECT_LT(quiet_max_nm, 0.5);
}

// `identify gravity` through the daemon: the plant carries a 0.5 kg tool at the flange that
// the config does not know; the client's fit of the recording (gravity_samples, fit_payload)
// finds it within issue 15's floors (10 % in mass, 1 cm in position), the boards on their
// designed block. Measured: 0.5018 kg (+0.35 %), 0.17 cm; tau_hat's residual 0.52 -> 0.0075 Nm.
TEST(DaemonIdentify, TheGravitySweepsFindTheToolAtTheFlange) {
  Bench b(std::nullopt, 0.5);
  b.hold();
  const std::string answer = b.daemon->handle("identify gravity");
  ASSERT_TRUE(is_ok(answer)) << answer;
  const ltp::identify::GravityPlanRequest request =
      ltp::identify::GravityPlanRequest::from_line(Bench::data_line(answer, "gravity_plan"));
  const ltp::identify::GravityPlan plan = ltp::identify::to_gravity_plan(request.plan());
  EXPECT_NE(b.daemon->handle("mode active").find("the payload is being identified"),
            std::string::npos);
  const std::string over = b.run_identification(plan.duration_s * 1.5 + 5.0);
  ASSERT_NE(over.find("outcome finished"), std::string::npos) << over;
  EXPECT_EQ(over.find("could not hold"), std::string::npos) << over;
  b.cycles(5);  // the hold request takes effect in the arm's next cycle
  EXPECT_EQ(b.host->view().mode, HostMode::hold);
  const ltp::teach::Demonstration rec =
      ltp::teach::read_demonstration(b.dir / "identification.ltpdemo");
  const ltp::host::Model& model = b.robot.model;
  const ltp::identify::PayloadFit fit =
      ltp::identify::fit_payload(model, model.end_effector_frame, plan,
                                 ltp::identify::gravity_samples(rec, model.actuated_joints()));
  std::printf(
      "gravity through the daemon: %.4f kg (%+.2f %%), centre of mass %.2f cm off, "
      "residual %.4f -> %.4f Nm, %.1f s of plan\n",
      fit.mass_kg, 100 * (fit.mass_kg / 0.5 - 1), 100 * (fit.com_m - kToolComM).norm(),
      fit.residual_before_rms_nm, fit.residual_after_rms_nm, plan.duration_s);
  EXPECT_TRUE(fit.payload_found);
  EXPECT_LT(std::abs(fit.mass_kg / 0.5 - 1), 0.10);
  EXPECT_LT((fit.com_m - kToolComM).norm(), 0.01);

  // The client's report and --write from this recording (`ltp identify gravity --refit`): the
  // config gets one payload line, and loads with the tool.
  const std::filesystem::path report_dir = b.dir / "report";
  std::filesystem::create_directories(report_dir);
  std::filesystem::copy_file(b.dir / "identification.ltpdemo",
                             report_dir / "identification.ltpdemo");
  std::ofstream(report_dir / "plan.txt")
      << Bench::data_line(answer, "gravity_plan") << "\nrate_hz 100\noutcome finished\n";
  const std::filesystem::path config = b.dir / "robot.yaml";
  Bench::write_config_copy(config);
  const std::string command =
      std::string(ltp::test_paths::program()) + " identify gravity --robot " + config.string() +
      " --refit " + report_dir.string() + " --write > " + (b.dir / "refit.out").string() + " 2>&1";
  ASSERT_EQ(std::system(command.c_str()), 0) << command;
  EXPECT_TRUE(std::filesystem::exists(report_dir / "summary.md"));
  const ltp::host::LoadedRobot identified = ltp::host::load_robot(config.string());
  ASSERT_TRUE(identified.model.payload.has_value());
  EXPECT_NEAR(identified.model.payload->mass_kg, fit.mass_kg, 1e-3);
}

}  // namespace
