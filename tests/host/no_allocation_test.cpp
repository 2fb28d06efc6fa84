// The per-cycle path allocates nothing: cycle_terms, the admittance step and the wrench
// estimation run with Eigen's heap allocations forbidden (EIGEN_RUNTIME_NO_MALLOC is defined
// for every user of ltp_host, so a forbidden allocation is an assertion failure that aborts).
// The death tests show that the guard really fires for an allocating call, so a pass above is
// not the guard being off.
#include <gtest/gtest.h>

#include "ltp/host/admittance.hpp"
#include "ltp/host/wrench.hpp"
#include "test_support.hpp"

namespace ltp::host {
namespace {

#ifndef EIGEN_RUNTIME_NO_MALLOC
#error "ltp_host must define EIGEN_RUNTIME_NO_MALLOC for its users"
#endif

// Forbids Eigen allocations while alive.
struct NoEigenMalloc {
  NoEigenMalloc() { Eigen::internal::set_is_malloc_allowed(false); }
  ~NoEigenMalloc() { Eigen::internal::set_is_malloc_allowed(true); }
  NoEigenMalloc(const NoEigenMalloc&) = delete;
  NoEigenMalloc& operator=(const NoEigenMalloc&) = delete;
};

class PerCycle : public ::testing::TestWithParam<const char*> {
 protected:
  Model model = test::load(GetParam());
};

TEST_P(PerCycle, CycleTermsAdmittanceAndWrenchDoNotAllocate) {
  const int n = model.coordinates();
  const int nm = model.actuated_joints();
  Data data(model);
  AdmittanceController admittance(model, AdmittanceSettings::defaults_for(model));
  WrenchEstimator wrench(model);
  std::mt19937 rng(21);
  const VectorX q = test::random_positions(model, rng);
  const VectorX qd = test::random_vector(n, 1.0, rng);
  const VectorX tau = test::random_vector(nm, 2.0, rng);
  admittance.reset(q.tail(nm), qd.tail(nm));
  MatrixX inertia(nm, nm);
  double checksum = 0.0;
  {
    const NoEigenMalloc guard;
    for (int k = 0; k < 10; ++k) {
      cycle_terms(model, data, q, qd);
      inertia = model.base_coordinates > 0 ? data.Hg : data.M;
      admittance.step(inertia, tau, 1e-3);
      const Vector6& w = wrench.estimate(data, tau);
      checksum += w.sum() + admittance.velocity_ref_rad_s().sum() + data.cycle[0].model_torque_nm;
    }
  }
  EXPECT_TRUE(std::isfinite(checksum));
}

INSTANTIATE_TEST_SUITE_P(BundledRobots, PerCycle,
                         ::testing::Values("yumi_arm/yumi_arm.yaml", "panda/panda.yaml",
                                           "air_floating_planar/air_floating_planar.yaml"));

// The guard is live: a plainly allocating Eigen call under it aborts.
TEST(PerCycleDeathTest, GuardAbortsOnAnAllocatingEigenCall) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  EXPECT_DEATH(
      {
        const NoEigenMalloc guard;
        Eigen::VectorXd v(64);  // a dynamic-size Eigen vector allocates
        v.setZero();
      },
      "is_malloc_allowed");
}

// ... and it would catch the classic mistake in the per-cycle path: forward dynamics with a
// plain dynamic-size solve (here the same computation as forward_dynamics() through an
// Eigen::MatrixXd), which a pass of the test above therefore rules out for the real code.
TEST(PerCycleDeathTest, GuardCatchesADynamicSizeSolveOnCycleData) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  const Model model = test::load("yumi_arm/yumi_arm.yaml");
  Data data(model);
  const VectorX zero = VectorX::Zero(model.coordinates());
  cycle_terms(model, data, zero, zero);
  EXPECT_DEATH(
      {
        const NoEigenMalloc guard;
        const Eigen::MatrixXd m = data.M;
        const Eigen::VectorXd qdd = m.ldlt().solve(Eigen::VectorXd(data.G));
        (void)qdd;
      },
      "is_malloc_allowed");
}

}  // namespace
}  // namespace ltp::host
