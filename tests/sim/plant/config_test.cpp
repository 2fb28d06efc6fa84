// Plant parameters from YAML: the shipped example loads, and every kind of bad file gets an
// error naming the file, the line and the key.
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "ltp/sim/plant/plant_config.hpp"
#include "ltp/source_tree.hpp"

namespace ltp::sim {
namespace {

using ::testing::HasSubstr;
using ::testing::StartsWith;

TEST(PlantConfig, LoadsTheShippedSevenJointExample) {
  const PlantParameters p = load_plant_config(std::string(ltp::source_tree::root()) +
                                              "/sim/plant/config/seven_joint_arm.yaml");
  ASSERT_EQ(p.joints.size(), 7u);
  EXPECT_DOUBLE_EQ(p.step_s, 1e-4);
  EXPECT_EQ(p.seed, 1u);
  EXPECT_EQ(p.joints[0].name, "shoulder_1");
  // Overridden per joint, inherited from joint_defaults otherwise.
  EXPECT_DOUBLE_EQ(p.joints[0].friction->coulomb_nm, 2.0);
  EXPECT_DOUBLE_EQ(p.joints[0].friction->bristle_stiffness_nm_rad, 1.0e4);
  EXPECT_DOUBLE_EQ(p.joints[0].motor.current_limit_a, 8.0);
  EXPECT_DOUBLE_EQ(p.joints[4].friction->stiction_nm, 1.4);
  EXPECT_DOUBLE_EQ(p.joints[4].motor.current_limit_a, 4.0);
  EXPECT_EQ(p.joints[6].encoder.counts_per_turn, 1638400);
  ASSERT_TRUE(p.hand.has_value());
  EXPECT_EQ(p.hand->grasp.link, 6);
  EXPECT_EQ(p.hand->waypoints.size(), 5u);
  EXPECT_DOUBLE_EQ(p.hand->waypoints[2].value.y(), 0.10);
  ASSERT_EQ(p.walls.size(), 1u);
  EXPECT_DOUBLE_EQ(p.walls[0].stiffness_n_m, 1.0e5);
}

const char* kMinimal = R"(step_s: 1.0e-4
joint_defaults:
  friction:
    bristle_stiffness_nm_rad: 1.0e4
    bristle_damping_nms_rad: 40.0
    viscous_nms_rad: 0.5
    coulomb_nm: 1.0
    stiction_nm: 1.4
    stribeck_velocity_rad_s: 0.015
  motor: {torque_constant_nm_a: 0.05, gear_ratio: 100, current_limit_a: 4,
          current_loop_time_constant_s: 0, rotor_inertia_kgm2: 0}
  current_sensor: {lsb_a: 0.004, noise_stddev_a: 0.01, full_scale_counts: 2047}
  encoder: {counts_per_turn: 4096}
joints:
  - name: a
  - name: b
)";

std::string error_of(const std::string& text) {
  try {
    parse_plant_config(text, "arm.yaml");
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "no error";
}

TEST(PlantConfig, AMinimalConfigInheritsEverythingFromTheDefaults) {
  const PlantParameters p = parse_plant_config(kMinimal, "arm.yaml");
  ASSERT_EQ(p.joints.size(), 2u);
  EXPECT_EQ(p.joints[1].name, "b");
  EXPECT_DOUBLE_EQ(p.joints[1].friction->stiction_nm, 1.4);
  EXPECT_FALSE(p.hand.has_value());
}

TEST(PlantConfig, FrictionNoneMakesAFrictionlessJoint) {
  const PlantParameters p =
      parse_plant_config(std::string(kMinimal) + "  - name: c\n    friction: none\n", "arm.yaml");
  ASSERT_EQ(p.joints.size(), 3u);
  EXPECT_TRUE(p.joints[0].friction.has_value());
  EXPECT_FALSE(p.joints[2].friction.has_value());
}

TEST(PlantConfig, AnUnknownKeyIsAnErrorAtItsLine) {
  std::string text = kMinimal;
  text.replace(text.find("    coulomb_nm"), 14, "    colomb_nm");
  const std::string error = error_of(text);
  EXPECT_THAT(error, StartsWith("arm.yaml:7:5: "));
  EXPECT_THAT(error, HasSubstr("unknown key 'colomb_nm'"));
}

TEST(PlantConfig, AKeyGivenTwiceIsAnErrorNamingBothLines) {
  std::string text = kMinimal;
  text.replace(text.find("    coulomb_nm: 1.0\n"), 0, "    coulomb_nm: 2.0\n");
  const std::string error = error_of(text);
  EXPECT_THAT(error, StartsWith("arm.yaml:8:"));
  EXPECT_THAT(error, HasSubstr("key 'coulomb_nm' is given twice (lines 7 and 8)"));
}

TEST(PlantConfig, StictionBelowCoulombNamesTheJointAndTheField) {
  const std::string error =
      error_of(std::string(kMinimal) + "  - name: weak\n    friction: {stiction_nm: 0.5}\n");
  EXPECT_THAT(error, StartsWith("arm.yaml:17:"));
  EXPECT_THAT(error, HasSubstr("joint 'weak'"));
  EXPECT_THAT(error, HasSubstr("stiction_nm"));
}

TEST(PlantConfig, AValueOfTheWrongTypeIsAnErrorAtTheValue) {
  std::string text = kMinimal;
  text.replace(text.find("0.015"), 5, "fast");
  const std::string error = error_of(text);
  EXPECT_THAT(error, StartsWith("arm.yaml:9:30: "));
  EXPECT_THAT(error, HasSubstr("friction.stribeck_velocity_rad_s must be a finite number"));
}

TEST(PlantConfig, AMissingParameterSaysWhereToSetIt) {
  std::string text = kMinimal;
  text.replace(text.find("  encoder: {counts_per_turn: 4096}\n"), 35, "");
  const std::string error = error_of(text);
  EXPECT_THAT(error, StartsWith("arm.yaml:14:"));
  EXPECT_THAT(error, HasSubstr("encoder.counts_per_turn is missing"));
}

TEST(PlantConfig, SyntaxErrorsAndBadScriptsAreReportedWithTheirLine) {
  EXPECT_THAT(error_of("joints: [a, b\n"), StartsWith("arm.yaml:"));
  EXPECT_THAT(error_of("joints: [a, b\n"), HasSubstr("YAML syntax error"));
  const std::string backwards = std::string(kMinimal) +
                                "hand:\n  link: 1\n  point_in_link_m: [0, 0, 0]\n  mode: path\n"
                                "  stiffness_n_m: 100\n  damping_ns_m: 5\n  waypoints:\n"
                                "    - {time_s: 1.0, position_m: [0, 0, 0]}\n"
                                "    - {time_s: 0.5, position_m: [0, 0, 0]}\n";
  const std::string error = error_of(backwards);
  EXPECT_THAT(error, StartsWith("arm.yaml:25:"));
  EXPECT_THAT(error, HasSubstr("waypoints[1].time_s must be later"));
  EXPECT_THAT(error_of(std::string(kMinimal) + "seed: -3\n"),
              HasSubstr("seed must be a non-negative"));
  std::string slow = kMinimal;
  slow.replace(0, 14, "step_s: 1.0");
  EXPECT_THAT(error_of(slow), HasSubstr("step_s = 1.0"));
  EXPECT_THAT(error_of(std::string(kMinimal) + "seed: 1\nseed: 2\n"),
              HasSubstr("key 'seed' is given twice (lines 17 and 18)"));
}

TEST(PlantConfig, AMissingFileIsAClearError) {
  try {
    load_plant_config("/nonexistent/plant.yaml");
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_THAT(std::string(e.what()), HasSubstr("/nonexistent/plant.yaml: cannot open"));
  }
}

}  // namespace
}  // namespace ltp::sim
