// Property tests of the wire's per-joint scales (docs/protocol.md, "Wire scales") at the bounds
// issue 12 sets: for any joint from a 0.2 Nm wrist to a 150 Nm shoulder, torques travel with a
// step of at most 1/4000 of the joint's torque limit and a range that covers it; inertia with a
// relative error of at most 0.1 % anywhere in 1e-5 .. 20 kg m^2; coupled momentum with a step
// of at most M_ii x 1e-3 rad/s. Each value goes through the real codec (encode_references on
// the host side, a JointLink on the joint side), not through the sizing formula alone.
#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "ltp/host/board_parameters.hpp"
#include "ltp/protocol/links.hpp"
#include "ltp/protocol/messages.hpp"

namespace ltp {
namespace {

// One reference through an FD part and a joint's link at scales w.
protocol::JointReference round_trip(const protocol::JointReference& sent,
                                    const protocol::WireScales& w) {
  protocol::CanFrame frames[protocol::kClassicReferenceChunks];
  const uint8_t n = protocol::encode_references(protocol::Profile::fd, 5, &sent, 1, frames, &w);
  EXPECT_EQ(n, 1);
  protocol::JointLink link(1, protocol::Profile::fd);
  EXPECT_TRUE(link.set_wire_scales(w));
  protocol::JointEvent event{};
  EXPECT_EQ(link.receive(frames[0], event), protocol::DecodeStatus::ok);
  EXPECT_EQ(event, protocol::JointEvent::reference);
  return link.reference();
}

protocol::JointReference reference_with(double torque_nm, double inertia_kgm2,
                                        double momentum_nms) {
  protocol::JointReference r;
  r.q_ref_rad = fx::Q16::zero();
  r.qd_ref_rad_s = fx::Q16::zero();
  r.gravity_torque_nm = fx::Q16::from_double_saturating(torque_nm);
  r.model_torque_nm = fx::Q16::from_double_saturating(-torque_nm);
  r.inertia_kgm2 = fx::Q<26>::from_double_saturating(inertia_kgm2);
  r.coupled_momentum_nms = fx::Q24::from_double_saturating(momentum_nms);
  return r;
}

TEST(WireScales, TorqueStepAtMostAQuarterThousandthOfTheLimitAndRangeBeyondIt) {
  std::mt19937 rng(12);
  // Log-spaced torque limits from a 0.2 Nm wrist to a 150 Nm shoulder, both ends included.
  for (int k = 0; k <= 60; ++k) {
    const double limit_nm = 0.2 * std::pow(150.0 / 0.2, k / 60.0);
    const protocol::WireScales w = host::wire_scales_for(limit_nm, 0.01);
    ASSERT_TRUE(protocol::is_valid(w)) << limit_nm;
    const double step_nm = std::ldexp(1.0, w.torque_lsb_exponent);
    EXPECT_LE(step_nm, limit_nm / 4000.0) << limit_nm;
    const protocol::SignalSpec gravity = protocol::scaled_signal(protocol::kRefGravity, w);
    const protocol::SignalSpec tau_ext = protocol::scaled_signal(protocol::kStateTauExt, w);
    EXPECT_GE(protocol::signal_max(gravity), limit_nm) << limit_nm;
    EXPECT_LE(protocol::signal_min(gravity), -limit_nm) << limit_nm;
    EXPECT_GE(protocol::signal_max(tau_ext), limit_nm) << limit_nm;
    // Values at the limit, at zero and anywhere between come back within half a step.
    std::uniform_real_distribution<double> within(-limit_nm, limit_nm);
    for (double torque : {limit_nm, -limit_nm, 0.0, within(rng), within(rng), within(rng)}) {
      const protocol::JointReference got = round_trip(reference_with(torque, 0.01, 0.0), w);
      EXPECT_NEAR(got.gravity_torque_nm.to_double(), torque, step_nm / 2 + 1.0 / 65536)
          << limit_nm << " " << torque;
      EXPECT_NEAR(got.model_torque_nm.to_double(), -torque, step_nm / 2 + 1.0 / 65536)
          << limit_nm << " " << torque;
      // tau_ext in the joint's state frame, the other direction.
      protocol::JointState s;
      s.joint = 1;
      s.tau_ext_nm = fx::Q16::from_double_saturating(torque);
      protocol::JointState back;
      ASSERT_EQ(protocol::decode(protocol::encode(protocol::Profile::fd, s, w), back, w),
                protocol::DecodeStatus::ok);
      EXPECT_NEAR(back.tau_ext_nm.to_double(), torque, step_nm / 2 + 1.0 / 65536)
          << limit_nm << " " << torque;
    }
  }
}

TEST(WireScales, InertiaWithinATenthOfAPercentFrom1em5To20) {
  // Every M_ii in 1e-5 .. 20 kg m^2 (log-spaced), sent at scales sized for it, and at the
  // scales of a joint whose inertia is 8x larger or 15x smaller at its sizing posture (a
  // joint's M_ii changes with the posture; the scales do not).
  for (int k = 0; k <= 400; ++k) {
    const double inertia = 1e-5 * std::pow(20.0 / 1e-5, k / 400.0);
    for (double sized_for : {inertia, inertia * 8.0, inertia / 15.0}) {
      const protocol::WireScales w = host::wire_scales_for(10.0, sized_for);
      if (sized_for < 1e-5 || sized_for > 20.0) continue;  // outside the floor's range
      ASSERT_TRUE(protocol::is_valid(w));
      ASSERT_GE(inertia, protocol::inertia_wire_min(w)) << inertia << " sized for " << sized_for;
      ASSERT_LE(inertia, protocol::inertia_wire_max(w)) << inertia << " sized for " << sized_for;
      // As the coordinator sends it: rounded once, to the minifloat.
      protocol::JointReference sent = reference_with(0.0, inertia, 0.0);
      sent.inertia_kgm2 = protocol::inertia_from_code(
          protocol::inertia_code_raw(std::llround(std::ldexp(inertia, 40)), 40, w), w);
      const protocol::JointReference got = round_trip(sent, w);
      EXPECT_EQ(got.inertia_kgm2, sent.inertia_kgm2) << "the minifloat's values are exact in Q26";
      EXPECT_LE(std::abs(got.inertia_kgm2.to_double() / inertia - 1.0), 1e-3)
          << inertia << " sized for " << sized_for;
    }
  }
}

TEST(WireScales, CoupledMomentumStepAtMostAThousandthOfInertiaPerRadPerSecond) {
  std::mt19937 rng(3);
  for (int k = 0; k <= 200; ++k) {
    const double inertia = 1e-5 * std::pow(20.0 / 1e-5, k / 200.0);
    const protocol::WireScales w = host::wire_scales_for(10.0, inertia);
    const double step_nms = std::ldexp(1.0, w.momentum_lsb_exponent);
    // The floor holds where the module's Q24 can resolve it (M_ii >= 6e-5 kg m^2; below, the
    // step is Q24's own 6e-8 N m s, the finest the module takes).
    if (inertia * 1e-3 >= std::ldexp(1.0, protocol::kMomentumLsbExponentMin)) {
      EXPECT_LE(step_nms, inertia * 1e-3) << inertia;
    }
    // The range carries at least the joint's own M_ii x 4 rad/s.
    const double range_nms =
        protocol::signal_max(protocol::scaled_signal(protocol::kRefCoupledMomentum, w));
    EXPECT_GE(range_nms,
              std::min(4.0 * inertia, 8191.0 * std::ldexp(1.0, protocol::kMomentumLsbExponentMax)))
        << inertia;
    std::uniform_real_distribution<double> within(-range_nms, range_nms);
    for (double momentum : {0.0, within(rng), within(rng)}) {
      const protocol::JointReference got = round_trip(reference_with(0.0, inertia, momentum), w);
      EXPECT_NEAR(got.coupled_momentum_nms.to_double(), momentum,
                  step_nms / 2 + std::ldexp(1.0, -24))
          << inertia;
    }
  }
}

TEST(WireScales, ABlockStatesTheScalesItsJointNeeds) {
  // The scales reach the board in its parameter block; a value outside the protocol's ranges
  // is refused by the host's own check (protocol::is_valid) as the firmware refuses it.
  protocol::WireScales bad;
  bad.torque_lsb_exponent = 1;
  EXPECT_FALSE(protocol::is_valid(bad));
  protocol::JointLink link(1, protocol::Profile::fd);
  const protocol::WireScales before = link.wire_scales();
  EXPECT_FALSE(link.set_wire_scales(bad));
  EXPECT_EQ(link.wire_scales().torque_lsb_exponent, before.torque_lsb_exponent);
}

}  // namespace
}  // namespace ltp
