// The integrator: the test model itself against closed forms, energy in free motion (the
// figures docs/simulation.md reports), determinism, a free-floating base, bad input.
#include <algorithm>
#include <cmath>
#include <iostream>
#include <memory>

#include <gtest/gtest.h>

#include "ltp/sim/plant/plant.hpp"
#include "plant_fixtures.hpp"

namespace ltp::sim {
namespace {

using test::PlanarChainModel;

TEST(PlanarChainModel, MatchesTheClosedFormDoublePendulum) {
  const double m1 = 2.0, m2 = 1.5, l1 = 0.7, l2 = 0.4, g = 9.81;
  const PlanarChainModel model({l1, l2}, {m1, m2}, g);
  const Eigen::Vector2d q(0.3, -1.1), qd(0.8, -1.7);
  Eigen::MatrixXd mass(2, 2);
  Eigen::VectorXd bias(2);
  model.mass_matrix(q, mass);
  model.bias_torque_nm(q, qd, bias);
  const double c2 = std::cos(q[1]), s2 = std::sin(q[1]);
  EXPECT_NEAR(mass(0, 0), (m1 + m2) * l1 * l1 + m2 * l2 * l2 + 2 * m2 * l1 * l2 * c2, 1e-12);
  EXPECT_NEAR(mass(0, 1), m2 * l2 * l2 + m2 * l1 * l2 * c2, 1e-12);
  EXPECT_NEAR(mass(1, 0), mass(0, 1), 1e-12);
  EXPECT_NEAR(mass(1, 1), m2 * l2 * l2, 1e-12);
  const double g1 = (m1 + m2) * g * l1 * std::cos(q[0]) + m2 * g * l2 * std::cos(q[0] + q[1]);
  const double g2 = m2 * g * l2 * std::cos(q[0] + q[1]);
  EXPECT_NEAR(bias[0], -m2 * l1 * l2 * s2 * (2 * qd[0] * qd[1] + qd[1] * qd[1]) + g1, 1e-12);
  EXPECT_NEAR(bias[1], m2 * l1 * l2 * s2 * qd[0] * qd[0] + g2, 1e-12);
}

// Largest |E(t) - E(0)| over a free swing, relative to the energy scale sum m g l.
double relative_energy_error(const std::vector<double>& lengths, const std::vector<double>& masses,
                             const Eigen::VectorXd& q0, double step_s, double duration_s) {
  auto model = std::make_shared<PlanarChainModel>(lengths, masses, 9.81);
  PlantParameters p = test::plant_with_joints(lengths.size(), std::nullopt);
  p.step_s = step_s;
  Plant plant(model, p, q0);
  const double e0 = model->potential_energy_j(q0);
  double scale = 0.0;
  for (std::size_t i = 0; i < lengths.size(); ++i) scale += masses[i] * 9.81 * lengths[i];
  double worst = 0.0;
  const auto steps = static_cast<long>(std::lround(duration_s / step_s));
  for (long i = 0; i < steps; ++i) {
    plant.step();
    const double e = model->kinetic_energy_j(plant.position(), plant.velocity()) +
                     model->potential_energy_j(plant.position());
    worst = std::max(worst, std::abs(e - e0));
  }
  return worst / scale;
}

TEST(PlantEnergy, PendulumFreeSwingKeepsItsEnergyToFirstOrder) {
  const Eigen::VectorXd start = Eigen::VectorXd::Zero(1);  // horizontal, at rest
  const double at_10khz = relative_energy_error({1.0}, {1.0}, start, 1e-4, 10.0);
  const double at_20khz = relative_energy_error({1.0}, {1.0}, start, 5e-5, 10.0);
  std::cout << "pendulum, 10 s: largest energy error " << at_10khz << " (10 kHz), " << at_20khz
            << " (20 kHz) of m g l\n";
  EXPECT_LT(at_10khz, 1e-3);
  // Symplectic Euler: a bounded error proportional to the step.
  EXPECT_NEAR(at_10khz / at_20khz, 2.0, 0.3);
}

TEST(PlantEnergy, DoublePendulumFreeSwingKeepsItsEnergyToFirstOrder) {
  const Eigen::Vector2d start(0.0, 0.0);  // both links horizontal: a chaotic swing
  const double at_10khz = relative_energy_error({0.5, 0.5}, {1.0, 1.0}, start, 1e-4, 10.0);
  const double at_20khz = relative_energy_error({0.5, 0.5}, {1.0, 1.0}, start, 5e-5, 10.0);
  std::cout << "double pendulum, 10 s: largest energy error " << at_10khz << " (10 kHz), "
            << at_20khz << " (20 kHz) of sum m g l\n";
  EXPECT_LT(at_10khz, 5e-3);
  EXPECT_NEAR(at_10khz / at_20khz, 2.0, 0.5);
}

PlantParameters noisy_teach_plant(uint64_t seed) {
  PlantParameters p = test::plant_with_joints(2, test::harmonic_drive_friction());
  p.seed = seed;
  for (PlantJoint& j : p.joints) j.current_sensor.noise_stddev_a = 0.01;
  OperatorHandParameters hand;
  hand.grasp = AttachmentPoint{1, Eigen::Vector3d(0.3, 0.0, 0.0)};
  hand.stiffness_n_m = 400.0;
  hand.damping_ns_m = 15.0;
  hand.waypoints = {{0.0, {0.0, 0.0, 0.0}}, {0.3, {0.1, -0.1, 0.0}}};
  p.hand = hand;
  return p;
}

struct Trace {
  std::vector<double> positions;
  std::vector<int32_t> current_counts;
};

Trace run_trace(uint64_t seed) {
  auto model = std::make_shared<PlanarChainModel>(std::vector<double>{0.4, 0.3},
                                                  std::vector<double>{2.0, 1.0}, 9.81);
  Plant plant(model, noisy_teach_plant(seed), Eigen::Vector2d(-1.2, 0.4));
  Trace trace;
  for (int i = 0; i < 3000; ++i) {
    // A gravity-ish feedforward from the sensed current, so the noise reaches the motion.
    const int32_t c0 = plant.sample_current_counts(0);
    const int32_t c1 = plant.sample_current_counts(1);
    plant.command_current_a(0, 1.5 + 1e-3 * c0 * 0.01);
    plant.command_current_a(1, 0.3 + 1e-3 * c1 * 0.01);
    plant.step();
    trace.positions.push_back(plant.position()[0]);
    trace.positions.push_back(plant.position()[1]);
    trace.current_counts.push_back(c0);
    trace.current_counts.push_back(c1);
  }
  return trace;
}

TEST(PlantDeterminism, SameSeedGivesTheSameRunBitForBit) {
  const Trace a = run_trace(11);
  const Trace b = run_trace(11);
  const Trace c = run_trace(12);
  EXPECT_EQ(a.positions, b.positions);  // exact equality of doubles, on purpose
  EXPECT_EQ(a.current_counts, b.current_counts);
  EXPECT_NE(a.current_counts, c.current_counts);
  EXPECT_NE(a.positions, c.positions);
}

TEST(PlantFloatingBase, ArmMotionMovesTheBaseAndKeepsLinearMomentum) {
  // Seed 001's setting: a planar base floating on air (no gravity in the plane), an arm
  // driven by its motors. Nothing outside pushes, so the linear momentum stays zero while
  // the base recoils.
  auto model = std::make_shared<PlanarChainModel>(std::vector<double>{0.3, 0.25},
                                                  std::vector<double>{1.0, 0.8}, 0.0, true,
                                                  test::FloatingBase{8.0, 0.3});
  PlantParameters p = test::plant_with_joints(2, test::harmonic_drive_friction());
  p.free_coordinates = 3;
  Eigen::VectorXd q0 = Eigen::VectorXd::Zero(5);
  q0[3] = 0.7;
  q0[4] = -1.2;
  Plant plant(model, p, q0);
  Eigen::MatrixXd mass(5, 5);
  double largest_momentum = 0.0, largest_arm_speed = 0.0;
  for (int i = 0; i < 10000; ++i) {
    const double t = plant.time_s();
    plant.command_current_a(0, 0.8 * std::sin(2.0 * 3.14159 * 1.5 * t));
    plant.command_current_a(1, -0.6 * std::cos(2.0 * 3.14159 * 2.0 * t));
    plant.step();
    model->mass_matrix(plant.position(), mass);
    const Eigen::VectorXd momentum = mass * plant.velocity();
    largest_momentum = std::max(largest_momentum, momentum.head<2>().norm());
    largest_arm_speed = std::max(largest_arm_speed, plant.velocity().tail<2>().norm());
  }
  const double base_travel_m = plant.position().head<2>().norm();
  std::cout << "floating base: travel " << base_travel_m << " m, largest |p| " << largest_momentum
            << " N s, largest arm speed " << largest_arm_speed << " rad/s\n";
  EXPECT_GT(base_travel_m, 1e-3);
  EXPECT_GT(largest_arm_speed, 0.5);
  // The arm's own momentum is of order m l qd ~ 1 N s; first-order drift must stay far below.
  EXPECT_LT(largest_momentum, 1e-3);
}

TEST(Plant, RejectsBadInputAndKeepsItsState) {
  auto model = std::make_shared<PlanarChainModel>(std::vector<double>{0.4, 0.3},
                                                  std::vector<double>{2.0, 1.0}, 9.81);
  // The model has 2 coordinates; 3 joints do not fit it.
  EXPECT_THROW(Plant(model, test::plant_with_joints(3, std::nullopt), Eigen::VectorXd::Zero(3)),
               std::invalid_argument);
  EXPECT_THROW(Plant(model, test::plant_with_joints(2, std::nullopt), Eigen::VectorXd::Zero(3)),
               std::invalid_argument);
  EXPECT_THROW(
      Plant(model, test::plant_with_joints(2, std::nullopt), Eigen::Vector2d(0.0, std::nan(""))),
      std::invalid_argument);
  EXPECT_THROW(Plant(nullptr, test::plant_with_joints(2, std::nullopt), Eigen::VectorXd::Zero(2)),
               std::invalid_argument);
  PlantParameters hand_on_missing_link = test::plant_with_joints(2, std::nullopt);
  hand_on_missing_link.hand = OperatorHandParameters{};
  hand_on_missing_link.hand->grasp.link = 5;
  hand_on_missing_link.hand->stiffness_n_m = 100.0;
  hand_on_missing_link.hand->waypoints = {{0.0, Eigen::Vector3d::Zero()}};
  EXPECT_THROW(Plant(model, hand_on_missing_link, Eigen::VectorXd::Zero(2)), std::invalid_argument);
  PlantParameters bad_step = test::plant_with_joints(2, std::nullopt);
  bad_step.step_s = 0.0;
  EXPECT_THROW(Plant(model, bad_step, Eigen::VectorXd::Zero(2)), std::invalid_argument);

  Plant plant(model, test::plant_with_joints(2, std::nullopt), Eigen::VectorXd::Zero(2));
  plant.command_current_a(1, 0.2);
  EXPECT_THROW(plant.command_current_a(2, 0.1), std::out_of_range);
  EXPECT_THROW(plant.command_current_a(1, std::nan("")), std::invalid_argument);
  EXPECT_THROW(plant.read_encoder(7), std::out_of_range);
  EXPECT_DOUBLE_EQ(plant.motor(1).commanded_current_a(), 0.2);
  plant.step();
  EXPECT_DOUBLE_EQ(plant.motor_torque_nm()[1], 0.2 * 5.0);
}

}  // namespace
}  // namespace ltp::sim
