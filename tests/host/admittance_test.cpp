// Joint-space admittance (seed 000 eq. 5): validation, the closed-form response of the virtual
// mass-damper, the coupling through Mtilde = alpha M(q), limits, walls, locked joints, ramps.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <stdexcept>
#include <string>

#include "ltp/host/admittance.hpp"
#include "test_support.hpp"

namespace ltp::host {
namespace {

class Admittance : public ::testing::Test {
 protected:
  Model model = test::load("yumi_arm/yumi_arm.yaml");
  int n = model.actuated_joints();
  AdmittanceSettings settings = AdmittanceSettings::defaults_for(model);

  // A mid-range posture, away from every limit.
  VectorX middle() const {
    VectorX q(n);
    for (int i = 0; i < n; ++i) {
      const JointLimits& l = model.actuated(i).limits;
      q[i] = 0.5 * (l.position_min_rad + l.position_max_rad);
    }
    return q;
  }
  MatrixX inertia_at(const VectorX& q) const {
    Data d(model);
    cycle_terms(model, d, q, VectorX::Zero(n));
    return d.M;
  }
};

std::string message_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "(no exception)";
}

TEST_F(Admittance, RejectsBadSettingsNamingTheField) {
  AdmittanceSettings s = settings;
  s.inertia_scale = 0.45;
  EXPECT_NE(message_of([&] { AdmittanceController(model, s); }).find("inertia_scale"),
            std::string::npos);
  s = settings;
  s.damping_nms_per_rad.resize(n - 1);
  EXPECT_NE(message_of([&] {
              AdmittanceController(model, s);
            }).find("damping_nms_per_rad: has 6 entries"),
            std::string::npos);
  s = settings;
  s.velocity_limit_rad_s[3] = 0.0;
  EXPECT_NE(
      message_of([&] { AdmittanceController(model, s); }).find("velocity_limit_rad_s: entry 3"),
      std::string::npos);
  s = settings;
  s.acceleration_limit_rad_s2[0] = std::nan("");
  EXPECT_NE(message_of([&] { AdmittanceController(model, s); }).find("acceleration_limit_rad_s2"),
            std::string::npos);
  s = settings;
  s.locked = {true, false};
  EXPECT_NE(message_of([&] { AdmittanceController(model, s); }).find("locked"), std::string::npos);
  s = settings;
  s.ramp_time_s = -1.0;
  EXPECT_NE(message_of([&] { AdmittanceController(model, s); }).find("ramp_time_s"),
            std::string::npos);
  // alpha = 0.5 is the boundary and allowed.
  s = settings;
  s.inertia_scale = 0.5;
  EXPECT_NO_THROW(AdmittanceController(model, s));
}

TEST_F(Admittance, BadSettingsChangeLeavesTheControllerAsItWas) {
  AdmittanceController c(model, settings);
  AdmittanceSettings bad = settings;
  bad.inertia_scale = 0.2;
  EXPECT_THROW(c.change_settings(bad), std::invalid_argument);
  EXPECT_EQ(c.effective_inertia_scale(), 1.0);
  EXPECT_EQ(c.ramp_remaining(), 0.0);
}

TEST_F(Admittance, ReferencesStartAtTheMeasuredState) {
  AdmittanceController c(model, settings);
  const VectorX q = middle();
  VectorX qd = VectorX::Constant(n, 0.1);
  c.reset(q, qd);
  EXPECT_EQ(c.position_ref_rad(), q);
  EXPECT_EQ(c.velocity_ref_rad_s(), qd);
}

// One joint pushed with a constant torque: with Mtilde diagonal the virtual system is
// alpha m qdd + d qd = tau, qd(t) = tau/d (1 - exp(-t d / (alpha m))).
TEST_F(Admittance, FollowsTheVirtualMassDamperInClosedForm) {
  settings.acceleration_limit_rad_s2.setConstant(n, 1e3);
  settings.velocity_limit_rad_s.setConstant(n, 10.0);
  settings.wall_width_rad = 0.0;
  settings.inertia_scale = 0.8;
  settings.damping_nms_per_rad.setConstant(n, 4.0);
  AdmittanceController c(model, settings);
  const VectorX q0 = middle();
  c.reset(q0, VectorX::Zero(n));
  MatrixX m = MatrixX::Zero(n, n);
  for (int i = 0; i < n; ++i) m(i, i) = 0.5 + 0.1 * i;
  VectorX tau = VectorX::Zero(n);
  tau[2] = 1.2;
  const double dt = 1e-4;
  const int steps = 5000;  // 0.5 s, a few time constants (0.8 * 0.7 / 4 = 0.14 s)
  for (int k = 0; k < steps; ++k) c.step(m, tau, dt);
  const double t = steps * dt;
  const double a = 0.8 * m(2, 2), d = 4.0;
  const double v = tau[2] / d * (1.0 - std::exp(-t * d / a));
  const double x = q0[2] + tau[2] / d * (t - a / d * (1.0 - std::exp(-t * d / a)));
  EXPECT_NEAR(c.velocity_ref_rad_s()[2], v, 1e-3 * v);
  EXPECT_NEAR(c.position_ref_rad()[2], x, 1e-3 * std::abs(x - q0[2]));
  // Joints without torque do not move (Mtilde is diagonal here).
  for (int i = 0; i < n; ++i) {
    if (i != 2) {
      EXPECT_EQ(c.velocity_ref_rad_s()[i], 0.0);
    }
  }
}

// With the arm's full M(q), the first step's acceleration is (alpha M + dt D)^-1 (tau - D qd),
// eq. (5) implicit in the damping: the coupling makes a push on one joint move others, and
// doubling alpha about halves the response.
// Eq. (5) as seed 000 writes it: Dtilde damps the measured velocity, not the reference's own.
TEST_F(Admittance, MeasuredVelocityDampingUsesTheMeasuredVelocityAndNeedsIt) {
  settings.acceleration_limit_rad_s2.setConstant(n, 1e6);
  settings.velocity_limit_rad_s.setConstant(n, 1e3);
  settings.damping_nms_per_rad.setConstant(n, 3.0);
  settings.damp_measured_velocity = true;
  const VectorX q = middle();
  const MatrixX m = inertia_at(q);
  AdmittanceController c(model, settings);
  c.reset(q, VectorX::Zero(n));  // qd_ref = 0
  VectorX measured = VectorX::Zero(n);
  measured[2] = 0.4;  // the arm moves although the reference does not
  const VectorX tau = VectorX::Zero(n);
  c.step(m, tau, 1e-3, &measured);
  VectorX rhs = VectorX::Zero(n);
  rhs[2] = -3.0 * 0.4;
  const VectorX expected = (m + 1e-3 * 3.0 * MatrixX::Identity(n, n)).llt().solve(rhs);
  EXPECT_LT(test::relative_error(c.acceleration_ref_rad_s2(), expected), 1e-12);
  // Without the measured velocities the step refuses and changes nothing.
  const VectorX before = c.velocity_ref_rad_s();
  EXPECT_NE(message_of([&] {
              c.step(m, tau, 1e-3);
            }).find("damp_measured_velocity needs the n measured velocities"),
            std::string::npos);
  EXPECT_EQ(c.velocity_ref_rad_s(), before);
}

TEST_F(Admittance, AccelerationIsTheCoupledSolveAndScalesWithAlpha) {
  settings.acceleration_limit_rad_s2.setConstant(n, 1e6);
  settings.velocity_limit_rad_s.setConstant(n, 1e3);
  settings.damping_nms_per_rad.setConstant(n, 3.0);
  const VectorX q = middle();
  const MatrixX m = inertia_at(q);
  VectorX qd0 = VectorX::Zero(n);
  qd0[0] = 0.05;
  VectorX tau = VectorX::Zero(n);
  tau[1] = 2.0;
  for (double alpha : {1.0, 2.0}) {
    settings.inertia_scale = alpha;
    AdmittanceController c(model, settings);
    c.reset(q, qd0);
    c.step(m, tau, 1e-3);
    VectorX rhs = tau;
    rhs[0] -= 3.0 * qd0[0];
    const MatrixX system = alpha * m + 1e-3 * 3.0 * MatrixX::Identity(n, n);
    const VectorX expected = system.llt().solve(rhs);
    EXPECT_LT(test::relative_error(c.acceleration_ref_rad_s2(), expected), 1e-12);
    EXPECT_GT(std::abs(c.acceleration_ref_rad_s2()[3]),
              1e-3);  // joint 4 moves through the coupling
  }
}

TEST_F(Admittance, AccelerationLimitKeepsTheDirectionAndVelocityLimitHolds) {
  settings.acceleration_limit_rad_s2.setConstant(n, 0.5);
  settings.velocity_limit_rad_s.setConstant(n, 0.2);
  settings.damping_nms_per_rad.setZero(n);
  const VectorX q = middle();
  const MatrixX m = inertia_at(q);
  AdmittanceController c(model, settings);
  c.reset(q, VectorX::Zero(n));
  const VectorX tau = VectorX::LinSpaced(n, 5.0, -5.0);
  c.step(m, tau, 1e-3);
  const VectorX unlimited = m.llt().solve(tau);
  const VectorX& a = c.acceleration_ref_rad_s2();
  EXPECT_NEAR(a.cwiseAbs().maxCoeff(), 0.5, 1e-12);
  EXPECT_LT(test::relative_error(VectorX(a.normalized()), VectorX(unlimited.normalized())), 1e-12);
  for (int k = 0; k < 2000; ++k) c.step(m, tau, 1e-3);
  EXPECT_LE(c.velocity_ref_rad_s().cwiseAbs().maxCoeff(), 0.2);
  EXPECT_NEAR(c.velocity_ref_rad_s().cwiseAbs().maxCoeff(), 0.2, 1e-12);  // it got there
}

// The hand lets go after a push: with no torque every reference velocity decays with the
// virtual damping, however small a joint's inertia and however long the host cycle. YuMi's
// wrist joint 7 has, without its rotor's armature, M_77 about 1e-4 kg m^2, so dt D / M is 200
// at 100 Hz: an explicit step diverged there, the acceleration limit caught it and, scaling qdd
// as a whole, throttled the base joints' braking as well; the arm coasted on at 0.5 rad/s into
// its limits. The links' inertia alone is used here (a robot configured without rotors).
TEST_F(Admittance, ReleasedJointsStopForAnyHostRate) {
  model = without_rotor_inertia(model);
  const VectorX q = middle();
  const MatrixX m = inertia_at(q);
  ASSERT_LT(m(6, 6), 1e-3);  // the stiff case this test is about
  for (double dt : {1e-3, 1e-2}) {
    AdmittanceController c(model, settings);
    VectorX qd0 = VectorX::Zero(n);
    qd0[0] = 0.5;
    qd0[2] = 0.4;
    qd0[6] = 0.03;
    c.reset(q, qd0);
    const VectorX tau = VectorX::Zero(n);
    // 3 s: the slowest virtual time constant here, alpha M_11 / D, is below 0.5 s.
    for (int k = 0; k < static_cast<int>(3.0 / dt); ++k) c.step(m, tau, dt);
    EXPECT_LT(c.velocity_ref_rad_s().cwiseAbs().maxCoeff(), 0.01) << "dt " << dt;
    // And it stopped near where it was let go: the coasting distance of a damped mass,
    // at most |qd0| times the slowest time constant.
    EXPECT_LT((c.position_ref_rad() - q).cwiseAbs().maxCoeff(), 0.5 * 0.5) << "dt " << dt;
  }
}

// Within the deadband an estimate moves nothing; beyond it only the excess drives (a joint
// pushed with 1.0 Nm through a 0.4 Nm band accelerates as if pushed with 0.6 Nm unbanded).
TEST_F(Admittance, DeadbandIgnoresSmallEstimatesAndPassesTheExcess) {
  settings.acceleration_limit_rad_s2.setConstant(n, 1e6);
  settings.torque_deadband_nm = VectorX::Constant(n, 0.4);
  const VectorX q = middle();
  const MatrixX m = inertia_at(q);
  AdmittanceController banded(model, settings);
  banded.reset(q, VectorX::Zero(n));
  VectorX noise(n);
  for (int i = 0; i < n; ++i) noise[i] = (i % 2 ? -0.39 : 0.39);
  for (int k = 0; k < 1000; ++k) banded.step(m, noise, 1e-3);
  EXPECT_EQ(banded.position_ref_rad(), q);
  EXPECT_EQ(banded.velocity_ref_rad_s().cwiseAbs().maxCoeff(), 0.0);

  VectorX push = VectorX::Zero(n), excess = VectorX::Zero(n);
  push[1] = 1.0;
  push[3] = -1.0;
  excess[1] = 0.6;
  excess[3] = -0.6;
  banded.step(m, push, 1e-3);
  AdmittanceSettings plain_settings = settings;
  plain_settings.torque_deadband_nm.resize(0);  // empty: no deadband
  AdmittanceController plain(model, plain_settings);
  plain.reset(q, VectorX::Zero(n));
  plain.step(m, excess, 1e-3);
  EXPECT_LT(test::relative_error(banded.acceleration_ref_rad_s2(), plain.acceleration_ref_rad_s2()),
            1e-12);

  AdmittanceSettings bad = settings;
  bad.torque_deadband_nm[2] = -0.1;
  EXPECT_NE(
      message_of([&] { AdmittanceController(model, bad); }).find("torque_deadband_nm: entry 2"),
      std::string::npos);
}

// Pushed steadily towards a limit, the joint slows in the wall and never passes the limit; let
// go inside the wall, the wall pushes it back out.
TEST_F(Admittance, WallsRepelAndTheLimitIsNeverPassed) {
  settings.wall_width_rad = 0.2;
  settings.wall_stiffness_nm_per_rad = 20.0;
  settings.damping_nms_per_rad.setConstant(n, 2.0);
  const int j = 3;
  const JointLimits& l = model.actuated(j).limits;
  VectorX q = middle();
  q[j] = l.position_max_rad - 0.3;
  const MatrixX m = inertia_at(q);
  AdmittanceController c(model, settings);
  c.reset(q, VectorX::Zero(n));
  VectorX tau = VectorX::Zero(n);
  tau[j] = 3.0;  // the spring balances it 0.15 rad into the wall
  double deepest = -1e9;
  for (int k = 0; k < 5000; ++k) {
    c.step(m, tau, 1e-3);
    deepest = std::max(deepest, c.position_ref_rad()[j]);
  }
  EXPECT_LE(deepest, l.position_max_rad);
  EXPECT_GT(c.position_ref_rad()[j], l.position_max_rad - 0.2);  // it is in the wall
  EXPECT_NEAR(c.constraint_torque_nm()[j], -3.0, 0.05);          // balancing the push
  // A push far stronger than the wall: held at the limit, never beyond it.
  tau[j] = 100.0;
  for (int k = 0; k < 3000; ++k) {
    c.step(m, tau, 1e-3);
    ASSERT_LE(c.position_ref_rad()[j], l.position_max_rad);
  }
  EXPECT_EQ(c.position_ref_rad()[j], l.position_max_rad);
  // Let go: the wall pushes it out.
  tau[j] = 0.0;
  for (int k = 0; k < 5000; ++k) c.step(m, tau, 1e-3);
  EXPECT_LT(c.position_ref_rad()[j], l.position_max_rad - 0.19);
}

TEST_F(Admittance, LockedJointHoldsAndTheOthersSeeTheFreeSubBlock) {
  settings.acceleration_limit_rad_s2.setConstant(n, 1e6);
  settings.velocity_limit_rad_s.setConstant(n, 1e3);
  settings.ramp_time_s = 0.0;
  settings.locked.assign(static_cast<std::size_t>(n), false);
  settings.locked[1] = true;
  const VectorX q = middle();
  const MatrixX m = inertia_at(q);
  AdmittanceController c(model, settings);
  c.reset(q, VectorX::Zero(n));
  VectorX tau = VectorX::Constant(n, 1.0);
  c.step(m, tau, 1e-3);
  EXPECT_TRUE(c.is_locked(1));
  EXPECT_EQ(c.velocity_ref_rad_s()[1], 0.0);
  EXPECT_EQ(c.position_ref_rad()[1], q[1]);
  // Free joints: qdd_f = (M_ff + dt D_ff)^-1 tau_f (the locked joint's reaction absorbs the
  // rest; the damping term is the implicit step's, qd being zero here).
  MatrixX mff(n - 1, n - 1);
  VectorX tf(n - 1);
  for (int r = 0, rr = 0; r < n; ++r) {
    if (r == 1) continue;
    tf[rr] = tau[r];
    for (int k = 0, kk = 0; k < n; ++k) {
      if (k == 1) continue;
      mff(rr, kk++) = m(r, k);
    }
    ++rr;
  }
  mff.diagonal().array() += 1e-3 * settings.damping_nms_per_rad[0];
  ASSERT_EQ(settings.damping_nms_per_rad.minCoeff(), settings.damping_nms_per_rad.maxCoeff());
  const VectorX af = mff.llt().solve(tf);
  for (int r = 0, rr = 0; r < n; ++r) {
    if (r == 1) continue;
    EXPECT_NEAR(c.acceleration_ref_rad_s2()[r], af[rr++], 1e-12 * af.norm());
  }
}

// Changing parameters never makes a reference jump: alpha ramps linearly, and a moving joint
// that gets locked slows down over the ramp instead of stopping in one cycle.
TEST_F(Admittance, SettingsChangesAreRamped) {
  settings.damping_nms_per_rad.setConstant(n, 1.0);
  settings.ramp_time_s = 0.5;
  const VectorX q = middle();
  const MatrixX m = inertia_at(q);
  AdmittanceController c(model, settings);
  VectorX qd0 = VectorX::Zero(n);
  qd0[4] = 0.3;
  c.reset(q, qd0);
  AdmittanceSettings next = settings;
  next.inertia_scale = 3.0;
  next.locked.assign(static_cast<std::size_t>(n), false);
  next.locked[4] = true;
  c.change_settings(next);
  const VectorX tau = VectorX::Zero(n);
  double largest_velocity_change = 0.0;
  double previous = c.velocity_ref_rad_s()[4];
  for (int k = 1; k <= 600; ++k) {
    c.step(m, tau, 1e-3);
    if (k == 250) {
      EXPECT_NEAR(c.effective_inertia_scale(), 2.0, 1e-9);
      EXPECT_NEAR(c.ramp_remaining(), 0.5, 1e-9);
      EXPECT_FALSE(c.is_locked(4));
    }
    largest_velocity_change =
        std::max(largest_velocity_change, std::abs(c.velocity_ref_rad_s()[4] - previous));
    previous = c.velocity_ref_rad_s()[4];
  }
  EXPECT_TRUE(c.is_locked(4));
  EXPECT_EQ(c.velocity_ref_rad_s()[4], 0.0);
  EXPECT_EQ(c.effective_inertia_scale(), 3.0);
  // The velocity limit shrinks by 0.5*vmax/0.5 s, i.e. at most ~1.3 rad/s per second here: per
  // 1 ms cycle far below the 0.3 rad/s a one-cycle stop would be.
  EXPECT_LT(largest_velocity_change, 0.01);
}

TEST_F(Admittance, BadStepInputThrowsAndChangesNothing) {
  AdmittanceController c(model, settings);
  const VectorX q = middle();
  c.reset(q, VectorX::Constant(n, 0.01));
  const MatrixX m = inertia_at(q);
  VectorX tau = VectorX::Constant(n, 0.5);
  c.step(m, tau, 1e-3);
  const VectorX q_before = c.position_ref_rad(), qd_before = c.velocity_ref_rad_s();
  EXPECT_THROW(c.step(m, VectorX::Zero(n - 1), 1e-3), std::invalid_argument);
  VectorX nan_tau = tau;
  nan_tau[2] = std::nan("");
  EXPECT_THROW(c.step(m, nan_tau, 1e-3), std::invalid_argument);
  EXPECT_THROW(c.step(m, tau, 0.0), std::invalid_argument);
  EXPECT_THROW(c.step(MatrixX(-m), tau, 1e-3), std::invalid_argument);  // not positive definite
  EXPECT_EQ(c.position_ref_rad(), q_before);
  EXPECT_EQ(c.velocity_ref_rad_s(), qd_before);
}

}  // namespace
}  // namespace ltp::host
