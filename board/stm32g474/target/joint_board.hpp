// The joint board's run-time state and its control tick (TIM6 update interrupt).
//
// Who owns what (no locks anywhere, and no context ever waits for another):
//   FDCAN receive IRQ (priority 4)  only producer of the Rx SpscQueue
//   control tick IRQ  (priority 6)  the JointNode (receive, tick, next_transmit), the Tx FIFO,
//                                   the encoder and ADC; producer of the current setpoint
//                                   (DoubleBuffer, read by the FOC current loop, which runs at
//                                   a higher priority: DoubleBuffer's precondition) and of the
//                                   parameter snapshots (SpscQueue, read by the main loop)
//   main loop (thread mode)         watchdog, bus-off recovery, flash writes
// The node's frames arrive through the queue and are handed to node.receive() inside the tick,
// before node.tick(): so the node is only ever touched by one context, and a command that
// arrived before a tick is used by that tick.
#pragma once

#include <cstdint>

#include "ltp/board/stm32g474/board_parameters.hpp"
#include "ltp/board/stm32g474/double_buffer.hpp"
#include "ltp/board/stm32g474/phase_current.hpp"
#include "ltp/board/stm32g474/spsc_queue.hpp"
#include "ltp/board/stm32g474/torque_command.hpp"
#include "ltp/joint/parameters.hpp"
#include "ltp/node/joint_node.hpp"

namespace ltp::board::stm32g474::target {

// What the flash holds: the board's own block and the joint module's last written block.
struct StoredParameters {
  BoardParameters board;
  uint16_t joint_block_bytes;  // 0: no joint block stored (defaults used)
  uint8_t joint_block[joint::kParameterBlockBytes];
};

struct JointBlockSnapshot {
  uint16_t bytes = 0;
  uint8_t block[joint::kParameterBlockBytes] = {};
};

struct TickStatistics {
  uint32_t ticks = 0;
  uint32_t last_cycles = 0;  // core clocks of the last tick body (DWT)
  uint32_t max_cycles = 0;
  uint32_t frames_received = 0;
  uint32_t frames_deferred = 0;  // left in the queue for the next tick (budget reached)
  uint32_t decode_errors = 0;    // node.receive() verdicts other than ok
  uint32_t encoder_errors = 0;   // ticks whose angle frame failed (the last good angle used)
  uint32_t adc_errors = 0;
  uint32_t frames_not_sent = 0;  // Tx FIFO full or bus-off
  uint32_t current_clamped = 0;  // ticks the power stage limit cut the module's command
};

// Frames handed to the node per tick, at most: bounds the tick's time. 6 = two full hardware
// FIFOs; the host sends about 3 frames a joint cycle.
inline constexpr uint32_t kMaxFramesPerTick = 6;

// Set up before the tick starts (main). board.node_id is 1..14. sensors_ok: the start-up
// checks of the current sense and the encoder passed (else the fault output stays asserted).
void joint_board_init(const BoardParameters& board, const uint8_t* joint_block,
                      uint16_t joint_block_bytes, uint16_t current_offset_counts, bool sensors_ok);

// The tick body; tim6_dac_handler() clears the interrupt flag and calls it.
void control_tick();

uint32_t tick_count();
const TickStatistics& tick_statistics();
// The current loop's side of the setpoint hand-off (the FOC interface, torque_command.hpp).
const DoubleBuffer<CurrentSetpoint>& current_setpoint();
// New joint parameter blocks written by the host, to be saved by the main loop.
SpscQueue<JointBlockSnapshot, 2>& joint_block_snapshots();
node::JointNode& joint_node();

}  // namespace ltp::board::stm32g474::target
