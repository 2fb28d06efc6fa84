// host admittance_stability: the linear loop model of active lead-through (issue 12's margin).
#include <gtest/gtest.h>

#include <cmath>

#include "ltp/host/admittance_stability.hpp"
#include "test_support.hpp"

namespace ltp::host {
namespace {

// With an instantaneous observer and a rigid PD the loop is the admittance itself holding the
// grip: Mt s^2 + (Dt + c) s + k, damping ratio (Dt + c) / (2 sqrt(k Mt)).
TEST(AdmittanceStability, AnIdealObserverAndPdLeaveTheAdmittanceOnTheGrip) {
  JointLoop l;
  l.inertia_kgm2 = 0.5;
  l.admittance_inertia_kgm2 = 0.5;
  l.admittance_damping_nms_rad = 1.0;
  l.grip_stiffness_nm_rad = 40.0;
  l.grip_damping_nms_rad = 1.0;
  l.kp_nm_rad = 1e7;
  l.kd_nms_rad = 2.0 * std::sqrt(1e7 * 0.5);
  l.observer_k2_per_s2 = 1e8;
  l.observer_k1_per_s = 2.0 * 1e4;
  const LoopMargin m = loop_margin(l);
  EXPECT_TRUE(m.stable);
  EXPECT_NEAR(m.damping_ratio, 2.0 / (2.0 * std::sqrt(40.0 * 0.5)), 2e-3);
  EXPECT_NEAR(m.frequency_rad_s, std::sqrt(40.0 / 0.5), 0.05);
}

// The YuMi shoulder (joint 2, M_22 = 0.496 kg m^2 at the demo posture, the grip 41 Nm/rad and
// 1.37 Nm s/rad from 300 N/m and 10 N s/m at its 0.37 m lever), PD 30 rad/s, observer 71 rad/s,
// host 1 ms: the grip mode at 9.2 rad/s is damped 0.15 with Dtilde = 1 and 0.28 with 2; without
// the hand's damping, Dtilde = 0.5 oscillates and grows.
TEST(AdmittanceStability, TheShouldersGripModeLosesItsDampingWithDtilde) {
  const Model model = test::load("yumi_arm/yumi_arm.yaml");
  VectorX q(7);
  q << 0.0, -0.6, 0.0, 0.5, 0.0, 0.6, 0.0;
  LoopSettings s;
  const int n = model.actuated_joints();
  Data data(model);
  forward_kinematics(model, data, q);
  mass_matrix(model, data);
  for (int j = 0; j < n; ++j) {
    s.kp_nm_rad.push_back(data.M(j, j) * 30.0 * 30.0);
    s.kd_nms_rad.push_back(2.0 * 30.0 * data.M(j, j));
  }
  s.tick_s = 2.5e-4;
  s.host_cycle_s = 1e-3;
  auto shoulder = [&](double dtilde, double grip_damping) {
    s.damping_nms_per_rad.assign(static_cast<std::size_t>(n), dtilde);
    s.grip.damping_ns_m = grip_damping;
    return loop_margin(joint_loops(model, q, s)[1]);
  };
  const LoopMargin d1 = shoulder(1.0, 10.0), d2 = shoulder(2.0, 10.0);
  EXPECT_NEAR(d1.damping_ratio, 0.154, 0.01);
  EXPECT_NEAR(d1.frequency_rad_s, 9.3, 0.3);
  EXPECT_NEAR(d2.damping_ratio, 0.277, 0.01);
  EXPECT_GT(d2.damping_ratio, d1.damping_ratio);
  EXPECT_FALSE(shoulder(0.5, 0.0).stable);
  EXPECT_TRUE(shoulder(2.0, 0.0).stable);
  // A stiffer grip (1000 N/m) at Dtilde = 1 oscillates (the simulation: operator force RMS 6.4 N
  // against 3.0 N at Dtilde = 2; docs/results.md).
  s.grip.stiffness_n_m = 1000.0;
  EXPECT_FALSE(shoulder(1.0, 10.0).stable);
}

TEST(AdmittanceStability, BadParametersAreNamed) {
  JointLoop l;
  try {
    loop_poles(l);
    FAIL() << "a zero inertia was accepted";
  } catch (const StabilityError& e) {
    EXPECT_NE(std::string(e.what()).find("inertia_kgm2"), std::string::npos) << e.what();
  }
  const Model model = test::load("yumi_arm/yumi_arm.yaml");
  LoopSettings s;
  EXPECT_THROW(joint_loops(model, VectorX::Zero(7), s), StabilityError);  // no per-joint values
  EXPECT_THROW(joint_loops(model, VectorX::Zero(3), s), StabilityError);
}

}  // namespace
}  // namespace ltp::host
