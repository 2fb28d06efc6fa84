// Instructions of the STM32G474 board's control tick without its peripheral waits, on the
// Cortex-M4 under QEMU (mps2-an386, -icount shift=0): what target/joint_board.cpp's
// control_tick() computes between the SPI/ADC transfers, with the same code and the same
// order: Rx elements decoded from the message RAM words (fdcan_message_ram), handed to
// JointNode::receive, JointNode::tick, the FOC setpoint hand-off (DoubleBuffer), and the
// queued frames encoded as Tx elements. The host cycle is 1 kHz and the tick 4 kHz, so every
// fourth tick carries a Sync and the two FD reference parts of a 7-joint arm (joint 1's part is
// a 64-byte frame with 5 joints' records); the joint runs in active
// lead-through (every feature on). Peripheral waits on the G474 come on top: 2 AS5047P frames
// at 5.3 MHz with CSn gaps (~7.4 us) and one ADC conversion (~0.6 us).
#include <cstdint>
#include <new>

#include "ltp/board/instruction_counter.hpp"
#include "ltp/board/stm32g474/double_buffer.hpp"
#include "ltp/board/stm32g474/fdcan_message_ram.hpp"
#include "ltp/board/stm32g474/torque_command.hpp"
#include "ltp/node/joint_node.hpp"
#include "ltp/protocol/messages.hpp"
#include "support/report.hpp"

namespace {

namespace bs = ltp::board::stm32g474;
namespace proto = ltp::protocol;
using ltp::fx::Q16;

constexpr uint8_t kJoint = 1;
constexpr uint8_t kArmJoints = 7;  // one YuMi arm: FD parts 0 (joints 1-5) and 1 (6-7)
constexpr uint32_t kCycles = 64;   // distinct host cycles, precomputed
constexpr uint32_t kTicksPerCycle = 4;
constexpr uint32_t kMaxFramesPerCycle = 4;

struct CycleFrames {
  bs::fdcan::BufferElement elements[kMaxFramesPerCycle];
  uint32_t count = 0;
};
CycleFrames g_cycles[kCycles];

alignas(ltp::node::JointNode) uint8_t g_node_storage[sizeof(ltp::node::JointNode)];
bs::DoubleBuffer<bs::CurrentSetpoint> g_setpoint;
bs::fdcan::BufferElement g_tx_element;
uint32_t g_tick = 0;
int32_t g_encoder = 0;
uint32_t g_frames_sent = 0;

// The host's frames for a cycle as the message RAM holds them (the Rx and Tx element layouts
// share word 0/1, so encode_tx_element gives the words the hardware would store).
void prepare_cycle(uint32_t cycle, CycleFrames& out) {
  proto::CanFrame frames[8];
  uint32_t n = 0;
  frames[n++] = proto::encode(proto::Profile::fd, proto::Sync{static_cast<uint8_t>(cycle)});
  proto::JointReference refs[kArmJoints];
  for (uint32_t j = 0; j < kArmJoints; ++j) {
    refs[j].q_ref_rad =
        Q16::from_raw(static_cast<int32_t>(6554 + 13 * cycle + 100 * j));  // ~0.1 rad, moving
    refs[j].qd_ref_rad_s = Q16::from_raw(static_cast<int32_t>(655 - 20 * (cycle % 7)));
    refs[j].gravity_torque_nm = Q16::from_real(0.5);
    refs[j].model_torque_nm = Q16::from_real(-0.5);
    refs[j].inertia_kgm2 = ltp::fx::Q<26>::from_real(0.01);
    refs[j].coupled_momentum_nms = ltp::fx::Q24::from_raw(0);
  }
  n += proto::encode_references(proto::Profile::fd, static_cast<uint8_t>(cycle), refs, kArmJoints,
                                frames + n);
  out.count = 0;
  for (uint32_t i = 0; i < n && out.count < kMaxFramesPerCycle; ++i) {
    if (bs::fdcan::encode_tx_element(frames[i], 0, out.elements[out.count]) ==
        bs::fdcan::EncodeStatus::kOk) {
      ++out.count;
    }
  }
}

ltp::node::JointNode* g_node = nullptr;
ltp::node::JointNode& node() {
  return *g_node;
}

// One tick of the board, as control_tick() does it, minus the peripheral transfers.
void board_tick(uint32_t i) {
  ltp::node::JointNode& n = node();
  const uint32_t tick = ++g_tick;
  if (i % kTicksPerCycle == 0) {
    const CycleFrames& c = g_cycles[(i / kTicksPerCycle) % kCycles];
    for (uint32_t k = 0; k < c.count; ++k) {
      const bs::fdcan::RxElement e = bs::fdcan::decode_rx_element(c.elements[k]);
      n.receive(e.frame, tick);
    }
  }
  g_encoder += (i & 8) != 0 ? 3 : -2;  // a joint moving back and forth
  ltp::joint::BoardInputs in;
  in.encoder_counts = g_encoder;
  // The measured current follows the command, as a current loop faster than a tick makes it
  // (plus 0.1 A of offset): a constant reading while the command moves is a stuck sensor.
  static Q16 last_command{};
  in.motor_current_a = Q16::from_raw(last_command.raw() + Q16::from_real(0.1).raw());
  in.tick_count = tick;
  const Q16 command = n.tick(in);
  last_command = command;
  const bs::CurrentCommand clamped = bs::clamp_to_power_stage(command, Q16::from_real(2.0));
  bs::CurrentSetpoint& s = g_setpoint.begin_write();
  s.iq_a = clamped.iq_a;
  s.id_a = Q16{};
  s.bridge_enabled = false;
  g_setpoint.publish();
  proto::CanFrame out;
  while (n.next_transmit(out)) {
    if (bs::fdcan::encode_tx_element(out, static_cast<uint8_t>(g_frames_sent), g_tx_element) ==
        bs::fdcan::EncodeStatus::kOk) {
      ++g_frames_sent;
    }
  }
  asm volatile("" : : "r"(g_tx_element[2]) : "memory");
}

}  // namespace

int main() {
  ltp::test::Report report;
  for (uint32_t c = 0; c < kCycles; ++c) prepare_cycle(c, g_cycles[c]);
  // Sync + both FD reference parts (the filters pass all parts; the node takes its own).
  LTP_CHECK(report, g_cycles[0].count == 3);
  g_node = new (g_node_storage) ltp::node::JointNode(kJoint, proto::Profile::fd);

  // Warm up with host data, then active lead-through (every feature of the tick on).
  for (uint32_t i = 0; i < 40; ++i) board_tick(i);
  proto::ModeCommand mode;
  mode.joint = kJoint;
  mode.kind = proto::ModeCommandKind::set_mode;
  mode.mode = proto::JointMode::active_lead_through;
  mode.sequence = node().link().last_sync_sequence();  // a command of the current cycle
  node().receive(proto::encode(proto::Profile::fd, mode), g_tick);
  LTP_CHECK(report, node().module().state().mode == ltp::joint::Mode::kActiveLeadThrough);

  ltp::board::instruction_counter_start();
  // Whole host cycles (4 ticks, the first with the cycle's frames), averaged.
  const uint64_t per_tick =
      ltp::board::instructions_per_call_x100([](uint32_t i) { board_tick(i); }, 8000);

  // Each tick on its own, the same sequence: frame ticks and quiet ticks apart, and the most
  // expensive of each. Single readings have a 40-instruction resolution (their sums over
  // thousands of ticks average it out); the cost of reading the counter is subtracted.
  uint64_t overhead = ~uint64_t{0};
  for (uint32_t k = 0; k < 64; ++k) {
    const uint64_t t0 = ltp::board::instructions_now();
    const uint64_t t1 = ltp::board::instructions_now();
    if (t1 - t0 < overhead) overhead = t1 - t0;
  }
  uint64_t frame_sum = 0, frame_max = 0, quiet_sum = 0, quiet_max = 0;
  constexpr uint32_t kMeasuredCycles = 2000;
  for (uint32_t k = 0; k < kMeasuredCycles * kTicksPerCycle; ++k) {
    const uint64_t t0 = ltp::board::instructions_now();
    board_tick(k);
    const uint64_t t1 = ltp::board::instructions_now();
    const uint64_t cost = t1 - t0 > overhead ? t1 - t0 - overhead : 0;
    if (k % kTicksPerCycle == 0) {
      frame_sum += cost;
      if (cost > frame_max) frame_max = cost;
    } else {
      quiet_sum += cost;
      if (cost > quiet_max) quiet_max = cost;
    }
  }
  ltp::test::print_bench("board_tick_average_of_host_cycle", per_tick);
  ltp::test::print_bench("board_tick_with_sync_and_reference_average",
                         frame_sum * 100 / kMeasuredCycles);
  ltp::test::print_bench("board_tick_with_sync_and_reference_max", frame_max * 100);
  ltp::test::print_bench("board_tick_without_frames_average",
                         quiet_sum * 100 / (kMeasuredCycles * (kTicksPerCycle - 1)));
  ltp::test::print_bench("board_tick_without_frames_max", quiet_max * 100);

  // The message RAM side alone: one FD reference element decoded, one state frame encoded.
  ltp::test::print_bench("decode_rx_element_fd_reference",
                         ltp::board::instructions_per_call_x100(
                             [](uint32_t i) {
                               const bs::fdcan::RxElement e =
                                   bs::fdcan::decode_rx_element(g_cycles[i % kCycles].elements[1]);
                               asm volatile("" : : "r"(e.frame.data[5]) : "memory");
                             },
                             2000));
  proto::JointState state;
  state.joint = kJoint;
  const proto::CanFrame state_frame = proto::encode(proto::Profile::fd, state);
  ltp::test::print_bench("encode_tx_element_state",
                         ltp::board::instructions_per_call_x100(
                             [&](uint32_t i) {
                               bs::fdcan::encode_tx_element(state_frame, static_cast<uint8_t>(i),
                                                            g_tx_element);
                               asm volatile("" : : "r"(g_tx_element[2]) : "memory");
                             },
                             2000));

  LTP_CHECK(report, node().module().state().mode == ltp::joint::Mode::kActiveLeadThrough);
  LTP_CHECK(report, node().module().state().fault_flags == 0);
  LTP_CHECK(report, g_frames_sent > 0);  // the state frames answered the Syncs
  report.info_value("state_frames_sent", g_frames_sent);

  // A tick in which the host's parameter write completes also validates the block and derives
  // the module's constants (JointModule::load_parameters; allowed only in off or safe stop).
  // Measured last: it resets the estimators.
  const ltp::joint::JointParameters parameters = node().module().parameters();
  LTP_CHECK(report,
            node().module().request_mode(ltp::joint::Mode::kOff) == ltp::joint::ModeError::kOk);
  const uint64_t t0 = ltp::board::instructions_now();
  const ltp::joint::ParameterError loaded = node().module().load_parameters(parameters);
  const uint64_t t1 = ltp::board::instructions_now();
  LTP_CHECK(report, loaded == ltp::joint::ParameterError::kOk);
  ltp::test::print_bench("joint_load_parameters", (t1 - t0) * 100);
  return report.finish();
}
