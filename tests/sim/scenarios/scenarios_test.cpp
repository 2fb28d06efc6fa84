// The scenarios' claims on short runs: dither lowers the torque to start a joint, the estimate
// stays near zero while a joint sticks and follows once it moves, the demo records and reads
// back its demonstration without a safe stop, stiff contact stays bounded; bad configs and
// command lines give clear errors.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "ltp/sim/app/scenarios.hpp"
#include "ltp/sim/app/sim_config.hpp"
#include "ltp/source_tree.hpp"
#include "ltp/test_paths.hpp"

namespace ltp::sim::app {
namespace {

RunOptions options(const std::string& name, double duration_s) {
  RunOptions o;
  o.out_dir = std::filesystem::path(ltp::test_paths::out_dir()) / name;
  std::filesystem::create_directories(o.out_dir);
  o.duration_s = duration_s;
  o.plot = false;
  return o;
}

TEST(SimScenarios, DitherLowersTheTorqueNeededToStartTheWrist) {
  const ScenarioResult r = find_scenario("fig4").run(options("fig4", 4.0));
  const double plain = r.metric("operator torque to start, no dither");
  const double dithered = r.metric("operator torque to start, dither");
  // Without dither the joint starts at its breakaway torque (Fs = 0.28 Nm), with dither earlier.
  EXPECT_NEAR(plain, r.metric("plant breakaway (LuGre Fs)"), 0.03);
  EXPECT_LT(dithered, 0.9 * plain);
  EXPECT_TRUE(std::filesystem::exists(r.csv_path));
}

TEST(SimScenarios, TheEstimateIsNearZeroWhileStickingAndFollowsOnceMoving) {
  const ScenarioResult r = find_scenario("fig3").run(options("fig3", 3.0));
  EXPECT_NEAR(r.metric("true torque while sticking"), 0.15, 0.02);  // 300 N/m x 5 mm x 0.1 m
  EXPECT_LT(r.metric("estimate while sticking (mean |tau_hat|)"), 0.05);
  EXPECT_LT(r.metric("estimate RMS error while moving"), 0.25);
  EXPECT_LT(r.metric("detection latency (motion onset to within 20 %)"), 500.0);
  // The boards' presliding friction sees the push the paper's static model misses.
  EXPECT_NEAR(r.metric("presliding: estimate while sticking (mean |tau_hat|)"),
              r.metric("true torque while sticking"), 0.03);
  EXPECT_LT(r.metric("presliding: estimate RMS error while moving"),
            r.metric("estimate RMS error while moving"));
}

TEST(SimScenarios, TheDemoRecordsItsDemonstrationWithoutASafeStop) {
  RunOptions o = options("demo", 2.0);
  o.variant_groups = {"none"};  // the main run only
  const ScenarioResult r = find_scenario("demo").run(o);
  EXPECT_EQ(r.metric("safe stop"), 0.0);
  EXPECT_GE(r.metric("samples recorded"), 1900.0);
  EXPECT_EQ(r.metric("samples read back"), r.metric("samples recorded"));
  EXPECT_EQ(r.metric("decode errors"), 0.0);
  EXPECT_LT(r.metric("hand-to-grasp distance RMS"), 30.0);  // mm: the arm follows the hand
  std::ifstream md(r.markdown_path);
  std::string first;
  std::getline(md, first);
  EXPECT_EQ(first, "<!-- ltp-sim:demo begin -->");
}

// Issue 12: a 6-joint arm with a 150 Nm, 101:1 shoulder (models/cobot6, its shoulder's gravity
// 32.5 Nm at the working posture: beyond the old fixed +-32 Nm wire) runs the demo from its
// own config: every value fits its joint's wire scale, no safe stop, the arm follows the hand.
TEST(SimScenarios, ASixJointArmWithA150NmShoulderRunsTheDemoWithNothingClipped) {
  RunOptions o = options("demo_cobot6", 4.0);
  o.config = std::filesystem::path(ltp::source_tree::root()) / "sim/config/cobot6_demo.yaml";
  o.variant_groups = {"none"};  // the main run only
  const ScenarioResult r = find_scenario("demo").run(o);
  EXPECT_EQ(r.metric("joints (firmware nodes)"), 6.0);
  EXPECT_EQ(r.metric("host values clipped to the wire's range"), 0.0);
  EXPECT_EQ(r.metric("safe stop"), 0.0);
  EXPECT_EQ(r.metric("decode errors"), 0.0);
  EXPECT_LT(r.metric("hand-to-grasp distance RMS"), 30.0);  // mm: the arm follows the hand
  EXPECT_GT(r.metric("joint 2 (shoulder_lift_joint) estimate correlation"), 0.8);
}

// The operator-torque estimate on the demo's first 4 s: the boards' presliding friction
// against seed 000's static model on the same run (docs/results.md has the 9 s figures).
TEST(SimScenarios, ThePreslidingModelHalvesTheDemosEstimateError) {
  RunOptions o = options("demo_estimate", 4.0);
  o.variant_groups = {"friction", "encoder"};
  const ScenarioResult r = find_scenario("demo").run(o);
  const double presliding = r.metric("worst estimate error / true RMS");
  const double paper =
      r.metric("static friction model (seed 000): worst estimate error / true RMS");
  // The worst joint is the stuck wrist (joint 6, 0.022 Nm of operator torque at Dtilde = 1):
  // 0.76 measured, 0.44 at Dtilde = 2 where the wrist carried 0.038 Nm (docs/results.md).
  EXPECT_LT(presliding, 0.9);
  EXPECT_GT(paper, 1.2);  // 1.84 measured
  EXPECT_LT(presliding, 0.6 * paper);
  EXPECT_LT(r.metric("operator force RMS"),
            r.metric("static friction model (seed 000): operator force RMS"));
  // The same run with 17-bit motor encoders: the stuck wrist's presliding friction moves in
  // steps 8 times smaller than at 14 bits (0.038 Nm); the wrist stops being the worst joint.
  EXPECT_LT(r.metric("17-bit motor encoders: worst estimate error / true RMS"),
            0.6 * presliding);  // 0.37 against 0.76 measured
  EXPECT_EQ(r.metric("17-bit motor encoders: safe stop"), 0.0);
}

// Damping that follows the grip (host/grip_damping.hpp), on the demo's first 4 s: a firm grip
// that rings with Dtilde fixed is damped, the relaxed hand's run is left exactly as it was.
// Measured over 4 s: 1000 N/m 3.78 -> 2.98 N, 3000 N/m 11.6 -> 6.8 N (the 9 s figures are in
// docs/results.md).
TEST(SimScenarios, AFirmGripIsDampedAndARelaxedOneLeftAlone) {
  RunOptions o = options("demo_grip", 4.0);
  o.variant_groups = {"grip", "encoder"};
  const ScenarioResult r = find_scenario("demo").run(o);
  EXPECT_EQ(r.metric("grip damping factor, peak"), 1.0);
  EXPECT_EQ(r.metric("operator force RMS"),
            r.metric("grip damping off (Dtilde fixed): operator force RMS"));
  EXPECT_EQ(r.metric("17-bit motor encoders: grip damping factor, mean"), 1.0);
  EXPECT_LT(r.metric("grip 1000 N/m, grip damping on: operator force RMS"),
            0.9 * r.metric("grip 1000 N/m, grip damping off (Dtilde fixed): operator force RMS"));
  EXPECT_LT(r.metric("grip 3000 N/m, grip damping on: operator force RMS"),
            0.7 * r.metric("grip 3000 N/m, grip damping off (Dtilde fixed): operator force RMS"));
  EXPECT_GT(r.metric("grip 3000 N/m, grip damping on: grip damping factor, mean"), 1.5);
  EXPECT_EQ(r.metric("grip 1000 N/m, grip damping on: safe stop"), 0.0);
  EXPECT_EQ(r.metric("grip 3000 N/m, grip damping on: safe stop"), 0.0);
}

// Issue 13's soak, one simulated minute of it (docs/results.md has the hour): active
// lead-through with a wandering hand, no stop, no fault, the estimate's mean error steady from
// the first window to the last, and the process's memory not growing after the first window.
TEST(SimScenarios, ASoakKeepsTheEstimateAndTheMemorySteady) {
#if defined(__SANITIZE_ADDRESS__)
  // Under the sanitizers 20 s (10 windows of 2 s; 0.008 Nm of change measured natively): they
  // check the code the soak runs, which every window takes; the minute's figures are the
  // native run's (93 s of the ASan tree's time otherwise).
  const double duration_s = 20.0;
#else
  const double duration_s = 60.0;
#endif
  const ScenarioResult r = find_scenario("soak").run(options("soak", duration_s));
  EXPECT_EQ(r.metric("safe stop"), 0.0);
  EXPECT_EQ(r.metric("board fault flags at the end (OR over the joints)"), 0.0);
  EXPECT_EQ(r.metric("decode errors"), 0.0);
  EXPECT_EQ(r.metric("implausible states"), 0.0);
  EXPECT_GE(r.metric("joints the hand loads (true RMS above 0.02 Nm)"), 4.0);
  EXPECT_LT(
      std::abs(r.metric("largest change of a joint's mean estimate error, first to last window")),
      0.05);  // 0.011 Nm measured
  EXPECT_LT(r.metric("worst error / true RMS, last window"), 1.0);
#if defined(__SANITIZE_ADDRESS__)
  // AddressSanitizer keeps freed blocks in quarantine: resident memory grows by design there.
#else
  EXPECT_LT(r.metric("resident memory growth after the first window"), 1024.0);  // kB; 64 measured
#endif
}

// Seed 000 Fig. 6 and issue 12: on the same hand path, active lead-through (Mtilde = M) needs
// at most half the operator's force of passive lead-through, and the arm starts moving
// earlier. 0.42 measured over 3 s (0.44 .. 0.47 over the 5 s of docs/results.md, seeds 1-10);
// the same admittance on the true hand torque gives 0.40. (Mtilde = M / 2 reads 0.49 .. 0.51
// over those seeds: not asserted.)
TEST(SimScenarios, ActiveLeadThroughHalvesTheOperatorsForce) {
  RunOptions o = options("fig6", 3.0);
  o.variant_groups = {"true torque"};  // the pair and the two runs on the true torque
  const ScenarioResult r = find_scenario("fig6").run(o);
  EXPECT_EQ(r.metric("safe stops"), 0.0);
  EXPECT_LE(r.metric("active / passive force RMS"), 0.5);
  EXPECT_LT(r.metric("onset of motion after the hand starts, active"),
            r.metric("onset of motion after the hand starts, passive"));
  // What the estimate costs against the admittance on the true torque: a tenth of the passive force
  // at most.
  EXPECT_LT(r.metric("active / passive force RMS") -
                r.metric("admittance on the true hand torque, Dtilde = 1: active / passive"),
            0.1);
}

// Issue 15: the friction identification on the firmware-in-the-loop wrist bench (one YuMi
// wrist joint, the plant's LuGre friction Fc 0.2, Fs 0.28 Nm, viscous 0.08 Nm s/rad, which the
// identification never reads): sliding Coulomb level within 5 %, viscous and breakaway within
// 10 %. Measured: -0.21 %, +3.3 %, -3.0 %.
TEST(SimScenarios, IdentifyFindsTheWristsFriction) {
  RunOptions o = options("identify_wrist", 0.0);
  o.config = std::filesystem::path(ltp::source_tree::root()) / "sim/config/wrist_bench_sim.yaml";
  o.variant_groups = {"none"};  // the identification block's run only
  const ScenarioResult r = find_scenario("identify").run(o);
  EXPECT_LT(std::abs(r.metric("joint 1 (wrist) Coulomb error")), 5.0);
  EXPECT_LT(std::abs(r.metric("joint 1 (wrist) viscous error")), 10.0);
  EXPECT_LT(std::abs(r.metric("joint 1 (wrist) breakaway error")), 10.0);
  EXPECT_GE(r.metric("joint 1 (wrist) points"), 10.0);
  EXPECT_GT(r.metric("joint 1 (wrist) Q_p still (2 sigma^2 tau_c)"), 0.0);
}

// Issue 15: a 0.5 kg tool at the YuMi's flange, 5 cm out and 2 cm off its axis, which the
// host's model does not know, found from the boards' estimates during sweeps through 8
// postures: mass within 10 %, centre of mass within 1 cm. Measured: 0.51 %, 0.11 cm.
TEST(SimScenarios, IdentifyGravityFindsTheToolAtTheFlange) {
  RunOptions o = options("identify_gravity", 0.0);
  o.variant_groups = {"none"};  // the run with the tool only
  const ScenarioResult r = find_scenario("identify-gravity").run(o);
  EXPECT_LT(std::abs(r.metric("payload mass error")), 10.0);
  EXPECT_LT(r.metric("payload centre of mass error"), 1.0);
  EXPECT_EQ(r.metric("payload found"), 1.0);
  EXPECT_LT(r.metric("residual RMS after the fit"), 0.5 * r.metric("residual RMS before the fit"));
}

TEST(SimScenarios, StiffContactStaysBoundedWithMtildeEqualToM) {
  const ScenarioResult r = find_scenario("wall").run(options("wall", 2.0));
  EXPECT_EQ(r.metric("safe stop, Mtilde = M"), 0.0);
  EXPECT_GT(r.metric("wall force peak, Mtilde = M"), 1.0);   // it did touch the table
  EXPECT_LT(r.metric("wall force peak, Mtilde = M"), 60.0);  // and pressed with a hand's force
  EXPECT_LT(r.metric("wall force std in the last 1 s, Mtilde = M"), 5.0);
}

TEST(SimScenarios, Fig8TheFreeFloatingModelEstimatesTheContactForce) {
  const ScenarioResult r = find_scenario("fig8").run(options("fig8", 2.0));
  // Only the host's model differs between the runs: the plant moves identically.
  EXPECT_EQ(r.metric("plant motion difference between the runs"), 0.0);
  EXPECT_EQ(r.metric("safe stops"), 0.0);
  EXPECT_NEAR(r.metric("contact force peak (true)"), 2.0, 1e-9);
  // The free-floating estimate tracks the 2 N push: within 10 % at the peak and an RMS error
  // during the contact below a quarter of the force's RMS (the common low-pass lag included).
  EXPECT_NEAR(r.metric("estimated force peak, free-floating"), 2.0, 0.3);
  EXPECT_LT(r.metric("force error RMS during contact, free-floating"), 0.25 * 1.83);
  // Seed 001's push along -x passes near the centre of mass: the free-floating model is no worse
  // there, within 5 % (measured 1.02 x better, see docs/results.md) ...
  EXPECT_LE(r.metric("force error RMS, free-floating model (H_g, J_g)"),
            1.05 * r.metric("force error RMS, fixed-base model (H_m, J_m)"));
  // ... and clearly better once the contact turns the base (measured 2.1 x).
  EXPECT_GT(r.metric("diagnostic push along -y: force error RMS, fixed-base"),
            1.5 * r.metric("diagnostic push along -y: force error RMS, free-floating"));
  // With a softer PD the joints move and the fixed-base model's inertia error shows (measured 1.2
  // x).
  EXPECT_GT(r.metric("diagnostic PD / 4, push along -x: force error RMS, fixed-base"),
            1.1 * r.metric("diagnostic PD / 4, push along -x: force error RMS, free-floating"));
  // The two models really differ at the seed's posture (joint 1 sees about half the inertia).
  EXPECT_LT(r.metric("H_g / H_m, joint 1 (diagonal, seed's posture)"), 0.7);
}

TEST(SimScenarios, ThePlantsEnergyErrorInFreeMotionIsSmallAndFirstOrder) {
  const ScenarioResult r = find_scenario("energy").run(options("energy", 1.0));
  // At the joints' working speeds (measured 1.2 and 2.1 rad/s peak) the 10 kHz step keeps the
  // energy error over 1 s at 9.2e-6 and 1.0e-4 of the peak kinetic energy (bound: 3e-4) ...
  for (const std::string robot : {"YuMi arm, no gravity, pushed", "air-floating robot, pushed"}) {
    EXPECT_GT(r.metric(robot + ": peak joint speed"), 0.5) << robot;  // it did move
    EXPECT_LT(r.metric(robot + ": largest energy error / peak kinetic energy"), 3e-4) << robot;
    // ... and the error is first order: it halves with the step.
    EXPECT_NEAR(r.metric(robot + ": error ratio step / half step"), 2.0, 0.3) << robot;
  }
  // A frictionless free fall whirls the wrist (58 rad/s): measured 0.13 % over 1 s, bound 1 %.
  EXPECT_LT(r.metric("YuMi arm, falling under gravity: largest energy error / peak kinetic energy"),
            1e-2);
}

TEST(SimScenarios, ResultsSectionsAreReplacedNotDuplicated) {
  const std::filesystem::path file =
      std::filesystem::path(ltp::test_paths::out_dir()) / "results.md";
  std::ofstream(file) << "# Results\n\nintro\n";
  ScenarioResult r;
  r.name = "x";
  r.title = "first";
  update_results_file(file, r);
  r.title = "second";
  update_results_file(file, r);
  std::ifstream in(file);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(text.find("first"), std::string::npos);
  EXPECT_NE(text.find("second"), std::string::npos);
  EXPECT_NE(text.find("intro"), std::string::npos);
  EXPECT_EQ(text.find("ltp-sim:x begin"), text.rfind("ltp-sim:x begin"));
}

TEST(SimScenarios, APipeInAMetricIsEscapedInItsTableCell) {
  ScenarioResult r;
  r.name = "x";
  r.metrics.push_back({"mean |tau|", 1.0, "Nm", "a|b"});
  const std::string md = markdown_section(r);
  EXPECT_NE(md.find("| mean \\|tau\\| | 1 | Nm | a\\|b |"), std::string::npos) << md;
}

TEST(SimScenarios, BadConfigsNameFileLineAndKey) {
  const std::filesystem::path dir = std::filesystem::path(ltp::test_paths::out_dir()) / "configs";
  std::filesystem::create_directories(dir);
  const std::string src = ltp::source_tree::root();
  auto write = [&](const std::string& name, const std::string& text) {
    std::ofstream(dir / name) << text;
    return dir / name;
  };
  const std::string head = "robot: " + src + "/models/yumi_arm/yumi_arm.yaml\nplant: " + src +
                           "/sim/config/yumi_arm_plant.yaml\n";
  struct Case {
    std::string text, expected;
  };
  const Case cases[] = {
      {head + "initial_position_rad: [0, 0, 0]\n", "bad.yaml:3:"},  // wrong count
      {head + "initial_position_rad: [0, 0, 0, 0, 0, 0, 0]\nbus: {profil: fd}\n",
       "bus.profil: unknown key"},
      {head + "initial_position_rad: [0, 0, 0, 0, 0, 0, 0]\nhost_cycle_s: fast\n",
       "host_cycle_s: expected a number"},
      {head + "initial_position_rad: [0, 0, 0, 0, 0, 0, 0]\nadmittance: {inertia_scale: 0.3}\n",
       "admittance.inertia_scale"},
      {"plant: x.yaml\n", "robot: missing"},
      {head + "initial_position_rad: [0, 0, 0, 0, 0, 0, 0]\nboard: {kp_nm_rad: 10.0}\n",
       "kp_nm_rad and kd_nms_rad go together"},
      {head + "initial_position_rad: [0, 0, 0, 0, 0, 0, 0]\nboard: {kp_nm_rad: -1.0, kd_nms_rad: "
              "1.0}\n",
       "board.kp_nm_rad"},
      {head + "initial_position_rad: [0, 0, 0, 0, 0, 0, 0]\nfixed_base_robot: " + src +
           "/models/yumi_arm/yumi_arm.yaml\n",
       "fixed_base_robot: the robot's base is already fixed"},
  };
  for (const Case& c : cases) {
    const auto path = write("bad.yaml", c.text);
    try {
      load_sim_config(path);
      ADD_FAILURE() << "accepted:\n" << c.text;
    } catch (const SimConfigError& e) {
      EXPECT_NE(std::string(e.what()).find(c.expected), std::string::npos) << e.what();
    }
  }
}

int run(const std::string& args) {
  const int status = std::system(
      (std::string(ltp::test_paths::program()) + " " + args + " > /dev/null 2>&1").c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

TEST(SimScenarios, TheCommandLineSaysWhatIsWrongWithExitCodes) {
  EXPECT_EQ(run("list"), 0);
  EXPECT_EQ(run(""), 2);
  EXPECT_EQ(run("fly"), 2);
  EXPECT_EQ(run("run demo --duration soon"), 2);
  EXPECT_EQ(run("run demo --seed -1"), 2);
  EXPECT_EQ(run("run nosuch"), 1);
  EXPECT_EQ(run("run demo --config /nonexistent.yaml"), 1);
  // fig8 on a config without the fixed-base comparison model.
  EXPECT_EQ(run("run fig8 --no-plot --out " + std::string(ltp::test_paths::out_dir()) +
                "/fig8-bad --config " + ltp::source_tree::root() + "/sim/config/demo.yaml"),
            1);
  // A run too short to measure its figures (fig4's ramp never starts the wrist in 2 s; the
  // demo's estimate in 1 ms) is a failure, not nan figures with exit 0 (issue 14).
  EXPECT_EQ(run("run fig4 --duration 2 --no-plot --out " + std::string(ltp::test_paths::out_dir()) +
                "/fig4-short"),
            1);
  EXPECT_EQ(run("run demo --duration 0.001 --no-plot --out " +
                std::string(ltp::test_paths::out_dir()) + "/demo-short"),
            1);
}

}  // namespace
}  // namespace ltp::sim::app
