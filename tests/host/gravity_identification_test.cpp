// host/identify gravity_identification: the plan's postures and the payload fit, on synthetic
// estimates made with the dynamics' own gravity (from the composite inertias, not the fit's
// Jacobian regressor), so the two ways of computing a payload's torques check each other. The
// firmware-in-the-loop run is SimScenarios.IdentifyGravityFindsTheToolAtTheFlange.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iterator>
#include <random>
#include <string>
#include <vector>

#include "ltp/host/dynamics.hpp"
#include "ltp/host/model_loader.hpp"
#include "ltp/identify/config_update.hpp"
#include "ltp/identify/gravity_identification.hpp"
#include "test_support.hpp"

namespace ltp::identify {
namespace {

const host::Vector3 kCom{0.02, -0.01, 0.05};

// What the boards' observers see at posture q with the friction cancelled: the gravity the
// host's model lacks, -(G_true - G_model), plus optional noise.
host::VectorX estimate(const host::Model& truth, const host::Model& model, const host::VectorX& q) {
  host::Data dt(truth), dm(model);
  host::forward_kinematics(truth, dt, q);
  host::mass_matrix(truth, dt);
  host::gravity(truth, dt);
  host::forward_kinematics(model, dm, q);
  host::mass_matrix(model, dm);
  host::gravity(model, dm);
  return -(dt.G - dm.G);
}

std::vector<GravitySample> samples_for(const GravityPlan& plan, const host::Model& truth,
                                       const host::Model& model, double noise_nm) {
  std::mt19937 random(7);
  std::normal_distribution<double> noise(0.0, noise_nm);
  std::vector<GravitySample> out;
  for (std::size_t k = 0; k < plan.postures_rad.size(); ++k) {
    for (const double t : {plan.up_leg_middle_s[k], plan.down_leg_middle_s[k]}) {
      GravitySample s;
      s.time_s = t;
      s.position_rad = plan.postures_rad[k];
      s.external_nm = estimate(truth, model, s.position_rad);
      for (int j = 0; j < s.external_nm.size(); ++j) s.external_nm[j] += noise(random);
      out.push_back(s);
    }
  }
  return out;
}

TEST(GravityPlan, EveryPostureAndItsSweepStayInsideTheLimits) {
  const host::Model model = host::test::load("yumi_arm/yumi_arm.yaml");
  const int n = model.actuated_joints();
  const host::VectorX start = host::VectorX::Zero(n);
  const GravityPlanSettings s;
  const GravityPlan plan = plan_gravity(model, start, s);
  ASSERT_EQ(plan.postures_rad.size(), static_cast<std::size_t>(s.postures));
  EXPECT_EQ(plan.waypoint_positions_rad.size(), 1u + 3u * static_cast<std::size_t>(s.postures));
  for (const host::VectorX& q : plan.waypoint_positions_rad) {
    for (int j = 0; j < n; ++j) {
      EXPECT_GE(q[j], model.actuated(j).limits.position_min_rad) << "joint " << j;
      EXPECT_LE(q[j], model.actuated(j).limits.position_max_rad) << "joint " << j;
    }
  }
  for (std::size_t k = 1; k < plan.waypoint_times_s.size(); ++k)
    EXPECT_GT(plan.waypoint_times_s[k], plan.waypoint_times_s[k - 1]);
  // The postures differ (the fit needs the flange turned against gravity).
  EXPECT_GT((plan.postures_rad[1] - plan.postures_rad[2]).norm(), 0.3);
}

TEST(GravityPlan, AJointWithNoRoomForTheSweepIsNamed) {
  host::Model model = host::test::load("yumi_arm/yumi_arm.yaml");
  model.joints[2].limits.position_min_rad = 0.0;
  model.joints[2].limits.position_max_rad = 0.1;
  try {
    plan_gravity(model, host::VectorX::Zero(model.actuated_joints()), GravityPlanSettings{});
    FAIL() << "a joint with a 0.1 rad range took a +-0.1 rad sweep";
  } catch (const GravityIdentificationError& e) {
    EXPECT_NE(std::string(e.what()).find("joint 3"), std::string::npos) << e.what();
  }
}

TEST(PayloadFit, FindsAHalfKilogramToolFromTheDynamicsGravity) {
  const host::Model model = host::test::load("yumi_arm/yumi_arm.yaml");
  const int frame = model.end_effector_frame;
  const host::Model truth = host::with_point_mass(model, frame, 0.5, kCom);
  EXPECT_NEAR(truth.total_mass_kg() - model.total_mass_kg(), 0.5, 1e-12);
  const GravityPlan plan =
      plan_gravity(model, host::VectorX::Zero(model.actuated_joints()), GravityPlanSettings{});
  const PayloadFit fit = fit_payload(model, frame, plan, samples_for(plan, truth, model, 0.0));
  EXPECT_NEAR(fit.mass_kg, 0.5, 1e-9);
  EXPECT_NEAR((fit.com_m - kCom).norm(), 0.0, 1e-9);
  EXPECT_TRUE(fit.payload_found);
  EXPECT_LT(fit.residual_after_rms_nm, 1e-9);
  EXPECT_GT(fit.residual_before_rms_nm, 0.1);
}

TEST(PayloadFit, WithNoiseStaysCloseAndWithoutAPayloadSaysSo) {
  const host::Model model = host::test::load("yumi_arm/yumi_arm.yaml");
  const int frame = model.end_effector_frame;
  const GravityPlan plan =
      plan_gravity(model, host::VectorX::Zero(model.actuated_joints()), GravityPlanSettings{});
  const host::Model truth = host::with_point_mass(model, frame, 0.5, kCom);
  const PayloadFit noisy = fit_payload(model, frame, plan, samples_for(plan, truth, model, 0.01));
  EXPECT_NEAR(noisy.mass_kg, 0.5, 0.02);
  EXPECT_LT((noisy.com_m - kCom).norm(), 0.005);
  const PayloadFit bare = fit_payload(model, frame, plan, samples_for(plan, model, model, 0.01));
  EXPECT_FALSE(bare.payload_found) << "mass " << bare.mass_kg << " sigma " << bare.mass_std_kg;
  EXPECT_EQ(bare.com_m, host::Vector3::Zero());
}

TEST(PayloadFit, APostureWithoutSamplesIsRefusedByNumber) {
  const host::Model model = host::test::load("yumi_arm/yumi_arm.yaml");
  const GravityPlan plan =
      plan_gravity(model, host::VectorX::Zero(model.actuated_joints()), GravityPlanSettings{});
  std::vector<GravitySample> samples = samples_for(plan, model, model, 0.0);
  samples.erase(samples.begin() + 2, samples.begin() + 4);  // posture 2's two legs
  try {
    fit_payload(model, model.end_effector_frame, plan, samples);
    FAIL() << "fitted with a posture missing";
  } catch (const GravityIdentificationError& e) {
    EXPECT_NE(std::string(e.what()).find("posture 2"), std::string::npos) << e.what();
  }
}

std::string yumi_config_text() {
  std::ifstream in(host::test::model_path("yumi_arm/yumi_arm.yaml"));
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

host::Model load_text(const std::string& text) {
  return host::load_robot_from_config_text(text, "payload.yaml", host::test::model_path("yumi_arm"))
      .model;
}

// What identify gravity writes (update_payload) the loader reads back as the same tool.
TEST(ConfigPayload, TheWrittenPayloadLoadsOntoTheFlangeBody) {
  const host::Model bare = host::test::load("yumi_arm/yumi_arm.yaml");
  const double com[3] = {0.02, -0.01, 0.05};
  std::vector<ChangedLine> changes;
  const std::string text = update_payload(yumi_config_text(), 0.5, com, "yumi_flange", &changes);
  ASSERT_EQ(changes.size(), 1u);
  EXPECT_EQ(changes[0].before, "");
  const host::Model model = load_text(text);
  ASSERT_TRUE(model.payload.has_value());
  EXPECT_EQ(model.payload->frame, model.find_frame("yumi_flange"));
  EXPECT_NEAR(model.total_mass_kg() - bare.total_mass_kg(), 0.5, 1e-12);
  const host::Model expected =
      host::with_point_mass(bare, model.find_frame("yumi_flange"), 0.5, kCom);
  const host::VectorX q = host::VectorX::Constant(model.actuated_joints(), 0.3);
  host::Data a(model), b(expected);
  for (auto [m, d] : {std::pair<const host::Model*, host::Data*>{&model, &a}, {&expected, &b}}) {
    host::forward_kinematics(*m, *d, q);
    host::mass_matrix(*m, *d);
    host::gravity(*m, *d);
  }
  EXPECT_LT((a.G - b.G).norm(), 1e-12);
  // Written again: the line is replaced, not added twice.
  std::vector<ChangedLine> again;
  const std::string twice = update_payload(text, 0.25, com, "yumi_flange", &again);
  ASSERT_EQ(again.size(), 1u);
  EXPECT_NE(again[0].before, "");
  EXPECT_NEAR(load_text(twice).total_mass_kg() - bare.total_mass_kg(), 0.25, 1e-12);
}

TEST(ConfigPayload, ABadPayloadIsRefusedWithItsLineAndReason) {
  const std::string base = yumi_config_text();
  const int line = static_cast<int>(std::count(base.begin(), base.end(), '\n')) + 1;
  for (const auto& [payload, reason] : std::vector<std::pair<std::string, std::string>>{
           {"{mass_kg: -0.5}", "payload.mass_kg = -0.5 is outside"},
           {"{mass_kg: 0.5, frame: gripper}", "payload.frame 'gripper' is not a link"},
           {"{mass_kg: 0.5, com_m: [0.1, 0.2]}", "payload.com_m must be a list of 3 numbers"},
           {"{mass_kg: 0.5, com_m: [0.1, .nan, 0]}", "must be finite"},
           {"{mass: 0.5}", "unknown key 'mass' in payload"},
           {"{com_m: [0, 0, 0]}", "payload.mass_kg must be given"},
           {"{mass_kg: 0.5, frame: world}", "payload"}}) {
    try {
      load_text(base + "payload: " + payload + "\n");
      FAIL() << payload << " loaded";
    } catch (const host::ModelError& e) {
      EXPECT_NE(std::string(e.what()).find("payload.yaml:" + std::to_string(line)),
                std::string::npos)
          << e.what();
      EXPECT_NE(std::string(e.what()).find(reason), std::string::npos)
          << payload << ": " << e.what();
    }
  }
}

TEST(ConfigPayload, AMultiLinePayloadIsNotRewritten) {
  const double com[3] = {0.0, 0.0, 0.05};
  const std::string text = yumi_config_text() + "payload:\n  mass_kg: 0.5\n";
  EXPECT_THROW(update_payload(text, 0.5, com, "yumi_flange"), ConfigUpdateError);
}
}  // namespace
}  // namespace ltp::identify
