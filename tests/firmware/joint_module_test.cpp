// Behaviour of the joint module: every mode's torque law, the watchdog, limits and latched
// faults, dither timing by integer tick counting, friction feedforward gating, and bad input
// (the "no value" sentinel, out-of-range references, encoder wrap, a stalled or jumping time
// base, garbage): defined behaviour and a fault flag, never a crash (the asan tree runs these).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <numbers>
#include <random>
#include <vector>

#include "ltp/joint/joint_module.hpp"

namespace {

using namespace ltp::joint;
using ltp::fx::Q16;
using ltp::fx::Q24;
using ltp::fx::Q30;

constexpr int32_t kNoValue = INT32_MIN;

HostCommand command_at(double q_ref = 0.0, double qd_ref = 0.0, double gravity = 0.0) {
  HostCommand c;
  c.position_ref_rad = Q24::from_double_saturating(q_ref);
  c.velocity_ref_rad_s = Q20::from_double_saturating(qd_ref);
  c.gravity_torque_nm = Q16::from_double_saturating(gravity);
  c.inertia_kgm2 = ltp::fx::Q<26>::from_double_saturating(0.01);
  c.coupled_momentum_nms = ltp::fx::Q24::zero();
  c.model_torque_nm = Q16::zero();
  return c;
}

// One joint on a bench: a position trajectory turned into encoder counts, a free-running tick
// counter, and a host that refreshes its command every host_period ticks.
class Bench {
 public:
  explicit Bench(const JointParameters& p = JointParameters{}) : p_(p) {
    EXPECT_EQ(joint.load_parameters(p), ParameterError::kOk);
    rad_per_count_ = 2 * std::numbers::pi / p.encoder_counts_per_rev;
  }

  // Host sends c now (it arrives at the current tick).
  CommandError send(const HostCommand& c) { return joint.accept_host_command(c, tick_); }

  // One tick at position q [rad].
  Q16 step(double q, double current_a = 0.0) {
    ++tick_;
    const auto counts =
        static_cast<int32_t>(std::llround(q / rad_per_count_)) + p_.encoder_zero_counts;
    return joint.tick({counts, Q16::from_double_saturating(current_a), tick_});
  }
  // n ticks at constant velocity v from the current position, refreshing the host command every
  // `refresh` ticks (0: never).
  void run(int n, double v = 0.0, const HostCommand* refresh_with = nullptr, int refresh = 4) {
    for (int i = 0; i < n; ++i) {
      q_ += v / p_.tick_rate_hz;
      if (refresh_with != nullptr && refresh > 0 && tick_ % static_cast<uint32_t>(refresh) == 0)
        send(*refresh_with);
      step(q_);
    }
  }

  JointModule joint;
  double q_ = 0.0;
  uint32_t tick_ = 1000;

 private:
  JointParameters p_;
  double rad_per_count_;
};

double nm(Q16 v) {
  return v.to_double();
}

// ---- modes -----------------------------------------------------------------------------------

TEST(JointModes, OffGivesZeroCurrentWhateverTheHostSends) {
  Bench b;
  const HostCommand c = command_at(0.5, 0.0, 1.5);
  ASSERT_EQ(b.send(c), CommandError::kOk);
  b.run(100, 0.0, &c);
  EXPECT_EQ(b.joint.state().mode, Mode::kOff);
  EXPECT_EQ(b.joint.terms().current_command_a, Q16::zero());
  EXPECT_EQ(b.joint.terms().torque_command_nm, Q16::zero());
}

TEST(JointModes, TorqueModesNeedAFreshHostCommand) {
  Bench b;
  for (Mode m : {Mode::kPassiveLeadThrough, Mode::kActiveLeadThrough, Mode::kPositionHold,
                 Mode::kTrajectoryReplay}) {
    EXPECT_EQ(b.joint.request_mode(m), ModeError::kNoFreshHostCommand);
  }
  EXPECT_EQ(b.joint.request_mode(static_cast<Mode>(9)), ModeError::kUnknownMode);
  EXPECT_EQ(b.joint.state().mode, Mode::kOff);
  EXPECT_EQ(b.joint.request_mode(Mode::kOff), ModeError::kOk);
}

TEST(JointModes, PassiveIsGravityPlusDitherWhileStillAndNoPd) {
  Bench b;
  const HostCommand c = command_at(0.3, 0.0, 1.0);  // a far reference: PD would show
  b.send(c);
  b.step(0.0);
  ASSERT_EQ(b.joint.request_mode(Mode::kPassiveLeadThrough), ModeError::kOk);
  const double amplitude = 0.2 * 0.3;  // 20 % of the modelled Coulomb level (0.6 Nm band / 2)
  for (int i = 0; i < 400; ++i) {
    if (i % 4 == 0) b.send(c);
    b.step(0.0);
    const TickTerms& t = b.joint.terms();
    EXPECT_EQ(t.pd_nm, Q16::zero());
    EXPECT_EQ(t.friction_feedforward_nm, Q16::zero());
    EXPECT_NEAR(std::fabs(nm(t.dither_nm)), amplitude, 1e-4);
    EXPECT_EQ(t.dither_nm > Q16::zero(), t.dither_positive);
    EXPECT_NEAR(nm(t.torque_command_nm), 1.0 + (t.dither_positive ? amplitude : -amplitude), 1e-4);
    EXPECT_TRUE(b.joint.state().status_flags & status::kDitherActive);
  }
}

TEST(JointModes, ActiveAddsPdOnTheReferences) {
  Bench b;
  const HostCommand c = command_at(0.01, 0.0, 0.5);
  b.send(c);
  b.step(0.0);
  ASSERT_EQ(b.joint.request_mode(Mode::kActiveLeadThrough), ModeError::kOk);
  b.run(40, 0.0, &c);
  const TickTerms& t = b.joint.terms();
  EXPECT_NEAR(nm(t.pd_nm), 40.0 * 0.01, 1e-3);  // Kp (q_ref - q), joint still
  EXPECT_NE(t.dither_nm, Q16::zero());          // still: dither on, as in passive
  EXPECT_NEAR(nm(t.torque_command_nm), 0.5 + 0.4 + nm(t.dither_nm), 1e-4);
}

TEST(JointModes, HoldAndReplayArePdWithoutDither) {
  for (Mode m : {Mode::kPositionHold, Mode::kTrajectoryReplay}) {
    Bench b;
    const HostCommand c = command_at(-0.02, 0.1, -0.25);
    b.send(c);
    b.step(0.0);
    ASSERT_EQ(b.joint.request_mode(m), ModeError::kOk);
    b.run(40, 0.0, &c);
    const TickTerms& t = b.joint.terms();
    EXPECT_EQ(t.dither_nm, Q16::zero());
    EXPECT_NEAR(nm(t.pd_nm), 40.0 * -0.02 + 0.8 * 0.1, 2e-3);
    EXPECT_NEAR(nm(t.torque_command_nm), -0.25 + nm(t.pd_nm), 1e-4);
    // Torque to current through Kt and the gear ratio.
    // Kt 0.01121 Nm/A on the motor (seed 001's EC-max22), 100:1.
    EXPECT_NEAR(nm(t.current_command_a), nm(t.torque_command_nm) / (0.213 / 19.0 * 100.0), 1e-4);
  }
}

TEST(JointModes, SafeStopIsDampedTorqueLimitedAndLeftOnlyByRearm) {
  Bench b;
  HostCommand c = command_at(0.0, 0.0, 3.5);  // gravity beyond the safe-stop torque limit (2 Nm)
  b.send(c);
  b.step(0.0);
  ASSERT_EQ(b.joint.request_mode(Mode::kPositionHold), ModeError::kOk);
  ASSERT_EQ(b.joint.request_mode(Mode::kSafeStop), ModeError::kOk);
  b.run(20, 0.0, &c);
  EXPECT_EQ(nm(b.joint.terms().torque_command_nm), 2.0);
  EXPECT_TRUE(b.joint.state().status_flags & status::kTorqueLimited);
  // A stopped joint takes a new gravity term only from a reference computed at the position
  // it measures (0 here): one 0.06 rad off (a host computing from spoofed or stale states, a
  // spoofer) is not followed, one 0.04 rad off is (the host hears the joint a cycle late).
  c = command_at(0.06, 0.0, -1.5);
  b.run(40, 0.0, &c);
  EXPECT_EQ(nm(b.joint.terms().gravity_nm), 3.5);
  EXPECT_EQ(nm(b.joint.terms().torque_command_nm), 2.0);
  c = command_at(-0.06, 0.0, -1.5);
  b.run(40, 0.0, &c);
  EXPECT_EQ(nm(b.joint.terms().gravity_nm), 3.5);
  c = command_at(0.04, 0.0, 1.2);
  b.run(8, 0.0, &c);
  EXPECT_NEAR(nm(b.joint.terms().gravity_nm), 1.2, 1e-4)
      << "an arm that moves in safe stop needs its new posture's term";
  c = command_at(0.0, 0.0, -1.5);
  {
    // Damping: moving at +0.5 rad/s with gravity 0 gives -1.0 Nm s/rad * 0.5.
    Bench d;
    const HostCommand z = command_at(0.0, 0.0, 0.0);
    d.send(z);
    d.step(0.0);
    ASSERT_EQ(d.joint.request_mode(Mode::kSafeStop), ModeError::kOk);
    d.run(400, 0.5, &z);
    EXPECT_NEAR(nm(d.joint.terms().torque_command_nm), -0.5, 2e-3);
    EXPECT_EQ(d.joint.terms().dither_nm, Q16::zero());
    EXPECT_EQ(d.joint.terms().friction_feedforward_nm, Q16::zero());
  }
  {
    // A joint that stopped before any host command (a board powered after the host, told safe
    // stop) has no gravity term until an agreeing one comes; a disagreeing one is not taken.
    Bench e;
    ASSERT_EQ(e.joint.request_mode(Mode::kSafeStop), ModeError::kOk);
    e.step(0.0);
    HostCommand stray = command_at(1.0, 0.0, 0.9);
    e.run(8, 0.0, &stray);
    EXPECT_EQ(nm(e.joint.terms().gravity_nm), 0.0);
    HostCommand first = command_at(0.0, 0.0, 0.7);
    e.run(8, 0.0, &first);
    EXPECT_NEAR(nm(e.joint.terms().gravity_nm), 0.7, 1e-4);
    HostCommand later = command_at(0.0, 0.0, 1.9);
    e.run(8, 0.0, &later);
    EXPECT_NEAR(nm(e.joint.terms().gravity_nm), 1.9, 1e-4);
  }
  for (Mode m : {Mode::kOff, Mode::kPassiveLeadThrough, Mode::kPositionHold}) {
    EXPECT_EQ(b.joint.request_mode(m), ModeError::kInSafeStop);
  }
  EXPECT_EQ(b.joint.state().mode, Mode::kSafeStop);
  b.run(400, 0.0, &c);  // come to rest
  EXPECT_EQ(b.joint.rearm(), ModeError::kOk);
  EXPECT_EQ(b.joint.state().mode, Mode::kOff);
  EXPECT_EQ(b.joint.request_mode(Mode::kPositionHold), ModeError::kOk);
  b.run(8, 0.0, &c);
  EXPECT_NEAR(nm(b.joint.terms().gravity_nm), -1.5, 1e-4);  // re-armed: it follows the host again
  EXPECT_EQ(b.joint.rearm(), ModeError::kNotInSafeStopOrOff);
}

// ---- watchdog --------------------------------------------------------------------------------

void expect_watchdog_at(uint32_t rate_hz, uint32_t timeout_us) {
  JointParameters p;
  p.tick_rate_hz = rate_hz;
  p.watchdog_timeout_us = timeout_us;
  Bench b(p);
  const HostCommand c = command_at();
  b.send(c);
  b.step(0.0);
  ASSERT_EQ(b.joint.request_mode(Mode::kPassiveLeadThrough), ModeError::kOk);
  b.send(c);
  const uint32_t sent = b.tick_;
  // The joint must be in safe stop at the first tick whose age exceeds the timeout, not later
  // and not earlier: age in ticks / rate > timeout.
  for (;;) {
    b.step(0.0);
    const uint64_t age = b.tick_ - sent;
    const bool stale = age * 1000000u > uint64_t{timeout_us} * rate_hz;
    ASSERT_EQ(b.joint.state().mode == Mode::kSafeStop, stale) << rate_hz << " Hz, age " << age;
    if (stale) break;
  }
  EXPECT_TRUE(b.joint.state().fault_flags & fault::kWatchdog);
  // Stays there, even when fresh commands arrive again ...
  for (int i = 0; i < 50; ++i) {
    b.send(c);
    b.step(0.0);
    EXPECT_EQ(b.joint.state().mode, Mode::kSafeStop);
  }
  EXPECT_TRUE(b.joint.state().fault_flags & fault::kWatchdog);
  // ... until re-armed; re-arming needs fresh data.
  EXPECT_EQ(b.joint.rearm(), ModeError::kOk);
  EXPECT_EQ(b.joint.state().fault_flags, 0);
  EXPECT_EQ(b.joint.state().mode, Mode::kOff);
}

TEST(JointWatchdog, SafeStopWithinOneTickAfterTheTimeoutAtEveryRate) {
  expect_watchdog_at(4000, 20000);
  expect_watchdog_at(1000, 20000);
  expect_watchdog_at(20000, 20000);
  expect_watchdog_at(1234, 20000);  // 24.68 ticks: stale at the 25th
  expect_watchdog_at(7919, 1500);
}

TEST(JointWatchdog, RearmRefusedWithStaleData) {
  Bench b;
  const HostCommand c = command_at();
  b.send(c);
  b.step(0.0);
  ASSERT_EQ(b.joint.request_mode(Mode::kPositionHold), ModeError::kOk);
  b.run(200);
  EXPECT_EQ(b.joint.state().mode, Mode::kSafeStop);
  EXPECT_EQ(b.joint.rearm(), ModeError::kNoFreshHostCommand);
  EXPECT_EQ(b.joint.state().mode, Mode::kSafeStop);
  b.send(c);
  EXPECT_EQ(b.joint.rearm(), ModeError::kOk);
}

// An encoder step no motion can make (beyond twice the velocity limit in one tick) is a fault
// in that tick: safe stop, and the step is left out, so the position stays continuous and the
// velocity estimate (which safe stop's damping acts on) never sees it. A step just under the
// bound is a motion.
TEST(JointFaults, AnEncoderJumpStopsTheJointInThatTickAndIsLeftOut) {
  JointParameters p;
  Bench b(p);
  const HostCommand c = command_at(0.0, 0.0, 0.3);
  b.send(c);
  b.step(0.0);
  ASSERT_EQ(b.joint.request_mode(Mode::kPositionHold), ModeError::kOk);
  b.run(20, 0.0, &c);
  const double limit_rad = 2.0 * p.velocity_limit_rad_s.to_double() / p.tick_rate_hz;
  b.step(0.9 * limit_rad);  // fast, but a motion
  EXPECT_EQ(b.joint.state().fault_flags & fault::kEncoderJump, 0);
  EXPECT_EQ(b.joint.state().mode, Mode::kPositionHold);
  b.step(0.9 * limit_rad + 0.05);  // 0.05 rad in one tick
  EXPECT_TRUE(b.joint.state().fault_flags & fault::kEncoderJump);
  EXPECT_EQ(b.joint.state().mode, Mode::kSafeStop);
  EXPECT_NEAR(b.joint.state().position_rad.to_double(), 0.9 * limit_rad,
              1e-4);  // the jump left out
  EXPECT_LT(std::fabs(b.joint.state().velocity_rad_s.to_double()),
            2.0 * p.velocity_limit_rad_s.to_double());
}

TEST(JointWatchdog, OffAndSafeStopDoNotNeedTheHost) {
  Bench b;
  b.run(1000);
  EXPECT_EQ(b.joint.state().fault_flags, 0);
  EXPECT_EQ(b.joint.state().mode, Mode::kOff);
}

// ---- limits and latched faults ----------------------------------------------------------------

TEST(JointLimits, TorqueAndCurrentSaturateWithStatusFlags) {
  JointParameters p;
  p.current_limit_a =
      Q16::from_real(0.5);  // 0.5 A * 0.01121 * 100 = 0.56 Nm, below the 4 Nm torque limit
  Bench b(p);
  const HostCommand c = command_at(0.5, 0.0, 0.0);  // Kp * 0.5 = 20 Nm demanded
  b.send(c);
  b.step(0.0);
  ASSERT_EQ(b.joint.request_mode(Mode::kPositionHold), ModeError::kOk);
  b.run(10, 0.0, &c);
  EXPECT_EQ(nm(b.joint.terms().torque_command_nm), 4.0);
  EXPECT_EQ(nm(b.joint.terms().current_command_a), 0.5);
  EXPECT_TRUE(b.joint.state().status_flags & status::kTorqueLimited);
  EXPECT_TRUE(b.joint.state().status_flags & status::kCurrentLimited);
  const HostCommand back = command_at(-0.5, 0.0, 0.0);
  b.send(back);
  b.run(10, 0.0, &back);
  EXPECT_EQ(nm(b.joint.terms().torque_command_nm), -4.0);
  EXPECT_EQ(nm(b.joint.terms().current_command_a), -0.5);
}

TEST(JointLimits, OverspeedLatchesAndStopsAndRearmWaitsUntilItEnds) {
  Bench b;
  const HostCommand c = command_at();
  b.send(c);
  b.step(0.0);
  ASSERT_EQ(b.joint.request_mode(Mode::kPassiveLeadThrough), ModeError::kOk);
  b.run(200, 8.0, &c);  // above the 6.98 rad/s limit
  EXPECT_EQ(b.joint.state().mode, Mode::kSafeStop);
  EXPECT_TRUE(b.joint.state().fault_flags & fault::kOverspeed);
  EXPECT_EQ(b.joint.rearm(), ModeError::kFaultPersists);
  b.run(400, 0.0, &c);  // stopped: the flag stays latched
  EXPECT_TRUE(b.joint.state().fault_flags & fault::kOverspeed);
  EXPECT_EQ(b.joint.state().mode, Mode::kSafeStop);
  EXPECT_EQ(b.joint.rearm(), ModeError::kOk);
  EXPECT_EQ(b.joint.state().fault_flags, 0);
}

TEST(JointLimits, OvercurrentLatchesInEveryMode) {
  Bench b;
  b.step(0.0, 0.2);
  b.step(0.0, 6.4);  // above current_fault_a = 6 A, while off
  EXPECT_EQ(b.joint.state().mode, Mode::kSafeStop);
  EXPECT_TRUE(b.joint.state().fault_flags & fault::kOvercurrent);
  b.send(command_at());
  EXPECT_EQ(b.joint.rearm(), ModeError::kFaultPersists);
  b.step(0.0, 0.0);
  EXPECT_TRUE(b.joint.state().fault_flags & fault::kOvercurrent);  // latched
  EXPECT_EQ(b.joint.rearm(), ModeError::kOk);
}

TEST(JointLimits, SoftPositionLimitStopsATorqueModeAndTheJointCanBeBroughtBack) {
  Bench b;
  const HostCommand c = command_at(2.9, 0.0, 0.0);
  b.q_ = 2.9;
  b.send(c);
  b.step(b.q_);
  ASSERT_EQ(b.joint.request_mode(Mode::kPassiveLeadThrough), ModeError::kOk);
  b.run(400, 0.5, &c);  // pushed past +2.94 rad
  EXPECT_EQ(b.joint.state().mode, Mode::kSafeStop);
  EXPECT_TRUE(b.joint.state().fault_flags & fault::kPositionLimit);
  b.run(400, 0.0, &c);
  // Beyond the limit: re-arm to off is allowed, a torque mode is not.
  EXPECT_EQ(b.joint.rearm(), ModeError::kOk);
  b.run(10, 0.0, &c);
  EXPECT_EQ(b.joint.state().mode, Mode::kOff);
  EXPECT_EQ(b.joint.state().fault_flags, 0);  // off applies no torque: no position fault
  EXPECT_EQ(b.joint.request_mode(Mode::kPassiveLeadThrough), ModeError::kOutsidePositionLimits);
  b.run(800, -0.5, &c);  // moved back by hand
  b.run(10, 0.0, &c);
  EXPECT_EQ(b.joint.request_mode(Mode::kPassiveLeadThrough), ModeError::kOk);
}

TEST(JointLimits, BadHostCommandIsReportedButDoesNotStop) {
  Bench b;
  const HostCommand c = command_at();
  b.send(c);
  b.step(0.0);
  ASSERT_EQ(b.joint.request_mode(Mode::kPositionHold), ModeError::kOk);
  HostCommand bad = c;
  bad.inertia_kgm2 = ltp::fx::Q<26>::zero();
  EXPECT_EQ(b.send(bad), CommandError::kInertiaNotPositive);
  b.run(10, 0.0, &c);
  EXPECT_EQ(b.joint.state().mode, Mode::kPositionHold);
  EXPECT_EQ(b.joint.state().fault_flags, fault::kBadHostCommand);
}

// ---- friction feedforward and dither ------------------------------------------------------------

TEST(JointFriction, FeedforwardOnlyOnceMovingWithHysteresis) {
  Bench b;
  const HostCommand c = command_at();
  b.send(c);
  b.step(0.0);
  ASSERT_EQ(b.joint.request_mode(Mode::kPassiveLeadThrough), ModeError::kOk);
  b.run(200, 0.0, &c);
  EXPECT_EQ(b.joint.terms().friction_feedforward_nm, Q16::zero());
  EXPECT_FALSE(b.joint.state().status_flags & status::kMoving);
  b.run(400, 0.2, &c);  // well above 0.02 rad/s
  const TickTerms moving = b.joint.terms();
  EXPECT_TRUE(b.joint.state().status_flags & status::kMoving);
  EXPECT_EQ(moving.dither_nm, Q16::zero());  // dither off as soon as it rotates
  // eps * mean friction: 0.8 * (0.3 * ~1 + 0.05 * 0.2).
  EXPECT_NEAR(nm(moving.friction_feedforward_nm), 0.8 * nm(moving.friction_mean_nm), 1e-4);
  EXPECT_NEAR(nm(moving.friction_mean_nm), 0.3 + 0.05 * 0.2, 1e-3);
  // Between the off (0.01) and on (0.02) thresholds: still moving.
  b.run(400, 0.015, &c);
  EXPECT_TRUE(b.joint.state().status_flags & status::kMoving);
  b.run(400, 0.005, &c);
  EXPECT_FALSE(b.joint.state().status_flags & status::kMoving);
  EXPECT_EQ(b.joint.terms().friction_feedforward_nm, Q16::zero());
  EXPECT_NE(b.joint.terms().dither_nm, Q16::zero());
}

TEST(JointFriction, CoulombViscousModelOfSeed001) {
  JointParameters p;
  p.friction_model = FrictionModel::kCoulombViscous;
  Bench b(p);
  const HostCommand c = command_at();
  b.send(c);
  b.step(0.0);
  ASSERT_EQ(b.joint.request_mode(Mode::kPassiveLeadThrough), ModeError::kOk);
  b.run(400, 0.5, &c);
  EXPECT_NEAR(nm(b.joint.terms().friction_mean_nm), 0.02 + 1.5e-3 * 0.5, 2e-5);
  EXPECT_EQ(b.joint.terms().friction_uncertainty_nm, Q16::zero());
  b.run(800, 0.01, &c);  // inside the 1 deg/s linear zone
  EXPECT_NEAR(nm(b.joint.terms().friction_mean_nm),
              0.02 * 0.01 / (std::numbers::pi / 180) + 1.5e-3 * 0.01, 5e-5);
  // Dither amplitude: 20 % of the 0.02 Nm Coulomb level.
  b.run(800, 0.0, &c);
  EXPECT_NEAR(std::fabs(nm(b.joint.terms().dither_nm)), 0.004, 2e-5);
}

// Dither edges counted over a long run: edge n on the tick nearest n / (2 f_dither) (integer
// arithmetic here, independent of the module's accumulator), so no drift at any rate.
void expect_exact_dither(uint32_t rate_hz, uint32_t dither_mhz, uint64_t ticks) {
  JointParameters p;
  p.tick_rate_hz = rate_hz;
  p.dither_frequency_mhz = dither_mhz;
  if (p.velocity_bandwidth_rad_s.to_double() > rate_hz / 2.0)
    p.velocity_bandwidth_rad_s = Q16::from_real(400.0);
  JointModule joint;
  ASSERT_EQ(joint.load_parameters(p), ParameterError::kOk) << rate_hz;
  const uint64_t modulus = uint64_t{rate_hz} * 1000;
  uint64_t edges = 0;
  bool level = true;
  uint64_t last_edge_tick = 0;
  uint64_t shortest = UINT64_MAX, longest = 0;
  for (uint64_t k = 1; k <= ticks; ++k) {
    joint.tick({0, Q16::zero(), static_cast<uint32_t>(k)});
    const uint64_t expected_edges = (2 * uint64_t{dither_mhz} * k + dither_mhz) / modulus;
    if (expected_edges != edges) {
      ASSERT_EQ(expected_edges, edges + 1);
      edges = expected_edges;
      level = !level;
      if (last_edge_tick != 0) {
        shortest = std::min(shortest, k - last_edge_tick);
        longest = std::max(longest, k - last_edge_tick);
      }
      last_edge_tick = k;
    }
    ASSERT_EQ(joint.terms().dither_positive, level)
        << rate_hz << " Hz tick, " << dither_mhz << " mHz, tick " << k;
  }
  // Half periods are the two integers around f_tick / (2 f_dither).
  const double half = rate_hz * 1000.0 / (2.0 * dither_mhz);
  EXPECT_GE(static_cast<double>(shortest), std::floor(half));
  EXPECT_LE(static_cast<double>(longest), std::ceil(half));
  // No drift: after the run, the edge count is the exact one.
  EXPECT_EQ(edges, (2 * dither_mhz * ticks + dither_mhz) / modulus);
}

TEST(JointDither, ExactPeriodByIntegerTickCountingAtAnyRate) {
  expect_exact_dither(1000, 15000, 200000);
  expect_exact_dither(4000, 15000, 400000);
  expect_exact_dither(20000, 15000, 400000);
  expect_exact_dither(1234, 15000, 100000);
  expect_exact_dither(7919, 15123, 200000);
  expect_exact_dither(4000, 1000000, 20000);  // f_tick / 4: two ticks up, two down
  expect_exact_dither(20000, 333, 400000);    // 0.333 Hz
}

// ---- observers against physics ------------------------------------------------------------------

// A rigid joint J qdd = tau_motor + tau_ext (no gravity, no friction, so the host's model terms
// are exact), the motor torque from a measured current, the operator's torque a step. Both
// observers must estimate tau_ext with the right sign and value (the reference equivalence test
// cannot catch an error both implementations share).
double estimate_after(ObserverKind observer, double tau_ext, double current_a, double seconds,
                      double* velocity_out) {
  JointParameters p;
  p.observer = observer;
  p.friction_model = FrictionModel::kNone;
  JointModule joint;
  EXPECT_EQ(joint.load_parameters(p), ParameterError::kOk);
  const double inertia = 0.02;
  const double f = p.tick_rate_hz;
  const double rad_per_count = 2 * std::numbers::pi / p.encoder_counts_per_rev;
  const double motor_torque =
      current_a * p.torque_constant_nm_a.to_double() * p.gear_ratio.to_double();
  HostCommand c = command_at();
  c.inertia_kgm2 = ltp::fx::Q<26>::from_real(0.02);
  double q = 0, qd = 0;
  uint32_t tick = 0;
  const auto ticks = static_cast<int>(seconds * f);
  for (int k = 0; k < ticks; ++k) {
    if (k % 4 == 0) joint.accept_host_command(c, tick);
    qd += (motor_torque + tau_ext) / inertia / f;  // semi-implicit Euler at the tick
    q += qd / f;
    joint.tick({static_cast<int32_t>(std::llround(q / rad_per_count)),
                Q16::from_double_saturating(current_a), ++tick});
  }
  *velocity_out = joint.state().velocity_rad_s.to_double();
  // The tracking loop's velocity is w^2/(s + w)^2 of the true one: under a constant
  // acceleration a it lags by 2 a / w once settled (0.025 rad/s for 2.5 rad/s^2, w = 200).
  if (seconds > 0.1) {
    EXPECT_NEAR(*velocity_out, qd - 2 * (motor_torque + tau_ext) / inertia / 200.0, 2e-3);
  }
  return joint.state().external_torque_nm.to_double();
}

TEST(JointObservers, EstimateTheOperatorsTorqueOnARigidJoint) {
  for (ObserverKind observer : {ObserverKind::kKalman, ObserverKind::kReactionForce}) {
    double v = 0;
    // Still: the estimate stays at zero.
    EXPECT_NEAR(estimate_after(observer, 0.0, 0.0, 0.5, &v), 0.0, 1e-3);
    // A push of +0.05 Nm, the motor idle: after 0.5 s (9 Kalman delays of 55 ms, 25 of the
    // reaction force observer's 20 ms) the estimate is within 2 %.
    EXPECT_NEAR(estimate_after(observer, 0.05, 0.0, 0.5, &v), 0.05, 1e-3)
        << static_cast<int>(observer);
    EXPECT_GT(v, 0.5);  // it really moved
    // A pull of -0.03 Nm against a motor torque of +0.04 Nm: the motor part is not external.
    EXPECT_NEAR(estimate_after(observer, -0.03, 0.01, 0.5, &v), -0.03, 1e-3)
        << static_cast<int>(observer);
  }
}

// A push below breakaway deflects a sticking joint by a few encoder counts (the bristle of
// presliding friction). The static model says zero friction at rest, so its observer sees
// nothing; the presliding model turns the deflection into the friction that holds the joint,
// which is the operator's push (docs/firmware.md).
TEST(JointObservers, PreslidingShowsAPushBelowBreakawayThatTheStaticModelMisses) {
  for (FrictionDynamics friction : {FrictionDynamics::kStatic, FrictionDynamics::kPresliding}) {
    JointParameters p;  // two-sigmoid band +-0.3 Nm, sigma0 3000 Nm/rad, 311296 counts per turn
    p.friction_dynamics = friction;
    Bench b(p);
    const HostCommand c = command_at();
    b.send(c);
    b.run(400, 0.0, &c);
    // The operator pushes 0.115 Nm: the bristle takes it at 0.115 / 3000 = 3.8e-5 rad, 10 counts.
    const double counts = 10.0;
    const double rad_per_count = 2 * std::numbers::pi / p.encoder_counts_per_rev;
    // The ten counts arrive in one tick: one linearised step of the approach from the centre,
    // which is the spring sigma0 dx exactly (the bristle's slope at rest).
    const double push_nm = counts * rad_per_count * p.presliding_stiffness_nm_rad.to_double();
    b.q_ = counts * rad_per_count;
    b.run(4000, 0.0, &c);  // 1 s stuck at the deflected position, motor idle
    const double estimate = nm(b.joint.state().external_torque_nm);
    if (friction == FrictionDynamics::kStatic) {
      EXPECT_NEAR(estimate, 0.0, 0.01) << "the static model should not see a push while sticking";
    } else {
      EXPECT_NEAR(push_nm, 0.115, 0.001);
      EXPECT_NEAR(nm(b.joint.terms().friction_mean_nm), push_nm, 2e-3);
      EXPECT_NEAR(estimate, push_nm, 5e-3);
    }
  }
}

// Sliding: the bristle sits at the band's edge plus the faded breakaway excess, the static
// model's level; a reversal takes it across the band within 2 h / sigma0 of travel.
TEST(JointObservers, PreslidingFrictionSaturatesAtTheSlidingLevelAndCrossesOnReversal) {
  JointParameters p;
  p.friction_dynamics = FrictionDynamics::kPresliding;
  Bench b(p);
  b.run(4000, 0.5);  // 0.5 rad/s: far above 2 v_s, the excess has faded
  const double viscous = p.sigmoid_viscous_nms_rad.to_double() * 0.5;
  EXPECT_NEAR(nm(b.joint.terms().friction_mean_nm), 0.30 + viscous, 2e-3);
  // Reverse at 0.5 rad/s: the crossing takes 2 * 0.3 / 3000 = 2e-4 rad, under one tick's 1.25e-4
  // rad x 2.
  b.run(4, -0.5);
  EXPECT_NEAR(nm(b.joint.terms().friction_mean_nm), -0.30 - viscous, 0.05);
  // Creeping at 1e-3 rad/s (below v_s): the level includes most of the breakaway excess.
  b.run(400, 0.0);
  b.run(8000, 1e-3);
  const double excess =
      p.stiction_excess_nm.to_double() * (1 - 1e-3 / (2 * p.stribeck_velocity_rad_s.to_double()));
  EXPECT_NEAR(nm(b.joint.terms().friction_mean_nm), 0.30 + excess, 0.01);
}

// The Kalman estimate's step response follows its continuous model: the filter
// k2/(s^2 + k1 s + k2) (k1 switched by speed) behind the tracking loop's w^2/(s + w)^2 (the
// momentum is formed from the estimated velocity), integrated here finely in double, within 3 %
// of the step at every sample. A wrong gain, sign, switch or discretization shows.
TEST(JointObservers, KalmanStepResponseMatchesItsContinuousModel) {
  // Gains switch with the estimated speed at 0.05 rad/s, as in the module (seed 000).
  const double tau = 0.05, inertia = 0.02, w = 200.0, k1_low = 54.772, k1_high = 45.826,
               k2 = 1000.0;
  const double dt = 1e-6;
  double x = 0, v = 0, p_hat = 0, tau_hat = 0, t = 0;
  for (double sample : {0.01, 0.02, 0.04, 0.055, 0.08, 0.12, 0.2}) {
    while (t < sample - dt / 2) {
      const double q = 0.5 * tau / inertia * t * t;
      const double e = q - x;
      x += (v + 2 * w * e) * dt;
      v += w * w * e * dt;
      const double ep = inertia * v - p_hat;
      const double k1 = std::fabs(v) > 0.05 ? k1_high : k1_low;
      p_hat += (tau_hat + k1 * ep) * dt;
      tau_hat += k2 * ep * dt;
      t += dt;
    }
    double velocity = 0;
    const double module = estimate_after(ObserverKind::kKalman, tau, 0.0, sample, &velocity);
    EXPECT_NEAR(module, tau_hat, 0.03 * tau) << "at " << sample << " s";
  }
}

// ---- bad input -------------------------------------------------------------------------------

TEST(JointBadInput, NoValueSentinelInAnyFieldRejectsTheWholeCommand) {
  Bench b;
  HostCommand good = command_at(0.1, 0.0, 0.7);
  good.sequence = 7;
  ASSERT_EQ(b.send(good), CommandError::kOk);
  b.step(0.0);
  ASSERT_EQ(b.joint.request_mode(Mode::kPositionHold), ModeError::kOk);
  b.step(0.0);
  const Q16 torque_before = b.joint.terms().torque_command_nm;
  auto spoilers = std::vector<void (*)(HostCommand&)>{
      [](HostCommand& c) { c.position_ref_rad = Q24::from_raw(kNoValue); },
      [](HostCommand& c) { c.velocity_ref_rad_s = Q20::from_raw(kNoValue); },
      [](HostCommand& c) { c.gravity_torque_nm = Q16::from_raw(kNoValue); },
      [](HostCommand& c) { c.inertia_kgm2 = ltp::fx::Q<26>::from_raw(kNoValue); },
      [](HostCommand& c) { c.coupled_momentum_nms = ltp::fx::Q24::from_raw(kNoValue); },
      [](HostCommand& c) { c.model_torque_nm = Q16::from_raw(kNoValue); },
  };
  for (auto spoil : spoilers) {
    HostCommand bad = good;
    bad.sequence = 8;
    spoil(bad);
    EXPECT_EQ(b.send(bad), CommandError::kMissingValue);
    EXPECT_EQ(b.joint.state().host_sequence, 7);
    b.step(0.0);
    EXPECT_EQ(b.joint.terms().torque_command_nm, torque_before);  // the previous command stays
  }
  EXPECT_TRUE(b.joint.state().fault_flags & fault::kBadHostCommand);
}

TEST(JointBadInput, OutOfRangeReferencesAreRejected) {
  Bench b;
  HostCommand c = command_at(3.0);
  EXPECT_EQ(b.send(c), CommandError::kPositionOutOfLimits);
  c = command_at(0.0, -7.0);
  EXPECT_EQ(b.send(c), CommandError::kVelocityOutOfLimits);
  c = command_at(0.0, 0.0, 4.5);
  EXPECT_EQ(b.send(c), CommandError::kGravityOutOfLimits);
  c = command_at();
  c.inertia_kgm2 = ltp::fx::Q<26>::from_real(-0.1);
  EXPECT_EQ(b.send(c), CommandError::kInertiaNotPositive);
  // None was accepted: no torque mode is possible.
  b.step(0.0);
  EXPECT_EQ(b.joint.request_mode(Mode::kPassiveLeadThrough), ModeError::kNoFreshHostCommand);
}

TEST(JointBadInput, EncoderCounterWrapIsContinuous) {
  JointParameters p;
  p.encoder_zero_counts = INT32_MAX - 1000;  // the joint's zero just below the wrap
  JointModule joint;
  ASSERT_EQ(joint.load_parameters(p), ParameterError::kOk);
  // 1.5 counts per tick forward through the wrap of the 32-bit counter.
  uint32_t raw = static_cast<uint32_t>(p.encoder_zero_counts);
  double expected_counts = 0;
  for (uint32_t k = 1; k <= 4000; ++k) {
    const uint32_t step = (k % 2 == 0) ? 2u : 1u;
    raw += step;
    expected_counts += step;
    joint.tick({static_cast<int32_t>(raw), Q16::zero(), k});
  }
  const double rad_per_count = 2 * std::numbers::pi / p.encoder_counts_per_rev;
  EXPECT_NEAR(joint.state().position_rad.to_double(), expected_counts * rad_per_count, 1e-6);
  EXPECT_NEAR(joint.state().velocity_rad_s.to_double(), 1.5 * rad_per_count * 4000, 1e-3);
  EXPECT_EQ(joint.state().fault_flags, 0);
}

TEST(JointBadInput, StalledOrJumpingTimeBaseLatchesAFault) {
  for (int64_t jump : {0, 2, -1, 1000}) {
    Bench b;
    const HostCommand c = command_at();
    b.send(c);
    b.step(0.0);
    ASSERT_EQ(b.joint.request_mode(Mode::kPassiveLeadThrough), ModeError::kOk);
    b.run(10, 0.0, &c);
    EXPECT_EQ(b.joint.state().fault_flags, 0);
    b.tick_ = static_cast<uint32_t>(b.tick_ + jump - 1);  // the next step adds one
    b.step(0.0);
    EXPECT_TRUE(b.joint.state().fault_flags & fault::kTimeBase) << jump;
    EXPECT_EQ(b.joint.state().mode, Mode::kSafeStop) << jump;
  }
}

TEST(JointBadInput, TickCounterWrapIsNotAFault) {
  Bench b;
  b.tick_ = UINT32_MAX - 50;
  const HostCommand c = command_at();
  b.send(c);
  b.step(0.0);
  ASSERT_EQ(b.joint.request_mode(Mode::kPassiveLeadThrough), ModeError::kOk);
  b.run(200, 0.0, &c);  // through the wrap, host refreshing
  EXPECT_EQ(b.joint.state().fault_flags, 0);
  EXPECT_EQ(b.joint.state().mode, Mode::kPassiveLeadThrough);
}

TEST(JointBadInput, GarbageInputsNeverExceedTheLimitsOrCrash) {
  std::mt19937_64 rng(3);
  for (int trial = 0; trial < 20; ++trial) {
    JointParameters p;
    p.observer = trial % 2 ? ObserverKind::kReactionForce : ObserverKind::kKalman;
    p.friction_model = static_cast<FrictionModel>(trial % 3);
    JointModule joint;
    ASSERT_EQ(joint.load_parameters(p), ParameterError::kOk);
    uint32_t tick = static_cast<uint32_t>(rng());
    for (int i = 0; i < 5000; ++i) {
      HostCommand c;
      c.position_ref_rad = Q24::from_raw(static_cast<int32_t>(rng()));
      c.velocity_ref_rad_s = Q20::from_raw(static_cast<int32_t>(rng()) >> (rng() % 32));
      c.gravity_torque_nm = Q16::from_raw(static_cast<int32_t>(rng()) >> (rng() % 32));
      c.inertia_kgm2 = ltp::fx::Q<26>::from_raw(static_cast<int32_t>(rng()) >> (rng() % 32));
      c.coupled_momentum_nms = ltp::fx::Q24::from_raw(static_cast<int32_t>(rng()));
      c.model_torque_nm = Q16::from_raw(static_cast<int32_t>(rng()));
      joint.accept_host_command(c, tick + static_cast<uint32_t>(rng() % 3));
      if (rng() % 50 == 0) joint.request_mode(static_cast<Mode>(rng() % 7));
      if (rng() % 100 == 0) joint.rearm();
      tick += (rng() % 100 == 0) ? static_cast<uint32_t>(rng()) : 1u;
      const int32_t encoder = static_cast<int32_t>(rng());
      const Q16 current =
          Q16::from_raw(rng() % 10 == 0 ? INT32_MIN : static_cast<int32_t>(rng()) >> (rng() % 32));
      const Q16 out = joint.tick({encoder, current, tick});
      const TickTerms& t = joint.terms();
      ASSERT_LE(std::fabs(out.to_double()), p.current_limit_a.to_double());
      ASSERT_LE(std::fabs(t.torque_command_nm.to_double()), p.torque_limit_nm.to_double());
      if (joint.state().mode == Mode::kSafeStop) {
        ASSERT_LE(std::fabs(t.torque_command_nm.to_double()),
                  p.safe_stop_torque_limit_nm.to_double());
      }
      if (joint.state().mode == Mode::kOff) {
        ASSERT_EQ(out, Q16::zero());
      }
    }
  }
}

}  // namespace
