// FDCAN1 driver: classic and FD frames with bit-rate switching, the G4's fixed message RAM,
// the joint's acceptance filters, a transmit FIFO, receive interrupt into a lock-free SPSC
// queue, bus-off recovery. All bit-level work is in the portable, host-tested code
// (fdcan_config.hpp, fdcan_message_ram.hpp, bus_off_recovery.hpp); this file moves words.
//
// Contexts: the receive interrupt (line 0) is the queue's only producer; the control tick is
// its only consumer and the only caller of send(); the main loop only calls poll_bus() and
// reads counters. So no function here ever waits for another context or masks interrupts.
#pragma once

#include <cstdint>

#include "ltp/board/stm32g474/bus_off_recovery.hpp"
#include "ltp/board/stm32g474/can_frame.hpp"
#include "ltp/board/stm32g474/fdcan_config.hpp"
#include "ltp/board/stm32g474/spsc_queue.hpp"

namespace ltp::board::stm32g474::target {

// 16 frames: four host cycles of this joint's traffic (sync + reference part + a control
// frame) at a 1 kHz host rate, drained every 250 us tick.
using RxQueue = SpscQueue<CanFrame, 16>;

struct FdcanCounters {
  uint32_t received = 0;
  uint32_t fifo_lost = 0;       // the hardware FIFO overflowed (RF0L / RF1L)
  uint32_t remote_dropped = 0;  // remote frames (filters reject them; counted if seen)
  uint32_t transmitted = 0;
  uint32_t transmit_refused = 0;  // Tx FIFO full or a frame the encoder rejects
  uint32_t error_warning_events = 0;
  uint32_t error_passive_events = 0;
  uint32_t bus_off_events = 0;
};

// Configures FDCAN1 (kernel clock PCLK1), its pins, the filters and interrupts, and joins the
// bus. False if the controller does not acknowledge initialisation mode.
bool fdcan_init(const fdcan::FdcanRegisterPlan& plan);

RxQueue& fdcan_rx_queue();

// Control tick only: queue a frame in the Tx FIFO (3 elements). False if the FIFO is full,
// the controller is bus-off, or the frame is malformed.
bool fdcan_send(const CanFrame& frame);

// Main loop, about every millisecond: bus-off recovery (bus_off_recovery.hpp).
void fdcan_poll_bus(uint32_t now_ms);

const FdcanCounters& fdcan_counters();
const fdcan::BusOffRecovery& fdcan_recovery();
// Transmit and receive error counters (ECR), for diagnostics.
uint32_t fdcan_error_counters();

// The interrupt bodies (the vector table's extern "C" handlers call them).
void on_receive_interrupt();
void on_status_interrupt();

}  // namespace ltp::board::stm32g474::target
