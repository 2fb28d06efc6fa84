#include "joint_board.hpp"

#include <new>

#include "board_config.hpp"
#include "fdcan.hpp"
#include "gpio.hpp"
#include "peripherals.hpp"
#include "registers.hpp"

namespace ltp::board::stm32g474::target {

namespace {

// The node lives in static storage, constructed by joint_board_init() (its joint number and
// profile come from the flash parameters, known only at run time): placement new into an
// aligned buffer, no heap.
alignas(node::JointNode) uint8_t g_node_storage[sizeof(node::JointNode)];
node::JointNode* g_node = nullptr;

DoubleBuffer<CurrentSetpoint> g_setpoint;
SpscQueue<JointBlockSnapshot, 2> g_snapshots;
JointBlockSnapshot g_snapshot_scratch;
uint8_t g_block_scratch[joint::kParameterBlockBytes];  // static: not on the tick's stack
TickStatistics g_stats;
volatile uint32_t g_tick_count = 0;

BoardParameters g_board{};
uint16_t g_current_offset = 0;
uint32_t g_parameter_requests_seen = 0;
int32_t g_encoder_counts = 0;  // multi-turn, joint side: wraps modulo 2^32 like the module expects
uint16_t g_last_angle = 0;
uint32_t g_encoder_failures_in_a_row = 0;
bool g_sensors_ok = false;

// Consecutive failed angle reads after which the joint is put into safe stop: 1 ms at 4 kHz.
// Fewer are bridged with the last good angle (a single corrupted SPI frame is not a fault).
constexpr uint32_t kEncoderFailureTicks = 4;

int32_t encoder_direction() {
  return g_board.encoder_reversed != 0 ? -1 : 1;
}

}  // namespace

void joint_board_init(const BoardParameters& board, const uint8_t* joint_block,
                      uint16_t joint_block_bytes, uint16_t current_offset_counts, bool sensors_ok) {
  g_board = board;
  g_sensors_ok = sensors_ok;
  g_current_offset = current_offset_counts;
  const auto profile = board.data_bit_rate_bps > board.nominal_bit_rate_bps
                           ? protocol::Profile::fd
                           : protocol::Profile::classic;
  g_node = new (g_node_storage) node::JointNode(board.node_id, profile);

  // The joint block from flash if one is stored and loads; else the module's defaults with
  // this board's tick rate and encoder resolution (an absolute encoder on the joint's output:
  // 2^14 counts per joint turn, zero applied by the board from its own parameters).
  // A stored block made for another tick rate or encoder would make the module's velocity and
  // position wrong: it is ignored (the host writes a matching one again).
  joint::JointParameters p;
  bool loaded = false;
  if (joint_block_bytes != 0 &&
      joint::deserialize(joint_block, joint_block_bytes, &p) == joint::ParameterError::kOk &&
      p.tick_rate_hz == board.tick_rate_hz && p.encoder_counts_per_rev == as5047p::kCountsPerTurn) {
    loaded = g_node->module().load_parameters(p) == joint::ParameterError::kOk;
  }
  if (!loaded) {
    p = joint::JointParameters{};
    p.tick_rate_hz = board.tick_rate_hz;
    p.encoder_counts_per_rev = as5047p::kCountsPerTurn;
    p.encoder_zero_counts = 0;
    g_node->module().load_parameters(p);
  }

  // The snapshot the tick compares against: the block now active (not a save trigger).
  g_snapshot_scratch.bytes = static_cast<uint16_t>(joint::serialize(
      g_node->module().parameters(), g_snapshot_scratch.block, joint::kParameterBlockBytes));

  // The first angle sets the multi-turn count: within half a turn of the zero, so the joint
  // starts at its absolute position.
  const EncoderSample first = encoder_read();
  g_last_angle = first.angle_counts;
  g_encoder_counts = encoder_direction() *
                     as5047p::wrapped_delta_counts(board.encoder_zero_counts, first.angle_counts);
}

void control_tick() {
  const uint32_t start = hw::reg(hw::dwt::kBase, hw::dwt::kCyccnt);
  node::JointNode& node = *g_node;
  const uint32_t tick = g_tick_count + 1;

  // 1. The bus: frames that arrived since the last tick, at most kMaxFramesPerTick.
  RxQueue& rx = fdcan_rx_queue();
  CanFrame frame;
  uint32_t handed = 0;
  while (handed < kMaxFramesPerTick && rx.pop(frame)) {
    if (node.receive(frame, tick) != protocol::DecodeStatus::ok) ++g_stats.decode_errors;
    ++handed;
  }
  g_stats.frames_received += handed;
  if (handed == kMaxFramesPerTick && rx.size() != 0) ++g_stats.frames_deferred;

  // 2. The fast signals.
  const EncoderSample encoder = encoder_read();
  if (encoder.angle_valid) {
    g_encoder_counts = static_cast<int32_t>(
        static_cast<uint32_t>(g_encoder_counts) +
        static_cast<uint32_t>(encoder_direction() *
                              as5047p::wrapped_delta_counts(g_last_angle, encoder.angle_counts)));
    g_last_angle = encoder.angle_counts;
    g_encoder_failures_in_a_row = 0;
  } else {
    ++g_stats.encoder_errors;  // bridged with the last good position...
    ++g_encoder_failures_in_a_row;
  }
  // ...but not for long: without a position the module's limits and observer act on stale data.
  const bool encoder_lost = g_encoder_failures_in_a_row >= kEncoderFailureTicks;
  if (encoder_lost && node.module().state().mode != joint::Mode::kSafeStop) {
    node.module().request_mode(joint::Mode::kSafeStop);
  }
  uint16_t raw_current = 0;
  fx::Q16 measured_a{};
  if (adc_read(raw_current)) {
    measured_a =
        current_a(raw_current, g_current_offset, fx::Q24::from_raw(g_board.amps_per_count_q24));
  } else {
    ++g_stats.adc_errors;
  }

  // 3. The joint module.
  joint::BoardInputs inputs;
  inputs.encoder_counts = g_encoder_counts;
  inputs.motor_current_a = measured_a;
  inputs.tick_count = tick;
  const fx::Q16 command_a = node.tick(inputs);

  // 4. The FOC interface: the q-axis setpoint, clamped again to the board's hardware limit.
  // The bridge stays disabled: this image has no power stage driver (torque_command.hpp).
  const CurrentCommand clamped =
      clamp_to_power_stage(command_a, fx::Q16::from_raw(g_board.current_limit_a_q16));
  if (clamped.saturated) ++g_stats.current_clamped;
  CurrentSetpoint& setpoint = g_setpoint.begin_write();
  setpoint.iq_a = clamped.iq_a;
  setpoint.id_a = fx::Q16{};
  setpoint.bridge_enabled = false;
  g_setpoint.publish();

  // 5. Frames the node queued: the state frame after a Sync, fault reports, parameter answers.
  while (node.next_transmit(frame)) {
    if (!fdcan_send(frame)) ++g_stats.frames_not_sent;
  }

  // 6. A parameter request may have written a new joint block: hand a copy to the main loop
  // for flash (only a written block differs from the last one handed over; a read costs one
  // compare). If the main loop still has two saves pending, the hand-over is retried each
  // tick until it fits, so no written block is left unsaved.
  const uint32_t requests = node.counters().parameter_requests;
  if (requests != g_parameter_requests_seen) {
    JointBlockSnapshot& s = g_snapshot_scratch;  // the block last handed over
    uint8_t* block = g_block_scratch;
    const auto bytes = static_cast<uint16_t>(
        joint::serialize(node.module().parameters(), block, joint::kParameterBlockBytes));
    bool changed = bytes != s.bytes;
    for (uint32_t i = 0; i < bytes && !changed; ++i) changed = block[i] != s.block[i];
    if (!changed) {
      g_parameter_requests_seen = requests;
    } else {
      s.bytes = bytes;
      for (uint32_t i = 0; i < bytes; ++i) s.block[i] = block[i];
      if (g_snapshots.push(s)) {
        g_parameter_requests_seen = requests;
      } else {
        s.bytes = 0;  // not handed over: differs again next tick, which retries
      }
    }
  }

  // 7. The fault output: healthy only with working sensors and no latched stop fault.
  const bool healthy = g_sensors_ok && !encoder_lost &&
                       (node.module().state().fault_flags & joint::fault::kStopMask) == 0;
  gpio_write(kHealthy, healthy);

  g_tick_count = tick;
  ++g_stats.ticks;
  const uint32_t cycles = hw::reg(hw::dwt::kBase, hw::dwt::kCyccnt) - start;
  g_stats.last_cycles = cycles;
  if (cycles > g_stats.max_cycles) g_stats.max_cycles = cycles;
}

uint32_t tick_count() {
  return g_tick_count;
}
const TickStatistics& tick_statistics() {
  return g_stats;
}
const DoubleBuffer<CurrentSetpoint>& current_setpoint() {
  return g_setpoint;
}
SpscQueue<JointBlockSnapshot, 2>& joint_block_snapshots() {
  return g_snapshots;
}
node::JointNode& joint_node() {
  return *g_node;
}

}  // namespace ltp::board::stm32g474::target

extern "C" void tim6_dac_handler() {
  namespace hw = ltp::board::stm32g474::hw;
  // Clear UIF first: the write reaches the peripheral before the handler returns, so the
  // interrupt does not fire a second time for the same update.
  hw::reg(hw::tim6::kBase, hw::tim6::kSr) = 0;
  ltp::board::stm32g474::target::control_tick();
}
