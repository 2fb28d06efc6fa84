// End-effector wrench from joint torques: known wrenches through J^T on the fixed-base arms,
// bounded estimates at a singularity, and the free-floating robot of seed 001 with the
// generalized Jacobian (against the full floating-base dynamics).
#include <gtest/gtest.h>

#include <cmath>

#include "ltp/host/wrench.hpp"
#include "test_support.hpp"

namespace ltp::host {
namespace {

Vector6 random_wrench(std::mt19937& rng) {
  Vector6 f;
  for (int i = 0; i < 6; ++i) f[i] = std::uniform_real_distribution<double>(-20.0, 20.0)(rng);
  f.tail<3>() *= 0.1;  // moments of a few Nm
  return f;
}

class FixedBaseWrench : public ::testing::TestWithParam<const char*> {
 protected:
  Model model = test::load(GetParam());
};

// tau = J^T F for a known F: away from singularities the estimate is F itself.
TEST_P(FixedBaseWrench, RecoversAKnownWrenchAwayFromSingularities) {
  Data data(model);
  WrenchEstimator estimator(model);
  std::mt19937 rng(17);
  int checked = 0;
  for (int s = 0; s < 40; ++s) {
    const VectorX q = test::random_positions(model, rng);
    cycle_terms(model, data, q, VectorX::Zero(model.coordinates()));
    const Vector6 f = random_wrench(rng);
    const VectorX tau = data.J.transpose() * f;
    const Vector6 estimate = estimator.estimate(data, tau);
    if (estimator.damping() > 0.0) continue;  // near a singularity: the next test
    ++checked;
    EXPECT_LT((estimate - f).norm() / f.norm(), 1e-9) << "state " << s;
  }
  // The YuMi arm is small (0.5 m reach): about a quarter of random postures have a singular
  // value below the 0.04 threshold.
  EXPECT_GE(checked, 20);
}

// A 7-joint arm's torques span 7 dimensions, the wrenches only 6: torques outside the range of
// J^T (estimation noise, a push on the elbow) map to the least-squares wrench, whose J^T F is
// the projection of tau onto that range.
TEST_P(FixedBaseWrench, TorqueNoiseGivesTheLeastSquaresWrench) {
  Data data(model);
  WrenchEstimator estimator(model);
  std::mt19937 rng(19);
  VectorX tau;
  Vector6 f;
  do {  // a posture away from singularities
    const VectorX q = test::random_positions(model, rng);
    cycle_terms(model, data, q, VectorX::Zero(model.coordinates()));
    tau = test::random_vector(model.actuated_joints(), 1.0, rng);
    f = estimator.estimate(data, tau);
  } while (estimator.damping() > 0.0);
  // Normal equations of min |J^T F - tau|: J (J^T F - tau) = 0.
  EXPECT_LT((data.J * (data.J.transpose() * f - tau)).norm(), 1e-10 * tau.norm());
}

INSTANTIATE_TEST_SUITE_P(BundledRobots, FixedBaseWrench,
                         ::testing::Values("yumi_arm/yumi_arm.yaml", "panda/panda.yaml"));

// The Panda with joint 2 at zero has joints 1 and 3 on one line, and with joint 4 at zero also
// joint 5: three equal columns, rank 5, a true singularity of the 6-D wrench map. Approaching
// it, the undamped pseudo-inverse of J^T grows like 1 / s; the damped one stays bounded and
// still reproduces the torques it can explain.
TEST(FixedBaseWrenchSingularity, DampingGrowsNearASingularityAndKeepsTheEstimateBounded) {
  const Model model = test::load("panda/panda.yaml");
  Data data(model);
  WrenchSettings settings;
  WrenchEstimator estimator(model, settings);
  VectorX q(7);
  q << 0.3, 0.0, -0.2, -1.5, 0.1, 1.2, 0.4;
  double previous_damping = 0.0;
  std::mt19937 rng(23);
  for (const double q4 : {-1.5, -0.05, -5e-3, -5e-4, 0.0}) {
    q[3] = q4;
    cycle_terms(model, data, q, VectorX::Zero(7));
    // Torques that no wrench produces at the singular posture (joints 1 and 3 opposed), plus
    // the torques of a real wrench.
    const Vector6 applied = random_wrench(rng);
    VectorX tau = data.J.transpose() * applied;
    tau[0] += 0.1;
    tau[2] -= 0.1;
    const Vector6 f = estimator.estimate(data, tau);
    EXPECT_TRUE(f.allFinite());
    if (q4 == -1.5) {
      EXPECT_EQ(estimator.damping(), 0.0);
    } else {
      EXPECT_GT(estimator.damping(), previous_damping) << q4;  // grows as s shrinks
      // The damped least-squares bound |F| <= |J tau| / lambda^2 ...
      const double lambda2 = estimator.damping() * estimator.damping();
      EXPECT_LE(f.norm(), (data.J * tau).norm() / lambda2 * (1 + 1e-9));
      // ... and the torques of the real wrench are still explained.
      EXPECT_LT((data.J.transpose() * f - tau).norm(), 0.2 * tau.norm()) << q4;
    }
    previous_damping = estimator.damping();
  }
  EXPECT_LT(estimator.smallest_singular_value(), 1e-6);  // q2 = q4 = 0 is singular
  EXPECT_NEAR(estimator.damping(), settings.max_damping, 1e-6);
}

TEST(WrenchSettingsCheck, RejectsNegativeDamping) {
  const Model model = test::load("panda/panda.yaml");
  WrenchSettings s;
  s.max_damping = -1.0;
  EXPECT_THROW(WrenchEstimator(model, s), std::invalid_argument);
  WrenchEstimator e(model);
  Data data(model);
  cycle_terms(model, data, VectorX::Zero(7), VectorX::Zero(7));
  EXPECT_THROW(e.estimate(data, VectorX::Zero(6)), std::invalid_argument);
}

// Seed 001's air-floating robot: a wrench F at the end point, with no motor torque, makes the
// full floating-base dynamics M qdd + C qd + G = J^T F move base and arm. The arm's joints then
// obey H_g qdd_m + c_g = J_g^T F, so the torque a reaction force observer sees,
// tau = H_g qdd_m + c_g, gives F back through J_g; the fixed-base J_m gets it wrong.
TEST(FloatingBaseWrench, GeneralizedJacobianRecoversTheWrenchFromTheArmsMotion) {
  const Model model = test::load("air_floating_planar/air_floating_planar.yaml");
  const int n = model.coordinates();
  const int nm = model.actuated_joints();
  Data data(model);
  WrenchEstimator estimator(model);
  std::mt19937 rng(29);
  double fixed_base_error = 0.0;
  int checked = 0;
  for (int s = 0; s < 20; ++s) {
    const VectorX q = test::random_positions(model, rng);
    const VectorX qd = test::random_vector(n, 0.5, rng);
    cycle_terms(model, data, q, qd);
    // A planar wrench: force in x-y, moment about z.
    Vector6 f = Vector6::Zero();
    f[0] = std::uniform_real_distribution<double>(-2.0, 2.0)(rng);
    f[1] = std::uniform_real_distribution<double>(-2.0, 2.0)(rng);
    f[5] = std::uniform_real_distribution<double>(-0.2, 0.2)(rng);
    const VectorX generalized_force = data.J.transpose() * f;
    const VectorX qdd = forward_dynamics(model, data, generalized_force);
    const VectorX tau_seen = data.Hg * qdd.tail(nm) + data.cg;
    const Vector6 estimate = estimator.estimate(data, tau_seen);
    if (estimator.damping() > 0.0) continue;  // J_g near-singular at this posture
    ++checked;
    EXPECT_LT((estimate - f).norm() / f.norm(), 1e-8) << "state " << s;
    const Jacobian jm = data.J.rightCols(nm);
    const Vector6 wrong = WrenchEstimator(model).estimate_from(jm, tau_seen);
    fixed_base_error = std::max(fixed_base_error, (wrong - f).norm() / f.norm());
  }
  EXPECT_GE(checked, 10);
  EXPECT_GT(fixed_base_error, 0.05);  // ignoring the base's reaction is a real error
}

}  // namespace
}  // namespace ltp::host
