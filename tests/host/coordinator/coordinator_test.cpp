// The host coordinator against the protocol's own joint-side decoder (protocol::JointLink):
// what it sends each cycle, how it reads states, the missing-joint safe stop, mode commands,
// hold, replay and active references, bad settings, and no Eigen allocation per cycle.
#include <algorithm>
#include <array>
#include <cmath>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include <functional>

#include "ltp/coordinator/coordinator.hpp"
#include "ltp/host/board_parameters.hpp"
#include "ltp/host/model_loader.hpp"
#include "ltp/protocol/links.hpp"
#include "ltp/source_tree.hpp"

namespace ltp::coordinator {
namespace {

using protocol::CanFrame;

host::LoadedRobot yumi() {
  return host::load_robot(std::string(ltp::source_tree::models_dir()) + "/yumi_arm/yumi_arm.yaml");
}

// Joints as seen from the wire: one JointLink per joint decodes what the host sends, and the
// test writes the state frames the joints would send.
struct WireJoints {
  explicit WireJoints(int n) {
    for (int j = 1; j <= n; ++j) links.emplace_back(static_cast<uint8_t>(j), protocol::Profile::fd);
    q.assign(static_cast<std::size_t>(n), 0.0);
    qd.assign(static_cast<std::size_t>(n), 0.0);
    tau_ext.assign(static_cast<std::size_t>(n), 0.0);
    modes.assign(static_cast<std::size_t>(n), protocol::JointMode::off);
    scales.assign(static_cast<std::size_t>(n), protocol::WireScales{});
  }
  // Each joint's wire scales as the coordinator uses them (its boards' blocks).
  void use_scales_of(const Coordinator& c, const host::Model& model) {
    for (int i = 0; i < c.joint_count(); ++i) {
      const auto node = static_cast<std::size_t>(model.actuated(i).actuator.can_node_id - 1);
      scales[node] = c.wire_scales(i);
      EXPECT_TRUE(links[node].set_wire_scales(scales[node]));
    }
  }
  // Every joint decodes every frame; returns the mode commands seen. With `follow`, each joint
  // then reports the mode it was commanded (set_mode; a rearm leaves it in off), as a joint
  // that obeys would.
  std::vector<protocol::ModeCommand> hear(const CanFrame* frames, std::size_t count) {
    std::vector<protocol::ModeCommand> commands;
    for (std::size_t k = 0; k < count; ++k) {
      for (auto& link : links) {
        protocol::JointEvent event{};
        const protocol::DecodeStatus status = link.receive(frames[k], event);
        // A mode command in the very first cycle comes before any Sync: a joint refuses it
        // (nothing to check its sequence against) and takes the coordinator's repeat.
        if (frames[k].id == protocol::kIdModeCommand &&
            status == protocol::DecodeStatus::bad_sequence) {
          ++refused_mode_commands;
          continue;
        }
        EXPECT_EQ(status, protocol::DecodeStatus::ok);
        if (event != protocol::JointEvent::mode_command) continue;
        const protocol::ModeCommand& m = link.mode_command();
        if (link.joint() == 1) commands.push_back(m);
        if (follow && (m.joint == 0 || m.joint == link.joint())) {
          modes[static_cast<std::size_t>(link.joint() - 1)] =
              m.kind == protocol::ModeCommandKind::set_mode ? m.mode : protocol::JointMode::off;
        }
      }
    }
    return commands;
  }
  bool follow = true;
  int refused_mode_commands = 0;
  CanFrame state_frame(int index) const {
    protocol::JointState s;
    s.joint = static_cast<uint8_t>(index + 1);
    s.q_rad = fx::Q16::from_double_saturating(q[static_cast<std::size_t>(index)]);
    s.qd_rad_s = fx::Q16::from_double_saturating(qd[static_cast<std::size_t>(index)]);
    s.tau_ext_nm = fx::Q16::from_double_saturating(tau_ext[static_cast<std::size_t>(index)]);
    s.mode = modes[static_cast<std::size_t>(index)];
    return protocol::encode(protocol::Profile::fd, s, scales[static_cast<std::size_t>(index)]);
  }
  std::vector<protocol::JointLink> links;
  std::vector<protocol::WireScales> scales;
  std::vector<double> q, qd, tau_ext;
  std::vector<protocol::JointMode> modes;
};

CoordinatorSettings without_settling() {
  CoordinatorSettings s;
  s.settle_rate_per_s = 0.0;
  return s;
}

struct Fixture {
  explicit Fixture(CoordinatorSettings settings = {})
      : robot(yumi()), coordinator(robot, settings), joints(robot.model.actuated_joints()) {
    joints.use_scales_of(coordinator, robot.model);
  }
  // States of every joint but `skip` (model index), then one cycle; returns the frames.
  std::size_t step(int skip = -1) {
    for (int i = 0; i < coordinator.joint_count(); ++i) {
      if (i != skip) coordinator.receive(joints.state_frame(node(i) - 1));
    }
    const std::size_t n = coordinator.cycle(time_s, frames);
    time_s += 1e-3;
    commands = joints.hear(frames.data(), n);
    return n;
  }
  int node(int i) const { return robot.model.actuated(i).actuator.can_node_id; }
  host::LoadedRobot robot;
  Coordinator coordinator;
  WireJoints joints;
  std::array<CanFrame, kMaxFramesPerCycle> frames{};
  std::vector<protocol::ModeCommand> commands;
  double time_s = 0.0;
};

TEST(Coordinator, SendsSyncAndReferencesCarryingTheModelTermsAtTheMeasuredState) {
  Fixture f;
  const std::vector<double> q = {0.3, -0.8, 0.2, 0.9, -0.4, 0.6, 0.1};
  for (int i = 0; i < 7; ++i)
    f.joints.q[static_cast<std::size_t>(f.node(i) - 1)] = q[static_cast<std::size_t>(i)];
  f.step();
  const std::size_t n = f.step();
  // FD: Sync + two reference parts (5 + 2 joints); no mode command (off is confirmed at once).
  ASSERT_EQ(n, 3u);
  EXPECT_EQ(f.frames[0].id, protocol::kIdSync);
  EXPECT_EQ(f.frames[1].id, protocol::kIdReferenceFdBase);
  EXPECT_EQ(f.frames[2].id, protocol::kIdReferenceFdBase + 1);

  host::Data data(f.robot.model);
  host::VectorX qv(7), qdv = host::VectorX::Zero(7);
  for (int i = 0; i < 7; ++i)
    qv[i] = fx::Q16::from_double_saturating(q[static_cast<std::size_t>(i)]).to_double();
  host::cycle_terms(f.robot.model, data, qv, qdv);
  for (int i = 0; i < 7; ++i) {
    const protocol::JointLink& link = f.joints.links[static_cast<std::size_t>(f.node(i) - 1)];
    EXPECT_EQ(link.reference_sequence(), f.coordinator.status().sequence);
    const protocol::JointReference& r = link.reference();
    // Wire resolutions: q 2^-16 rad; torques the joint's scale (at most 1/4000 of its torque
    // limit), inertia 0.1 % (the minifloat's 2^-10), at the scales its designed block states.
    const protocol::WireScales& w = f.coordinator.wire_scales(i);
    const double torque_step_nm = std::ldexp(1.0, w.torque_lsb_exponent);
    EXPECT_NEAR(r.q_ref_rad.to_double(), qv[i], 1.0 / 65536) << i;  // off: q_ref = q
    EXPECT_NEAR(r.qd_ref_rad_s.to_double(), 0.0, 1e-9) << i;
    EXPECT_NEAR(r.gravity_torque_nm.to_double(),
                data.cycle[static_cast<std::size_t>(i)].gravity_torque_nm,
                torque_step_nm / 2 + 1.0 / 65536)
        << i;
    EXPECT_NEAR(r.model_torque_nm.to_double(),
                data.cycle[static_cast<std::size_t>(i)].model_torque_nm,
                torque_step_nm / 2 + 1.0 / 65536)
        << i;
    const double inertia = data.cycle[static_cast<std::size_t>(i)].inertia_kgm2;
    EXPECT_NEAR(r.inertia_kgm2.to_double(), inertia, inertia * 1e-3) << i;
  }
  // Gravity is not trivially zero at this posture: the test compares something.
  double largest_nm = 0.0;
  for (int i = 0; i < 7; ++i)
    largest_nm =
        std::max(largest_nm, std::abs(data.cycle[static_cast<std::size_t>(i)].gravity_torque_nm));
  EXPECT_GT(largest_nm, 0.1);
}

// Two cycles of a coordinator whose joints all report standing at q (model order).
void two_cycles_at(Coordinator& c, const host::Model& model, const std::vector<double>& q) {
  WireJoints joints(model.actuated_joints());
  std::array<CanFrame, kMaxFramesPerCycle> frames{};
  for (int cycle = 0; cycle < 2; ++cycle) {
    for (int i = 0; i < model.actuated_joints(); ++i) {
      const int node = model.actuated(i).actuator.can_node_id;
      joints.q[static_cast<std::size_t>(node - 1)] = q[static_cast<std::size_t>(i)];
      c.receive(joints.state_frame(node - 1));
    }
    c.cycle(1e-3 * cycle, frames);
  }
}

const std::vector<double> kPandaStretchedRad = {0.0, 1.57, 0.0, -0.1, 0.0, 1.6, 0.0};

// A Panda-class shoulder holds about 49 Nm of gravity stretched out. At scales sized for its
// joints (its URDF's 87 / 12 Nm effort limits; the config states no drive hardware, so it designs
// no block) the wire carries it; at the default block's scales (a 4 Nm wrist: +-8 Nm) the codec
// saturates it, and the coordinator counts and names it.
TEST(Coordinator, AValueBeyondTheWiresRangeIsCountedAndNamedNotSilent) {
  const host::LoadedRobot panda =
      host::load_robot(std::string(ltp::source_tree::models_dir()) + "/panda/panda.yaml");
  {
    CoordinatorSettings sized_scales;
    for (int i = 0; i < 7; ++i) {
      sized_scales.wire_scales.push_back(
          host::wire_scales_for(panda.model.actuated(i).limits.torque_max_nm,
                                host::wire_inertia_at_sizing_posture(panda.model, i)));
    }
    Coordinator sized(panda, sized_scales);
    two_cycles_at(sized, panda.model, kPandaStretchedRad);
    EXPECT_EQ(sized.status().wire_clipped_total, 0u) << sized.status().first_clipped_signal;
  }
  // Torque scales of a 4 Nm wrist on every joint (the inertia sized for each: only torques clip).
  CoordinatorSettings wrist_scales;
  for (int i = 0; i < 7; ++i) {
    wrist_scales.wire_scales.push_back(
        host::wire_scales_for(4.0, host::wire_inertia_at_sizing_posture(panda.model, i)));
  }
  Coordinator coordinator(panda, wrist_scales);
  two_cycles_at(coordinator, panda.model, kPandaStretchedRad);
  const std::vector<double>& q = kPandaStretchedRad;
  const CoordinatorStatus& s = coordinator.status();
  // Every gravity and model torque (C^T qd - G = -G at rest) beyond the wrist scale's +-8 Nm,
  // from the model itself; joint 2's -49 Nm is the first.
  host::Data data(panda.model);
  host::VectorX qv(7);
  for (int i = 0; i < 7; ++i)
    qv[i] = fx::Q16::from_double_saturating(q[static_cast<std::size_t>(i)]).to_double();
  host::cycle_terms(panda.model, data, qv, host::VectorX::Zero(7));
  const double range_nm = protocol::signal_max(
      protocol::scaled_signal(protocol::kRefGravity, wrist_scales.wire_scales[0]));
  int beyond = 0;
  for (int i = 0; i < 7; ++i) {
    beyond +=
        std::abs(data.cycle[static_cast<std::size_t>(i)].gravity_torque_nm) > range_nm ? 1 : 0;
    beyond += std::abs(data.cycle[static_cast<std::size_t>(i)].model_torque_nm) > range_nm ? 1 : 0;
  }
  EXPECT_GE(beyond, 2);
  EXPECT_EQ(s.wire_clipped_values, beyond);
  EXPECT_EQ(s.wire_clipped_total, 2u * static_cast<unsigned>(beyond));  // in each of the two cycles
  EXPECT_EQ(s.first_clipped_joint, 1);
  EXPECT_STREQ(s.first_clipped_signal, "gravity_torque");
  // The YuMi at rest carries nothing beyond the wire's range.
  Fixture f;
  f.step();
  f.step();
  EXPECT_EQ(f.coordinator.status().wire_clipped_total, 0u);
  EXPECT_EQ(f.coordinator.status().first_clipped_joint, -1);
}

TEST(Coordinator, AJointSilentForMoreThanNCyclesStopsTheArmAndIsReported) {
  Fixture f;
  for (int k = 0; k < 5; ++k) f.step();
  ASSERT_FALSE(f.coordinator.status().safe_stop);
  const int silent = 3;
  const int n_cycles = CoordinatorSettings{}.missing_after_cycles;
  for (int k = 0; k < n_cycles; ++k) {
    f.step(silent);
    ASSERT_FALSE(f.coordinator.status().safe_stop) << "after " << k + 1 << " silent cycles";
  }
  f.step(silent);  // N + 1 cycles old
  const CoordinatorStatus& s = f.coordinator.status();
  EXPECT_TRUE(s.safe_stop);
  EXPECT_EQ(s.mode, HostMode::safe_stop);
  EXPECT_EQ(s.missing_joints, 1);
  EXPECT_EQ(s.first_missing_joint, silent);
  EXPECT_TRUE(s.joints[silent].missing);
  ASSERT_EQ(f.commands.size(), 1u);
  EXPECT_EQ(f.commands[0].joint, 0);  // every joint
  EXPECT_EQ(f.commands[0].kind, protocol::ModeCommandKind::set_mode);
  EXPECT_EQ(f.commands[0].mode, protocol::JointMode::safe_stop);
  // Nothing but off while stopped, and no rearm while the joint is still silent.
  EXPECT_FALSE(f.coordinator.request_mode(HostMode::active));
  EXPECT_FALSE(f.coordinator.request_rearm());
  // It comes back: still stopped until the user re-arms.
  for (int k = 0; k < 3; ++k) f.step();
  EXPECT_TRUE(f.coordinator.status().safe_stop);
  EXPECT_EQ(f.coordinator.status().missing_joints, 0);
  EXPECT_TRUE(f.coordinator.request_rearm());
  f.step();
  ASSERT_EQ(f.commands.size(), 1u);
  EXPECT_EQ(f.commands[0].kind, protocol::ModeCommandKind::rearm);
  EXPECT_FALSE(f.coordinator.status().safe_stop);
  EXPECT_EQ(f.coordinator.status().mode, HostMode::off);
  EXPECT_TRUE(f.coordinator.request_mode(HostMode::passive));
}

TEST(Coordinator, AJointThatStopsByItselfStopsTheWholeArm) {
  Fixture f;
  f.step();
  f.joints.modes[4] = protocol::JointMode::safe_stop;  // e.g. its watchdog or a limit
  f.step();
  EXPECT_TRUE(f.coordinator.status().safe_stop);
  EXPECT_EQ(f.coordinator.status().first_stopped_joint,
            4);  // node 5 is model joint 4 on the YuMi arm
}

TEST(Coordinator, ModeCommandIsRepeatedUntilEveryJointReportsTheMode) {
  Fixture f;
  f.joints.follow = false;  // the test moves the joints' modes itself
  f.step();
  ASSERT_TRUE(f.coordinator.request_mode(HostMode::passive));
  f.step();
  ASSERT_EQ(f.commands.size(), 1u);
  EXPECT_EQ(f.commands[0].mode, protocol::JointMode::passive_lead_through);
  f.step();
  EXPECT_EQ(f.commands.size(), 1u);  // no joint has followed yet: repeated
  EXPECT_FALSE(f.coordinator.status().mode_confirmed);
  for (auto& m : f.joints.modes) m = protocol::JointMode::passive_lead_through;
  f.step();
  EXPECT_TRUE(f.commands.empty());
  EXPECT_TRUE(f.coordinator.status().mode_confirmed);
}

TEST(Coordinator, ARefusingJointIsNotSpammedAndStopsTheArm) {
  // The joints stay in off whatever they are told (a refusing board): the command is repeated
  // mode_command_repeats times, then, the joints still disagreeing with the arm's mode after as
  // many cycles again, the arm goes to safe stop instead of claiming hold.
  Fixture f;
  f.joints.follow = false;
  ASSERT_TRUE(f.coordinator.request_mode(HostMode::hold));
  int sent = 0;
  const int repeats = CoordinatorSettings{}.mode_command_repeats;
  for (int k = 0; k < 2 * repeats; ++k) {
    const std::size_t n = f.step();
    for (std::size_t i = 0; i < n; ++i) sent += f.frames[i].id == protocol::kIdModeCommand ? 1 : 0;
  }
  EXPECT_EQ(sent, repeats);  // on the bus (the first, before any Sync, each joint refuses)
  EXPECT_EQ(f.joints.refused_mode_commands, 7);
  EXPECT_FALSE(f.coordinator.status().mode_confirmed);
  EXPECT_FALSE(f.coordinator.status().safe_stop);
  for (int k = 0; k < 3; ++k) f.step();
  EXPECT_TRUE(f.coordinator.status().safe_stop);
  EXPECT_EQ(f.coordinator.status().mode, HostMode::safe_stop);
  EXPECT_EQ(f.coordinator.status().first_stopped_joint, 0);
}

TEST(Coordinator, AModeWaitsUntilEveryJointHasReportedItsState) {
  // Active references start at the measured state: entering before the states arrived would
  // start them at zero and pull the arm there.
  host::LoadedRobot robot = yumi();
  Coordinator c(robot, CoordinatorSettings{});
  std::array<CanFrame, kMaxFramesPerCycle> out{};
  ASSERT_TRUE(c.request_mode(HostMode::active));
  c.cycle(0.0, out);
  EXPECT_EQ(c.status().mode, HostMode::off);
  EXPECT_EQ(c.status().requested_mode, HostMode::active);
  WireJoints joints(7);
  joints.q.assign(7, 0.4);
  for (int j = 0; j < 6; ++j) c.receive(joints.state_frame(j));
  c.cycle(1e-3, out);
  EXPECT_EQ(c.status().mode, HostMode::off);  // joint 7 not heard yet
  for (int j = 0; j < 7; ++j) c.receive(joints.state_frame(j));
  c.cycle(2e-3, out);
  EXPECT_EQ(c.status().mode, HostMode::active);
  EXPECT_NEAR(c.position_ref_rad()[3], 0.4, 1e-3);
}

// The gravity and model terms depend on every joint's position: none is sent before every
// joint has reported one. A board that boots into the arm's safe stop keeps the gravity term of
// the first reference it gets; one computed with an unheard joint at 0 let the VM test's
// unbraked arm fall under safe stop (19 Dec).
TEST(Coordinator, NoReferenceBeforeEveryJointHasReportedItsState) {
  Fixture f;
  const std::vector<double> q = {0.3, -0.6, 0.2, 0.5, -0.4, 0.6, 0.1};
  for (int i = 0; i < 7; ++i)
    f.joints.q[static_cast<std::size_t>(f.node(i) - 1)] = q[static_cast<std::size_t>(i)];
  const auto references_in = [&](std::size_t n) {
    int refs = 0;
    for (std::size_t k = 0; k < n; ++k)
      refs += (f.frames[k].id & 0x7C0u) == protocol::kIdReferenceFdBase ? 1 : 0;
    return refs;
  };
  // Nobody answers yet (the host started first), then every joint but joint 3.
  for (int k = 0; k < 3; ++k) {
    const std::size_t n = f.coordinator.cycle(f.time_s, f.frames);
    f.time_s += 1e-3;
    f.joints.hear(f.frames.data(), n);
    EXPECT_EQ(references_in(n), 0) << "cycle " << k << ": references before any joint answered";
  }
  for (int k = 0; k < 3; ++k)
    EXPECT_EQ(references_in(f.step(2)), 0) << "references while joint 3 was never heard";
  for (const protocol::JointLink& link : f.joints.links)
    EXPECT_FALSE(link.has_reference()) << int(link.joint());
  // Joint 3 answers: the next cycle's references carry the terms at the measured posture.
  f.step();
  ASSERT_EQ(references_in(f.step()), 2);
  host::Data data(f.robot.model);
  host::VectorX qv(7), qdv = host::VectorX::Zero(7);
  for (int i = 0; i < 7; ++i)
    qv[i] = fx::Q16::from_double_saturating(q[static_cast<std::size_t>(i)]).to_double();
  host::cycle_terms(f.robot.model, data, qv, qdv);
  const int shoulder = 1;
  const protocol::JointLink& link = f.joints.links[static_cast<std::size_t>(f.node(shoulder) - 1)];
  const double step_nm = std::ldexp(1.0, f.coordinator.wire_scales(shoulder).torque_lsb_exponent);
  EXPECT_GT(std::abs(data.cycle[shoulder].gravity_torque_nm), 1.0);  // the term the arm hangs on
  EXPECT_NEAR(link.reference().gravity_torque_nm.to_double(),
              data.cycle[shoulder].gravity_torque_nm, step_nm);
}

TEST(Coordinator, HoldKeepsThePositionWhereHoldBegan) {
  Fixture f(without_settling());
  f.joints.q.assign(7, 0.25);
  f.step();
  ASSERT_TRUE(f.coordinator.request_mode(HostMode::hold));
  f.step();
  f.joints.q.assign(7, 0.5);  // pushed away
  f.step();
  for (int i = 0; i < 7; ++i) {
    EXPECT_NEAR(f.joints.links[static_cast<std::size_t>(i)].reference().q_ref_rad.to_double(), 0.25,
                1e-4);
  }
}

TEST(Coordinator, ReplayNeedsAPlanAndFollowsIt) {
  Fixture f(without_settling());
  EXPECT_FALSE(f.coordinator.request_mode(HostMode::replay));
  std::vector<teach::Waypoint> waypoints(2);
  waypoints[1].time_s = 1.0;
  for (int i = 0; i < 7; ++i) waypoints[1].q_rad[static_cast<std::size_t>(i)] = 0.2;
  teach::JointLimits limits;
  limits.joint_count = 7;
  for (int i = 0; i < 7; ++i) {
    limits.velocity_rad_s[static_cast<std::size_t>(i)] = 1.0;
    limits.acceleration_rad_s2[static_cast<std::size_t>(i)] = 5.0;
  }
  teach::JointArray start{};
  f.coordinator.set_replay_plan(teach::plan_replay(start, waypoints, limits, {}));
  f.step();
  ASSERT_TRUE(f.coordinator.request_mode(HostMode::replay));
  double last = -1.0;
  for (int k = 0; k < 1200; ++k) {
    f.step();
    const double q_ref = f.coordinator.position_ref_rad()[0];
    EXPECT_GE(q_ref, last - 1e-12);  // monotone towards the end point
    last = q_ref;
  }
  EXPECT_TRUE(f.coordinator.replay_finished());
  EXPECT_NEAR(f.joints.links[0].reference().q_ref_rad.to_double(), 0.2, 1e-4);
}

// A joint that stops short of the hold position (its PD against static friction) has the
// error integrated into a reference offset at settle_rate_per_s, clamped, frozen within the
// deadband, cleared by the next mode change; a joint that is where it should be gets none.
TEST(Coordinator, HoldSettlesAStaticErrorAndClearsItOnTheNextMode) {
  CoordinatorSettings s;  // defaults: 2 /s, +-0.05 rad, 0.001 rad deadband
  Fixture f(s);
  f.joints.q.assign(7, 0.25);
  f.step();
  ASSERT_TRUE(f.coordinator.request_mode(HostMode::hold));
  f.step();
  // Node 3 slips in one cycle (reported with the velocity of a slip, 5 rad/s: the coordinator
  // rejects a step its velocity does not explain) and sticks there.
  auto slip_to = [&](double q) {
    f.joints.qd[2] = q > f.joints.q[2] ? 5.0 : -5.0;
    f.joints.q[2] = q;
    f.step();
    f.joints.qd[2] = 0.0;
  };
  slip_to(0.23);  // 0.02 rad short
  const int stuck = [&] {
    for (int i = 0; i < 7; ++i) {
      if (f.node(i) == 3) return i;
    }
    return -1;
  }();
  ASSERT_GE(stuck, 0);
  for (int k = 0; k < 499; ++k) f.step();
  // 500 cycles of 1 ms at 2 /s on a 0.02 rad error: 0.02 rad of offset.
  EXPECT_NEAR(f.coordinator.settle_offset_rad()[stuck], 0.02, 1e-4);
  EXPECT_NEAR(f.joints.links[2].reference().q_ref_rad.to_double(), 0.27, 2e-4);
  for (int i = 0; i < 7; ++i) {
    if (i != stuck) {
      EXPECT_EQ(f.coordinator.settle_offset_rad()[i], 0.0);
    }
  }
  for (int k = 0; k < 2000; ++k) f.step();
  EXPECT_DOUBLE_EQ(f.coordinator.settle_offset_rad()[stuck], 0.05);  // clamped
  slip_to(0.2495);  // it broke free: inside the deadband, the offset stays
  for (int k = 0; k < 99; ++k) f.step();
  EXPECT_DOUBLE_EQ(f.coordinator.settle_offset_rad()[stuck], 0.05);
  slip_to(0.256);  // it slipped past the target: settled, the offset is frozen ...
  for (int k = 0; k < 99; ++k) f.step();
  EXPECT_DOUBLE_EQ(f.coordinator.settle_offset_rad()[stuck], 0.05);
  slip_to(0.24);  // ... even when it comes back short (no hunting around the target)
  for (int k = 0; k < 99; ++k) f.step();
  EXPECT_DOUBLE_EQ(f.coordinator.settle_offset_rad()[stuck], 0.05);
  ASSERT_TRUE(f.coordinator.request_mode(HostMode::passive));
  f.step();
  ASSERT_TRUE(f.coordinator.request_mode(HostMode::hold));
  f.step();
  EXPECT_EQ(f.coordinator.settle_offset_rad().cwiseAbs().maxCoeff(), 0.0);
  EXPECT_NEAR(f.joints.links[2].reference().q_ref_rad.to_double(), 0.24, 1e-4);

  CoordinatorSettings bad;
  bad.settle_rate_per_s = -1.0;
  EXPECT_THROW(Coordinator(f.robot, bad), CoordinatorError);
  bad.settle_rate_per_s = 1000.0;  // 1 per cycle at 1 kHz: an unstable loop, refused
  EXPECT_THROW(Coordinator(f.robot, bad), CoordinatorError);
}

TEST(Coordinator, ActiveReferencesMoveWithThePush) {
  Fixture f;
  f.step();
  ASSERT_TRUE(f.coordinator.request_mode(HostMode::active));
  const int pushed = 5;  // a wrist joint, model index
  f.joints.tau_ext[static_cast<std::size_t>(f.node(pushed) - 1)] = 0.5;
  for (int k = 0; k < 200; ++k) f.step();
  const host::VectorX& qd_ref = f.coordinator.velocity_ref_rad_s();
  EXPECT_GT(qd_ref[pushed], 0.01);
  EXPECT_GT(f.coordinator.position_ref_rad()[pushed], 0.0);
  // The reference went out on the wire too.
  EXPECT_GT(f.joints.links[static_cast<std::size_t>(f.node(pushed) - 1)]
                .reference()
                .qd_ref_rad_s.to_double(),
            0.01);
}

TEST(Coordinator, BadSettingsAndNodeIdsAreNamed) {
  const host::LoadedRobot robot = yumi();
  CoordinatorSettings s;
  s.missing_after_cycles = 0;
  try {
    Coordinator c(robot, s);
    FAIL() << "accepted missing_after_cycles = 0";
  } catch (const CoordinatorError& e) {
    EXPECT_NE(std::string(e.what()).find("missing_after_cycles"), std::string::npos) << e.what();
  }
  host::LoadedRobot twice = robot;
  twice.model.joints[2].actuator.can_node_id = 1;
  try {
    Coordinator c(twice, CoordinatorSettings{});
    FAIL() << "accepted a node id used twice";
  } catch (const CoordinatorError& e) {
    EXPECT_NE(std::string(e.what()).find("can_node_id"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("twice"), std::string::npos) << e.what();
  }
  CoordinatorSettings unstable;
  unstable.admittance = host::AdmittanceSettings::defaults_for(robot.model);
  unstable.admittance.inertia_scale = 0.3;
  EXPECT_THROW(Coordinator(robot, unstable), std::invalid_argument);
  Coordinator c(robot, CoordinatorSettings{});
  std::array<CanFrame, 2> small{};
  EXPECT_THROW(c.cycle(0.0, small), CoordinatorError);
}

TEST(Coordinator, BadFramesAreCountedAndChangeNothing) {
  Fixture f;
  f.joints.q.assign(7, 0.1);
  f.step();
  CanFrame bad = f.joints.state_frame(0);
  bad.length = 3;
  f.coordinator.receive(bad);
  f.coordinator.cycle(f.time_s, f.frames);
  EXPECT_EQ(f.coordinator.status().decode_errors.wrong_length, 1u);
  EXPECT_NEAR(f.coordinator.measured_position_rad()[0], 0.1, 1e-4);
}

}  // namespace
// Plausibility of every state (issue 13): a frame on a joint's identifier whose position jumps
// further than its velocity allows, whose velocity is beyond twice the joint's limit or whose
// position is beyond its limits is rejected (nothing is computed from it: the measured state
// stays the last accepted one) and the arm stops; a second transmitter on the identifier
// (more states than Syncs) too. After the user's rearm, with the bad frames gone, the joint is
// accepted again.
TEST(Coordinator, ImplausibleStatesAreRejectedAndStopTheArm) {
  struct Case {
    const char* reason;
    std::function<void(Fixture&, int)> spoof;
  };
  const std::vector<Case> cases{
      {"position jump",
       [](Fixture& f, int node) {
         WireJoints w(7);
         w.q = f.joints.q;
         w.q[static_cast<std::size_t>(node - 1)] = 1.3;  // a random payload's position
         f.coordinator.receive(w.state_frame(node - 1));
       }},
      {"velocity beyond",
       [](Fixture& f, int node) {
         WireJoints w(7);
         w.q = f.joints.q;
         w.qd.assign(7, 40.0);
         f.coordinator.receive(w.state_frame(node - 1));
       }},
      {"second transmitter",
       [](Fixture& f, int node) {
         for (int k = 0; k < 3; ++k) f.coordinator.receive(f.joints.state_frame(node - 1));
       }},
  };
  for (const Case& c : cases) {
    Fixture f;
    f.joints.q.assign(7, 0.3);
    for (int k = 0; k < 5; ++k) f.step();
    ASSERT_TRUE(f.coordinator.request_mode(HostMode::hold));
    for (int k = 0; k < 5; ++k) f.step();
    ASSERT_FALSE(f.coordinator.status().safe_stop) << c.reason;
    const int node = 3, index = [&] {
      for (int i = 0; i < 7; ++i) {
        if (f.node(i) == node) return i;
      }
      return -1;
    }();
    const double gravity_before =
        f.coordinator.references()[static_cast<std::size_t>(index)].gravity_torque_nm.to_double();
    // One cycle whose newest frame on node 3's identifier is the spoof (after the real states).
    for (int i = 0; i < 7; ++i) f.coordinator.receive(f.joints.state_frame(f.node(i) - 1));
    c.spoof(f, node);
    f.coordinator.cycle(f.time_s, f.frames);
    f.time_s += 1e-3;
    const CoordinatorStatus& s = f.coordinator.status();
    EXPECT_TRUE(s.safe_stop) << c.reason;
    EXPECT_EQ(s.first_implausible_joint, index) << c.reason;
    EXPECT_NE(std::string(s.first_implausible_reason).find(c.reason), std::string::npos)
        << s.first_implausible_reason;
    EXPECT_GE(s.implausible_states_total, 1u);
    EXPECT_NEAR(f.coordinator.measured_position_rad()[index], 0.3, 1e-4)
        << c.reason << ": computed from the bad state";
    EXPECT_NEAR(
        f.coordinator.references()[static_cast<std::size_t>(index)].gravity_torque_nm.to_double(),
        gravity_before, 1e-3)
        << c.reason;
    // The bad frames stop; the joints answer in safe stop; the user re-arms.
    for (auto& m : f.joints.modes) m = protocol::JointMode::safe_stop;
    for (int k = 0; k < 5; ++k) f.step();
    ASSERT_TRUE(f.coordinator.request_rearm()) << c.reason;
    for (int k = 0; k < 30; ++k) f.step();
    EXPECT_FALSE(f.coordinator.status().safe_stop)
        << c.reason << ": " << f.coordinator.status().first_implausible_reason;
  }
}

}  // namespace ltp::coordinator
