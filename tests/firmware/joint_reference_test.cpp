// Reference equivalence: the fixed-point joint module and the double-precision reference
// (tests/firmware/reference) driven with the same long random and scripted inputs, in every
// mode, with both observers and all three friction settings, at several tick rates. Bounds
// (issue 3): torque command error <= 1e-3 of the torque limit, tau_ext estimate error <= 2e-3
// of it, dither edges on the same ticks, and the same modes and fault flags.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <numbers>
#include <random>
#include <string>

#include "joint_reference.hpp"
#include "ltp/joint/joint_module.hpp"

namespace {

using namespace ltp::joint;
using ltp::fx::Q16;
using ltp::fx::Q24;

struct Worst {
  double torque_nm = 0;
  double external_nm = 0;
  double current_a = 0;
  uint64_t ticks = 0;
  uint64_t decision_splits = 0;
};

// The scripted joint motion: segments of rest, slow creep (stiction range), ramps, sines and
// fast moves, so that every decision (moving, high-speed gains, dither) switches many times.
double scripted_position(uint64_t k, double f) {
  const double t = static_cast<double>(k) / f;
  const double phase = std::fmod(t, 8.0);
  if (phase < 1.0) return 0.2;                                          // still
  if (phase < 2.0) return 0.2 + 0.004 * (phase - 1.0);                  // creep 4 mrad/s
  if (phase < 4.0) return 0.204 + 0.3 * std::sin(1.7 * (phase - 2.0));  // swing, up to 0.5 rad/s
  if (phase < 5.0) return 0.204 + 0.3 * std::sin(3.4) - 0.02 * (phase - 4.0);
  return 0.204 + 0.3 * std::sin(3.4) - 0.02 +
         0.6 * std::sin(2.0 * (phase - 5.0)) * std::exp(-(phase - 5.0));
}

class Drive {
 public:
  Drive(const JointParameters& p, uint64_t seed) : p_(p), ref_(p), rng_(seed) {
    EXPECT_EQ(joint_.load_parameters(p), ParameterError::kOk);
    rad_per_count_ = 2 * std::numbers::pi / p.encoder_counts_per_rev;
    limit_ = p.torque_limit_nm.to_double();
  }

  // Runs `ticks` ticks. Position from the script plus a random walk; current noisy; a host at
  // 1 kHz sending references near the position, random gravity and coupled terms, and mode
  // requests, watchdog lapses and re-arms from time to time.
  void run(uint64_t ticks, Worst* worst) {
    std::uniform_real_distribution<double> unit(-1.0, 1.0);
    const double f = p_.tick_rate_hz;
    const uint32_t host_period = std::max<uint32_t>(1, p_.tick_rate_hz / 1000);
    double walk = 0;
    uint64_t silent_until = 0;
    HostCommand c{};
    for (uint64_t k = 1; k <= ticks; ++k) {
      const uint32_t tick = start_tick_ + static_cast<uint32_t>(k);
      walk += 2e-6 * unit(rng_);
      const double q = scripted_position(k, f) + walk;
      const auto counts = static_cast<int32_t>(std::llround(q / rad_per_count_));
      // Now and then an overcurrent spike (latched fault, safe stop) on both.
      const double current =
          (k % 30011 == 15000) ? 1.6
                               : 0.2 * std::sin(static_cast<double>(k) * 0.01) + 0.05 * unit(rng_);
      // Host cycle.
      if (k % host_period == 0 && k >= silent_until) {
        c.position_ref_rad = Q24::from_double_saturating(q + 0.01 * unit(rng_));
        c.velocity_ref_rad_s = Q20::from_double_saturating(0.2 * unit(rng_));
        c.gravity_torque_nm = Q16::from_double_saturating(1.5 * std::sin(q) + 0.1 * unit(rng_));
        c.inertia_kgm2 = ltp::fx::Q<26>::from_double_saturating(0.02 + 0.01 * unit(rng_));
        c.coupled_momentum_nms = ltp::fx::Q24::from_double_saturating(0.002 * unit(rng_));
        c.model_torque_nm = Q16::from_double_saturating(-1.5 * std::sin(q) + 0.05 * unit(rng_));
        ASSERT_EQ(joint_.accept_host_command(c, tick - 1), CommandError::kOk);
        ref_.accept_host_command(reference::to_reference(c), tick - 1);
        // Mode changes between ticks, the same on both.
        const uint32_t dice = static_cast<uint32_t>(rng_() % 1000);
        if (dice < 6) {
          const auto m = static_cast<Mode>(1 + dice % 4);
          joint_.request_mode(m);
          ref_.request_mode(m);
        } else if (dice < 7) {
          joint_.request_mode(Mode::kSafeStop);
          ref_.request_mode(Mode::kSafeStop);
        } else if (dice < 10) {
          joint_.rearm();
          ref_.rearm();
        } else if (dice < 11) {
          silent_until = k + static_cast<uint64_t>(f * 0.03);  // a 30 ms host lapse: watchdog
        }
      }
      const Q16 out = joint_.tick({counts, Q16::from_double_saturating(current), tick});
      ref_.begin_tick(counts, Q16::from_double_saturating(current).to_double(), tick);
      // A decision may differ where the two velocities straddle a threshold by rounding: check
      // that it is so, then follow the module's decision.
      const uint8_t flags = joint_.state().status_flags;
      const reference::Decisions module_decisions{(flags & status::kMoving) != 0,
                                                  (flags & status::kHighSpeedGains) != 0};
      const reference::Decisions ref_decisions = ref_.decisions();
      if (module_decisions.moving != ref_decisions.moving ||
          module_decisions.high_speed != ref_decisions.high_speed) {
        const double v = std::fabs(ref_.velocity_rad_s());
        const double near = std::min({std::fabs(v - p_.motion_on_velocity_rad_s.to_double()),
                                      std::fabs(v - p_.motion_off_velocity_rad_s.to_double()),
                                      std::fabs(v - p_.kalman_switch_velocity_rad_s.to_double())});
        ASSERT_LT(near, 1e-5) << "decisions differ far from a threshold at tick " << k;
        ref_.adopt_decisions(module_decisions);
        ++worst->decision_splits;
      }
      const reference::Output r = ref_.finish_tick();
      const TickTerms& t = joint_.terms();
      ASSERT_EQ(joint_.state().mode, r.mode) << "tick " << k;
      ASSERT_EQ(joint_.state().fault_flags, r.fault_flags) << "tick " << k;
      ASSERT_EQ(t.dither_positive, r.dither_positive) << "dither edge on a different tick: " << k;
      const double torque_error = std::fabs(t.torque_command_nm.to_double() - r.torque_command_nm);
      const double external_error =
          std::fabs(joint_.state().external_torque_nm.to_double() - r.external_torque_nm);
      const double current_error = std::fabs(out.to_double() - r.current_command_a);
      ASSERT_LE(torque_error, 1e-3 * limit_) << "tick " << k;
      ASSERT_LE(std::fabs(t.friction_mean_nm.to_double() - r.friction_mean_nm), 1e-3 * limit_)
          << "tick " << k;
      ASSERT_LE(external_error, 2e-3 * limit_) << "tick " << k;
      worst->torque_nm = std::max(worst->torque_nm, torque_error);
      worst->external_nm = std::max(worst->external_nm, external_error);
      worst->current_a = std::max(worst->current_a, current_error);
      ++worst->ticks;
      modes_seen_ |= 1u << static_cast<unsigned>(r.mode);
    }
  }
  uint32_t modes_seen() const { return modes_seen_; }

 private:
  JointParameters p_;
  JointModule joint_;
  reference::JointReference ref_;
  std::mt19937_64 rng_;
  double rad_per_count_ = 0;
  double limit_ = 0;
  uint32_t start_tick_ = 4000000000u;  // the board counter wraps during the run
  uint32_t modes_seen_ = 0;
};

void report(const char* name, const Worst& w, double limit) {
  std::printf(
      "%s: %llu ticks, max |torque error| %.3g Nm (%.3g of the limit), max |tau_ext error| %.3g Nm "
      "(%.3g), "
      "max |current error| %.3g A, decision splits %llu\n",
      name, static_cast<unsigned long long>(w.ticks), w.torque_nm, w.torque_nm / limit,
      w.external_nm, w.external_nm / limit, w.current_a,
      static_cast<unsigned long long>(w.decision_splits));
  ::testing::Test::RecordProperty(std::string(name) + "_torque_error_nm",
                                  std::to_string(w.torque_nm));
  ::testing::Test::RecordProperty(std::string(name) + "_external_error_nm",
                                  std::to_string(w.external_nm));
}

struct Case {
  const char* name;
  uint32_t rate_hz;
  ObserverKind observer;
  FrictionModel friction;
  FrictionDynamics friction_dynamics = FrictionDynamics::kStatic;
};

class JointReferenceEquivalence : public ::testing::TestWithParam<Case> {};

TEST_P(JointReferenceEquivalence, TorqueAndExternalTorqueWithinBoundsDitherOnTheSameTicks) {
  const Case& c = GetParam();
  JointParameters p;
  p.tick_rate_hz = c.rate_hz;
  p.observer = c.observer;
  p.friction_model = c.friction;
  p.friction_dynamics = c.friction_dynamics;
  Drive drive(p, 1000 + c.rate_hz);
  Worst worst;
  // 60 s of joint time: the script repeats every 8 s, the host does something every ~0.2 s.
  const uint64_t ticks = static_cast<uint64_t>(c.rate_hz) * 60;
  drive.run(ticks, &worst);
  report(c.name, worst, p.torque_limit_nm.to_double());
  // Every mode was exercised.
  for (Mode m : {Mode::kOff, Mode::kPassiveLeadThrough, Mode::kActiveLeadThrough,
                 Mode::kPositionHold, Mode::kTrajectoryReplay, Mode::kSafeStop}) {
    EXPECT_TRUE(drive.modes_seen() & (1u << static_cast<unsigned>(m)))
        << "mode " << static_cast<int>(m) << " never ran";
  }
}

INSTANTIATE_TEST_SUITE_P(
    Modes, JointReferenceEquivalence,
    ::testing::Values(
        Case{"kalman_sigmoid_4k", 4000, ObserverKind::kKalman, FrictionModel::kTwoSigmoid},
        Case{"rfob_sigmoid_4k", 4000, ObserverKind::kReactionForce, FrictionModel::kTwoSigmoid},
        Case{"kalman_coulomb_1k", 1000, ObserverKind::kKalman, FrictionModel::kCoulombViscous},
        Case{"rfob_coulomb_20k", 20000, ObserverKind::kReactionForce,
             FrictionModel::kCoulombViscous},
        Case{"kalman_none_7919", 7919, ObserverKind::kKalman, FrictionModel::kNone},
        Case{"kalman_sigmoid_presliding_4k", 4000, ObserverKind::kKalman,
             FrictionModel::kTwoSigmoid, FrictionDynamics::kPresliding},
        Case{"rfob_coulomb_presliding_1k", 1000, ObserverKind::kReactionForce,
             FrictionModel::kCoulombViscous, FrictionDynamics::kPresliding}),
    [](const ::testing::TestParamInfo<Case>& param_info) {
      return std::string(param_info.param.name);
    });

}  // namespace
