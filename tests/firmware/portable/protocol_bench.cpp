// Instructions per call of the CAN codec and the joint node on the Cortex-M4 (QEMU, -icount
// shift=0). Inputs come from tables filled before measuring, every result goes through an empty
// asm so it is really computed, and each figure is the average over many calls with the cost of
// the empty loop subtracted (ltp::board::instructions_per_call_x100).
//
//   state_encode_<p>, state_decode_<p>       one joint's state frame (8 bytes, both profiles)
//   references_encode_7_<p>                  encode_references for 7 joints (FD: 2 parts; classic:
//                                            10 chunks)
//   link_receive_fd_part                     JointLink::receive of its own FD reference part
//                                            (decode of its record, sequence check)
//   link_receive_classic_chunk               JointLink::receive of one chunk of a classic cycle
//                                            (average over the 10 chunks of 7 joints)
//   node_receive_cycle_<p>                   JointNode::receive of a whole cycle's frames: Sync +
//                                            7 joints' references (FD 3 frames, classic 11),
//                                            including the module's accept_host_command
//   node_next_transmit                       JointNode::next_transmit of one queued frame
//   node_tick_with_state_frame               JointNode::tick when a state frame is due (the
//                                            module's tick in off mode + the frame's encode)
//   node_tick_without_state_frame            the same tick with no Sync since the last one
//   node_host_cycle_fd_active                a whole 1 ms host cycle of a joint in active lead-
//                                            through on an FD bus: receive the cycle (Sync + 2
//                                            parts), 4 ticks at 4 kHz, send the state frame
// and the field-level building blocks the frames are made of (fields.hpp):
//   field_encode_q16_20bit, field_decode_q16_20bit   one signed 20-bit signal (the state's q)
//   field_put_bits_20bit, field_get_bits_20bit       its bit packing alone
#include "ltp/board/instruction_counter.hpp"
#include "ltp/node/joint_node.hpp"
#include "ltp/protocol/links.hpp"
#include "ltp/protocol/messages.hpp"
#include "support/report.hpp"

namespace {

using namespace ltp::protocol;
using ltp::board::instructions_now;
using ltp::board::instructions_per_call_x100;
using ltp::fx::Q16;

constexpr uint32_t kTable = 64;
constexpr uint32_t kCalls = 4000;
constexpr uint8_t kJoints = 7;
constexpr uint8_t kNodeJoint = 3;

// Inputs, made before any measurement.
JointState g_states[kTable];
CanFrame g_state_frames[2][kTable];
JointReference g_refs[kTable][kJoints];
// One cycle's frames per table entry and profile: Sync, then the references.
constexpr uint8_t kMaxCycleFrames = 1 + kClassicReferenceChunks;
CanFrame g_cycle[2][kTable][kMaxCycleFrames];
uint8_t g_cycle_frames[2][kTable];

JointReference reference_for(ltp::test::SplitMix64& rng) {
  // Values the module accepts: inside its limits, inertia positive.
  JointReference r;
  r.q_ref_rad = Q16::from_raw(static_cast<int32_t>(rng.next_u32() % 131072u) - 65536);
  r.qd_ref_rad_s = Q16::from_raw(static_cast<int32_t>(rng.next_u32() % 65536u) - 32768);
  r.gravity_torque_nm = Q16::from_raw(static_cast<int32_t>(rng.next_u32() % 262144u) - 131072);
  r.model_torque_nm = Q16::from_raw(static_cast<int32_t>(rng.next_u32() % 262144u) - 131072);
  r.inertia_kgm2 =
      ltp::fx::convert<26>(Q16::from_raw(static_cast<int32_t>(2048 + rng.next_u32() % 8192u)));
  r.coupled_momentum_nms =
      ltp::fx::convert<24>(Q16::from_raw(static_cast<int32_t>(rng.next_u32() % 4096u) - 2048));
  return r;
}

void fill_tables() {
  ltp::test::SplitMix64 rng(11);
  for (uint32_t i = 0; i < kTable; ++i) {
    JointState& s = g_states[i];
    s.joint = static_cast<uint8_t>(1 + i % kMaxJoints);
    s.q_rad = Q16::from_raw(static_cast<int32_t>(rng.next_u32() >> 13) - (1 << 18));
    s.qd_rad_s = Q16::from_raw(static_cast<int32_t>(rng.next_u32() >> 12) - (1 << 19));
    s.motor_torque_nm = Q16::from_raw(static_cast<int32_t>(rng.next_u32() >> 10) - (1 << 21));
    s.tau_ext_nm = Q16::from_raw(static_cast<int32_t>(rng.next_u32() >> 12) - (1 << 19));
    s.mode = static_cast<JointMode>(i % kJointModeCount);
    s.fault = (i & 8u) != 0;
    s.sequence_echo = static_cast<uint8_t>(i & 3u);
    s.joint_counter = static_cast<uint8_t>((i >> 2) & 3u);
    g_state_frames[0][i] = encode(Profile::classic, s);
    g_state_frames[1][i] = encode(Profile::fd, s);
    for (uint8_t j = 0; j < kJoints; ++j) g_refs[i][j] = reference_for(rng);
    for (uint8_t p = 0; p < 2; ++p) {
      const Profile profile = p == 1 ? Profile::fd : Profile::classic;
      // Sequences of consecutive table entries differ, so every Sync opens a new cycle.
      const auto sequence = static_cast<uint8_t>(i);
      g_cycle[p][i][0] = encode(profile, Sync{sequence});
      g_cycle_frames[p][i] = static_cast<uint8_t>(
          1 + encode_references(profile, sequence, g_refs[i], kJoints, &g_cycle[p][i][1]));
    }
  }
}

uint64_t state_encode_x100(Profile p) {
  static Profile profile;
  profile = p;
  return instructions_per_call_x100(
      [](uint32_t i) {
        const CanFrame f = encode(profile, g_states[i % kTable]);
        ltp::test::keep(f.data[0]);
        ltp::test::keep(f.data[7]);
      },
      kCalls);
}

uint64_t state_decode_x100(ltp::test::Report& report, uint8_t p) {
  static uint8_t profile;
  static uint32_t ok;
  profile = p;
  ok = 0;
  const uint64_t x100 = instructions_per_call_x100(
      [](uint32_t i) {
        JointState s;
        ok += decode(g_state_frames[profile][i % kTable], s) == DecodeStatus::ok ? 1u : 0u;
        ltp::test::keep(s.q_rad.raw());
        ltp::test::keep(s.tau_ext_nm.raw());
      },
      kCalls);
  LTP_CHECK(report, ok == kCalls);
  return x100;
}

uint64_t references_encode_x100(ltp::test::Report& report, Profile p) {
  static Profile profile;
  static CanFrame frames[kClassicReferenceChunks];
  static uint32_t count;
  profile = p;
  count = 0;
  const uint64_t x100 = instructions_per_call_x100(
      [](uint32_t i) {
        count += encode_references(profile, static_cast<uint8_t>(i), g_refs[i % kTable], kJoints,
                                   frames);
        ltp::test::keep(frames[0].data[2]);
      },
      kCalls);
  LTP_CHECK(report, count == kCalls * (p == Profile::fd ? 2u : 10u));
  return x100;
}

uint64_t link_receive_fd_part_x100(ltp::test::Report& report) {
  // Joint 3's part (part 0) of each table cycle, after that cycle's Sync: the Sync is received
  // outside the measurement, so the figure is the part's receive alone. Each measured call
  // handles a new cycle: Sync (not measured), then the part (measured), in batches.
  static JointLink link(kNodeJoint, Profile::fd);
  static uint32_t references;
  references = 0;
  uint64_t net = 0;
  uint64_t empty = 0;
  constexpr uint32_t kBatches = 4000;
  for (uint32_t b = 0; b < kBatches; ++b) {
    const uint32_t i = b % kTable;
    JointEvent e = JointEvent::none;
    link.receive(g_cycle[1][i][0], e);
    const uint64_t t0 = instructions_now();
    const DecodeStatus st = link.receive(g_cycle[1][i][1], e);
    const uint64_t t1 = instructions_now();
    asm volatile("" : : "r"(st) : "memory");
    const uint64_t t2 = instructions_now();
    net += t1 - t0;
    empty += t2 - t1;
    references += (st == DecodeStatus::ok && e == JointEvent::reference) ? 1u : 0u;
  }
  LTP_CHECK(report, references == kBatches);
  return ((net > empty ? net - empty : 0) * 100 + kBatches / 2) / kBatches;
}

uint64_t link_receive_classic_chunk_x100(ltp::test::Report& report) {
  static JointLink link(kNodeJoint, Profile::classic);
  static uint32_t references;
  references = 0;
  uint64_t net = 0;
  uint64_t empty = 0;
  constexpr uint32_t kBatches = 1000;
  uint32_t chunks = 0;
  for (uint32_t b = 0; b < kBatches; ++b) {
    const uint32_t i = b % kTable;
    JointEvent e = JointEvent::none;
    link.receive(g_cycle[0][i][0], e);
    const uint8_t n = g_cycle_frames[0][i];
    const uint64_t t0 = instructions_now();
    for (uint8_t k = 1; k < n; ++k) {
      link.receive(g_cycle[0][i][k], e);
      references += e == JointEvent::reference ? 1u : 0u;
    }
    const uint64_t t1 = instructions_now();
    for (uint8_t k = 1; k < n; ++k) asm volatile("" : : "r"(k) : "memory");
    const uint64_t t2 = instructions_now();
    net += t1 - t0;
    empty += t2 - t1;
    chunks += n - 1u;
  }
  LTP_CHECK(report, references == kBatches && link.errors().total() == 0);
  return ((net > empty ? net - empty : 0) * 100 + chunks / 2) / chunks;
}

ltp::node::JointNode g_node_classic(kNodeJoint, Profile::classic);
ltp::node::JointNode g_node_fd(kNodeJoint, Profile::fd);

uint64_t node_receive_cycle_x100(ltp::test::Report& report, uint8_t p) {
  static ltp::node::JointNode* node;
  static uint8_t profile;
  static uint32_t tick;
  node = p == 1 ? &g_node_fd : &g_node_classic;
  profile = p;
  tick = 0;
  const uint64_t x100 = instructions_per_call_x100(
      [](uint32_t i) {
        const uint32_t c = i % kTable;
        for (uint8_t k = 0; k < g_cycle_frames[profile][c]; ++k)
          ltp::test::keep(node->receive(g_cycle[profile][c][k], tick));
        tick += 4;
      },
      kCalls);
  // Every cycle's reference reached the module and was accepted; no frame was rejected.
  LTP_CHECK(report, node->counters().references_accepted == kCalls &&
                        node->counters().references_rejected == 0);
  LTP_CHECK(report, node->link().errors().total() == 0);
  return x100;
}

uint64_t node_next_transmit_x100(ltp::test::Report& report) {
  // Fill the queue (8 parameter answers, outside the measurement), then time the 8 pops.
  ltp::node::JointNode& node = g_node_fd;
  ParameterRequest r;
  r.joint = kNodeJoint;
  r.op = ParameterOp::abort;
  const CanFrame request = encode(Profile::fd, r);
  constexpr uint32_t kBatches = 1000;
  constexpr uint8_t kFrames = ltp::node::JointNode::kTransmitQueueFrames;
  uint64_t net = 0;
  uint64_t empty = 0;
  uint32_t popped = 0;
  for (uint32_t b = 0; b < kBatches; ++b) {
    for (uint8_t k = 0; k < kFrames; ++k) node.receive(request, 0);
    CanFrame f;
    const uint64_t t0 = instructions_now();
    for (uint8_t k = 0; k < kFrames; ++k) {
      popped += node.next_transmit(f) ? 1u : 0u;
      ltp::test::keep(f.data[1]);
    }
    const uint64_t t1 = instructions_now();
    for (uint8_t k = 0; k < kFrames; ++k) asm volatile("" : : "r"(k) : "memory");
    const uint64_t t2 = instructions_now();
    net += t1 - t0;
    empty += t2 - t1;
  }
  LTP_CHECK(report, popped == kBatches * kFrames && node.counters().transmit_overflows == 0);
  return ((net > empty ? net - empty : 0) * 100 + popped / 2) / popped;
}

uint64_t node_tick_x100(ltp::test::Report& report, bool with_sync) {
  // A fresh node in off mode; with_sync: each measured tick follows a new cycle's Sync
  // (received outside the measurement), so it queues a state frame, taken out outside too.
  static ltp::node::JointNode node_with(kNodeJoint, Profile::fd);
  static ltp::node::JointNode node_without(kNodeJoint, Profile::fd);
  ltp::node::JointNode& node = with_sync ? node_with : node_without;
  constexpr uint32_t kBatches = 2000;
  uint64_t net = 0;
  uint64_t empty = 0;
  uint32_t states = 0;
  Q16 last_command{};
  for (uint32_t b = 0; b < kBatches; ++b) {
    if (with_sync) node.receive(encode(Profile::fd, Sync{static_cast<uint8_t>(b)}), b);
    ltp::joint::BoardInputs in;
    in.tick_count = b;
    in.encoder_counts = 1000;
    in.motor_current_a = last_command;  // follows the command (a frozen reading is a stuck sensor)
    const uint64_t t0 = instructions_now();
    const Q16 out = node.tick(in);
    last_command = out;
    const uint64_t t1 = instructions_now();
    asm volatile("" : : "r"(out.raw()) : "memory");
    const uint64_t t2 = instructions_now();
    net += t1 - t0;
    empty += t2 - t1;
    CanFrame f;
    while (node.next_transmit(f)) states += f.id == kIdStateBase + kNodeJoint ? 1u : 0u;
  }
  LTP_CHECK(report, states == (with_sync ? kBatches : 0u));
  LTP_CHECK(report, node.module().state().fault_flags == 0);
  return ((net > empty ? net - empty : 0) * 100 + kBatches / 2) / kBatches;
}

uint64_t node_host_cycle_active_x100(ltp::test::Report& report) {
  static ltp::node::JointNode node(kNodeJoint, Profile::fd);
  static uint32_t tick;
  static uint32_t sent;
  tick = 0;
  sent = 0;
  // Enter active lead-through: a first cycle (a fresh host command), then the mode command.
  for (uint8_t k = 0; k < g_cycle_frames[1][0]; ++k) node.receive(g_cycle[1][0][k], tick);
  node.receive(encode(Profile::fd, ModeCommand{kNodeJoint, ModeCommandKind::set_mode,
                                               JointMode::active_lead_through,
                                               node.link().last_sync_sequence()}),
               tick);
  LTP_CHECK(report, node.module().state().mode == ltp::joint::Mode::kActiveLeadThrough);
  constexpr uint32_t kCycles = 2000;
  const uint64_t x100 = instructions_per_call_x100(
      [](uint32_t i) {
        const uint32_t c = (i + 1) % kTable;
        for (uint8_t k = 0; k < g_cycle_frames[1][c]; ++k)
          ltp::test::keep(node.receive(g_cycle[1][c][k], tick));
        for (uint32_t t = 0; t < 4; ++t) {
          ltp::joint::BoardInputs in;
          in.tick_count = ++tick;
          in.encoder_counts = static_cast<int32_t>(tick / 16u);  // creeping: 0.005 rad/s, dither on
          static Q16 last_command{};
          in.motor_current_a =
              last_command;  // follows the command (a frozen reading is a stuck sensor)
          last_command = node.tick(in);
          ltp::test::keep(last_command.raw());
        }
        CanFrame f;
        while (node.next_transmit(f)) ++sent;
      },
      kCycles);
  LTP_CHECK(report, sent == kCycles && node.module().state().fault_flags == 0);
  LTP_CHECK(report, node.module().state().mode == ltp::joint::Mode::kActiveLeadThrough);
  return x100;
}

}  // namespace

int main() {
  ltp::test::Report report;
  fill_tables();
  ltp::board::instruction_counter_start();
  constexpr uint32_t kCalibrationIterations = 100000;
  const uint64_t measured = ltp::board::instruction_counter_calibrate(kCalibrationIterations);
  report.info_value("calibration_measured_instructions", static_cast<int64_t>(measured));
  LTP_CHECK(report, measured + 80 >= 2 * kCalibrationIterations &&
                        measured <= 2 * kCalibrationIterations + 80);
  report.info_value("sizeof_CanFrame_bytes", static_cast<int64_t>(sizeof(CanFrame)));
  report.info_value("sizeof_JointLink_bytes", static_cast<int64_t>(sizeof(JointLink)));
  report.info_value("sizeof_JointNode_bytes", static_cast<int64_t>(sizeof(ltp::node::JointNode)));

  const uint64_t state_encode = state_encode_x100(Profile::fd);
  const uint64_t state_decode = state_decode_x100(report, 1);
  const uint64_t references_fd = references_encode_x100(report, Profile::fd);
  const uint64_t fd_part = link_receive_fd_part_x100(report);
  ltp::test::print_bench("state_encode_classic", state_encode_x100(Profile::classic));
  ltp::test::print_bench("state_encode_fd", state_encode);
  ltp::test::print_bench("state_decode_classic", state_decode_x100(report, 0));
  ltp::test::print_bench("state_decode_fd", state_decode);
  ltp::test::print_bench("references_encode_7_fd", references_fd);
  ltp::test::print_bench("references_encode_7_classic",
                         references_encode_x100(report, Profile::classic));
  ltp::test::print_bench("link_receive_fd_part", fd_part);
  // Regression guards on the codec's own figures: measured when written (783, 606, 6135, 882)
  // plus 10 %, so a slowdown of the codec fails this test. The node figures below also contain
  // the joint module's accept_host_command and tick (firmware/joint, its own benchmark), so
  // they are reported, not guarded here.
  LTP_CHECK(report, state_encode <= 861 * 100);
  LTP_CHECK(report, state_decode <= 667 * 100);
  LTP_CHECK(report, references_fd <= 6749 * 100);
  LTP_CHECK(report, fd_part <= 970 * 100);
  ltp::test::print_bench("link_receive_classic_chunk", link_receive_classic_chunk_x100(report));
  ltp::test::print_bench("node_receive_cycle_fd", node_receive_cycle_x100(report, 1));
  ltp::test::print_bench("node_receive_cycle_classic", node_receive_cycle_x100(report, 0));
  ltp::test::print_bench("node_next_transmit", node_next_transmit_x100(report));
  ltp::test::print_bench("node_tick_with_state_frame", node_tick_x100(report, true));
  ltp::test::print_bench("node_tick_without_state_frame", node_tick_x100(report, false));
  ltp::test::print_bench("node_host_cycle_fd_active", node_host_cycle_active_x100(report));

  // Field building blocks: the state frame's q signal (20 bits signed at bit 0).
  static uint8_t payload[8];
  ltp::test::print_bench("field_encode_q16_20bit", instructions_per_call_x100(
                                                       [](uint32_t i) {
                                                         encode_q16(payload, kStateQ,
                                                                    g_states[i % kTable].q_rad);
                                                         ltp::test::keep(payload[1]);
                                                       },
                                                       kCalls));
  ltp::test::print_bench(
      "field_decode_q16_20bit",
      instructions_per_call_x100(
          [](uint32_t i) {
            ltp::test::keep(decode_q16(g_state_frames[0][i % kTable].data, kStateQ).raw());
          },
          kCalls));
  ltp::test::print_bench("field_put_bits_20bit",
                         instructions_per_call_x100(
                             [](uint32_t i) {
                               put_bits(payload, kStateQ.start_bit, kStateQ.bit_count,
                                        static_cast<uint32_t>(g_states[i % kTable].q_rad.raw()));
                               ltp::test::keep(payload[1]);
                             },
                             kCalls));
  ltp::test::print_bench("field_get_bits_20bit",
                         instructions_per_call_x100(
                             [](uint32_t i) {
                               ltp::test::keep(get_bits(g_state_frames[0][i % kTable].data,
                                                        kStateQ.start_bit, kStateQ.bit_count));
                             },
                             kCalls));
  return report.finish();
}
