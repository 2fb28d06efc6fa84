// The operator's hand (the ground truth of external torque) and the stiff wall.
#include <algorithm>
#include <cmath>
#include <memory>

#include <gtest/gtest.h>

#include "ltp/sim/plant/operator_hand.hpp"
#include "ltp/sim/plant/plant.hpp"
#include "ltp/sim/plant/wall_contact.hpp"
#include "plant_fixtures.hpp"

namespace ltp::sim {
namespace {

using test::PlanarChainModel;

TEST(OperatorHand, ScriptIsPiecewiseLinearAndHoldsItsEnds) {
  const std::vector<TimedVector> script = {
      {1.0, {0.0, 0.0, 0.0}}, {2.0, {1.0, -2.0, 0.5}}, {4.0, {1.0, 0.0, 0.5}}};
  ScriptSample s = sample_script(script, 0.0);
  EXPECT_EQ(s.value, Eigen::Vector3d(0.0, 0.0, 0.0));
  EXPECT_EQ(s.rate_per_s, Eigen::Vector3d::Zero());
  s = sample_script(script, 1.5);
  EXPECT_TRUE(s.value.isApprox(Eigen::Vector3d(0.5, -1.0, 0.25)));
  EXPECT_TRUE(s.rate_per_s.isApprox(Eigen::Vector3d(1.0, -2.0, 0.5)));
  s = sample_script(script, 3.0);
  EXPECT_TRUE(s.value.isApprox(Eigen::Vector3d(1.0, -1.0, 0.5)));
  EXPECT_TRUE(s.rate_per_s.isApprox(Eigen::Vector3d(0.0, 1.0, 0.0)));
  s = sample_script(script, 9.0);
  EXPECT_EQ(s.value, Eigen::Vector3d(1.0, 0.0, 0.5));
  EXPECT_EQ(s.rate_per_s, Eigen::Vector3d::Zero());
}

TEST(OperatorHand, RejectsScriptsThatGoBackInTime) {
  OperatorHandParameters p;
  p.stiffness_n_m = 100.0;
  p.waypoints = {{0.0, Eigen::Vector3d::Zero()}, {0.0, Eigen::Vector3d::Ones()}};
  EXPECT_THROW(OperatorHand(p, Eigen::Vector3d::Zero()), std::invalid_argument);
  p.waypoints.clear();
  EXPECT_THROW(OperatorHand(p, Eigen::Vector3d::Zero()), std::invalid_argument);
}

OperatorHandParameters spring_hand(int link, const Eigen::Vector3d& point, double k, double d,
                                   std::vector<TimedVector> path, bool relative) {
  OperatorHandParameters hand;
  hand.grasp = AttachmentPoint{link, point};
  hand.mode = OperatorHandParameters::Mode::path;
  hand.stiffness_n_m = k;
  hand.damping_ns_m = d;
  hand.path_relative_to_start = relative;
  hand.waypoints = std::move(path);
  return hand;
}

TEST(PlantHand, ReportedForceIsTheSpringDamperBetweenHandAndGraspPoint) {
  auto model = std::make_shared<PlanarChainModel>(std::vector<double>{0.4, 0.3},
                                                  std::vector<double>{2.0, 1.0}, 9.81);
  PlantParameters p = test::plant_with_joints(2, test::harmonic_drive_friction());
  const double k = 500.0, d = 20.0;
  p.hand = spring_hand(1, model->tip(1), k, d,
                       {{0.0, {0.0, 0.0, 0.0}}, {0.5, {0.05, 0.10, 0.0}}, {1.0, {-0.1, 0.1, 0.0}}},
                       true);
  Plant plant(model, p, Eigen::Vector2d(-0.3, 0.6));
  const Eigen::Vector3d start = model->point_position_m(1, model->tip(1), plant.position());
  PointJacobian jacobian(3, 2);
  double largest_force_n = 0.0;
  for (int i = 0; i < 10000; ++i) {
    plant.step();
    const Eigen::VectorXd& q = plant.position();
    const Eigen::Vector3d hand_at = plant.hand()->hand_position_m(plant.time_s());
    EXPECT_TRUE(hand_at.isApprox(start + sample_script(p.hand->waypoints, plant.time_s()).value));
    const Eigen::Vector3d grasp = model->point_position_m(1, model->tip(1), q);
    model->point_jacobian(1, model->tip(1), q, jacobian);
    const Eigen::Vector3d spring_damper =
        k * (hand_at - grasp) + d * (sample_script(p.hand->waypoints, plant.time_s()).rate_per_s -
                                     jacobian * plant.velocity());
    // The step linearises the stretch over one step: agreement to O(h).
    ASSERT_LT((plant.hand_force_n() - spring_damper).norm(), 0.02) << "t = " << plant.time_s();
    largest_force_n = std::max(largest_force_n, plant.hand_force_n().norm());
  }
  EXPECT_GT(largest_force_n, 5.0);  // the hand did pull the arm around
}

TEST(PlantHand, ArmAtRestOnTheHandCarriesItsGravityThroughTheHand) {
  auto model =
      std::make_shared<PlanarChainModel>(std::vector<double>{0.5}, std::vector<double>{1.0}, 9.81);
  PlantParameters p = test::plant_with_joints(1, std::nullopt);
  p.hand = spring_hand(0, model->tip(0), 300.0, 30.0, {{0.0, {0.45, 0.05, 0.0}}}, false);
  Plant plant(model, p, Eigen::VectorXd::Zero(1));
  for (int i = 0; i < 50000; ++i) plant.step();
  Eigen::VectorXd gravity(1);
  model->bias_torque_nm(plant.position(), Eigen::VectorXd::Zero(1), gravity);
  EXPECT_LT(std::abs(plant.velocity()[0]), 1e-6);
  EXPECT_NEAR(plant.hand_torque_nm()[0], gravity[0], 1e-6 * std::abs(gravity[0]));
  EXPECT_GT(std::abs(gravity[0]), 1.0);
}

// One horizontal 0.3 m link with 1 kg at the tip (1 kg at the tip, effective), pushed by the
// hand with a constant 10 N against a wall 1 cm above the tip's start.
struct WallRun {
  double final_penetration_m;
  double early_deviation_m;  // largest |penetration - F/k| in the first 50 ms of contact
  double late_deviation_m;   // the same in the last 50 ms
  double smallest_normal_force_n;
};

WallRun push_into_wall(double stiffness_n_m, double damping_ns_m, double push_n) {
  auto model =
      std::make_shared<PlanarChainModel>(std::vector<double>{0.3}, std::vector<double>{1.0}, 0.0);
  PlantParameters p = test::plant_with_joints(1, std::nullopt);
  OperatorHandParameters hand;
  hand.grasp = AttachmentPoint{0, model->tip(0)};
  hand.mode = OperatorHandParameters::Mode::force_profile;
  hand.waypoints = {{0.0, {0.0, push_n, 0.0}}};
  p.hand = hand;
  WallParameters wall;
  wall.contact = AttachmentPoint{0, model->tip(0)};
  wall.normal = Eigen::Vector3d(0.0, -1.0, 0.0);  // solid where y > 0.01
  wall.offset_m = -0.01;
  wall.stiffness_n_m = stiffness_n_m;
  wall.damping_ns_m = damping_ns_m;
  p.walls = {wall};
  Plant plant(model, p, Eigen::VectorXd::Zero(1));
  WallRun run{0.0, 0.0, 0.0, INFINITY};
  const double rest_m = push_n / stiffness_n_m;
  int contact_steps = 0;
  const int total_steps = 20000;
  for (int i = 0; i < total_steps; ++i) {
    plant.step();
    const double penetration = wall.offset_m - wall.normal.dot(model->point_position_m(
                                                   0, model->tip(0), plant.position()));
    run.smallest_normal_force_n =
        std::min(run.smallest_normal_force_n, plant.wall_force_n(0).dot(wall.normal));
    if (penetration > 0.0 || contact_steps > 0) ++contact_steps;
    if (contact_steps > 0 && contact_steps <= 500) {
      run.early_deviation_m = std::max(run.early_deviation_m, std::abs(penetration - rest_m));
    }
    if (i >= total_steps - 500) {
      run.late_deviation_m = std::max(run.late_deviation_m, std::abs(penetration - rest_m));
    }
    run.final_penetration_m = penetration;
  }
  return run;
}

TEST(PlantWall, PushedPointSettlesAtForceOverStiffness) {
  const WallRun run = push_into_wall(1e5, 50.0, 10.0);
  EXPECT_NEAR(run.final_penetration_m, 10.0 / 1e5, 0.01 * 10.0 / 1e5);
  EXPECT_LT(run.late_deviation_m, 0.1 * run.early_deviation_m);
  EXPECT_GE(run.smallest_normal_force_n, 0.0);
}

TEST(PlantWall, StaysStableBeyondTheExplicitStepLimit) {
  // 1e9 N/m on 1 kg: omega h = 3.2 at 10 kHz, where explicit (symplectic) Euler diverges
  // (it needs omega h < 2). The implicit contact must still settle, without damping of its own.
  const WallRun run = push_into_wall(1e9, 0.0, 10.0);
  EXPECT_NEAR(run.final_penetration_m, 10.0 / 1e9, 0.01 * 10.0 / 1e9);
  EXPECT_LE(run.late_deviation_m, run.early_deviation_m);
}

TEST(PlantWall, NeverPulls) {
  // A point released 2 mm inside a heavily damped wall is pushed out; a Kelvin-Voigt contact
  // would pull on it as it leaves (c v beats k d); this one must not.
  auto model =
      std::make_shared<PlanarChainModel>(std::vector<double>{0.3}, std::vector<double>{1.0}, 0.0);
  PlantParameters p = test::plant_with_joints(1, std::nullopt);
  WallParameters wall;
  wall.contact = AttachmentPoint{0, model->tip(0)};
  wall.normal = Eigen::Vector3d(0.0, 1.0, 0.0);  // solid where y < 0
  wall.offset_m = 0.0;
  wall.stiffness_n_m = 1e5;
  wall.damping_ns_m = 2e3;
  p.walls = {wall};
  Plant plant(model, p, Eigen::VectorXd::Constant(1, -0.002 / 0.3));
  bool left_the_wall = false;
  for (int i = 0; i < 5000; ++i) {
    plant.step();
    ASSERT_GE(plant.wall_force_n(0).y(), 0.0) << "step " << i;
    if (plant.velocity()[0] > 0.0 && plant.wall_force_n(0).y() == 0.0) left_the_wall = true;
  }
  EXPECT_TRUE(left_the_wall);
  EXPECT_GT(plant.velocity()[0], 0.0);
}

}  // namespace
}  // namespace ltp::sim
