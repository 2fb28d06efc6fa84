// A whole coordinator cycle in active mode (decode states, dynamics, admittance, encode) makes
// no Eigen allocation. Eigen's guard is an eigen_assert, so this test and the coordinator's
// code are built without NDEBUG (the asan tree, where this test is registered; see
// host/CMakeLists.txt).
#include <array>
#include <string>

#include <gtest/gtest.h>

#include "ltp/coordinator/coordinator.hpp"
#include "ltp/host/model_loader.hpp"
#include "ltp/source_tree.hpp"

namespace ltp::coordinator {
namespace {

TEST(CoordinatorAllocation, TheGuardCatchesAnAllocation) {
  // Proves the guard is live in this build: an allocating expression aborts.
  EXPECT_DEATH(
      {
        Eigen::internal::set_is_malloc_allowed(false);
        Eigen::VectorXd v(100);
        v.setZero();
      },
      "");
}

TEST(CoordinatorAllocation, AnActiveCycleAllocatesNothing) {
  const host::LoadedRobot robot =
      host::load_robot(std::string(ltp::source_tree::models_dir()) + "/yumi_arm/yumi_arm.yaml");
  Coordinator c(robot, CoordinatorSettings{});
  std::array<protocol::CanFrame, kMaxFramesPerCycle> out{};
  auto states = [&](double tau_nm) {
    for (int j = 1; j <= 7; ++j) {
      protocol::JointState s;
      s.joint = static_cast<uint8_t>(j);
      s.q_rad = fx::Q16::from_double_saturating(0.1 * j);
      s.qd_rad_s = fx::Q16::from_double_saturating(0.05);
      s.tau_ext_nm = fx::Q16::from_double_saturating(tau_nm);
      s.mode = protocol::JointMode::active_lead_through;
      c.receive(protocol::encode(protocol::Profile::fd, s));
    }
  };
  states(0.0);
  c.cycle(0.0, out);
  ASSERT_TRUE(c.request_mode(HostMode::active));
  for (int k = 1; k < 5; ++k) {
    states(0.3);
    c.cycle(k * 1e-3, out);
  }
  states(0.3);
  Eigen::internal::set_is_malloc_allowed(false);
  const std::size_t n = c.cycle(5e-3, out);
  Eigen::internal::set_is_malloc_allowed(true);
  EXPECT_EQ(n, 3u);
  EXPECT_EQ(c.status().mode, HostMode::active);
  EXPECT_GT(c.velocity_ref_rad_s()[0], 0.0);
}

}  // namespace
}  // namespace ltp::coordinator
