#include "fdcan.hpp"

#include "board_config.hpp"
#include "gpio.hpp"
#include "ltp/board/stm32g474/fdcan_message_ram.hpp"
#include "nvic.hpp"
#include "registers.hpp"

namespace ltp::board::stm32g474::target {

namespace {

namespace f = hw::fdcan1;

RxQueue g_rx_queue;
FdcanCounters g_counters;
fdcan::BusOffRecovery g_recovery;
uint8_t g_message_marker = 0;

decltype(auto) ram_word(uint32_t byte_offset) {
  return hw::reg(f::kMessageRam, byte_offset);
}

// Reads the header words and only the data words the DLC says are there (message RAM
// accesses are 32-bit; a classic frame costs 4 reads instead of 18).
fdcan::RxElement read_rx_element(uint32_t offset) {
  fdcan::BufferElement words{};
  words[0] = ram_word(offset);
  words[1] = ram_word(offset + 4);
  const bool fd = (words[1] & fdcan::kWord1Fdf) != 0;
  const uint32_t used = fdcan::element_words_for_dlc(
      static_cast<uint8_t>((words[1] >> fdcan::kWord1DlcShift) & 0xFu), fd);
  for (uint32_t i = 2; i < used; ++i) words[i] = ram_word(offset + 4 * i);
  return fdcan::decode_rx_element(words);
}

// Drains one Rx FIFO into the queue: at most its three elements per call (a bounded time in
// the interrupt; anything arriving meanwhile raises the interrupt again).
void drain_fifo(uint32_t status_offset, uint32_t ack_offset, uint32_t fifo_offset) {
  for (uint32_t n = 0; n < fdcan::kRxFifoElements; ++n) {
    const uint32_t status = hw::reg(f::kBase, status_offset);
    if ((status & f::kRxf0sFillMask) == 0) return;
    const uint32_t get = (status >> f::kRxf0sGetShift) & 0x3u;
    const fdcan::RxElement element = read_rx_element(fdcan::element_offset(fifo_offset, get));
    hw::reg(f::kBase, ack_offset) = get;  // the element is copied: free it for the hardware
    if (element.remote) {
      ++g_counters.remote_dropped;
      continue;
    }
    ++g_counters.received;
    g_rx_queue.push(element.frame);  // a full queue counts the drop itself
  }
}

}  // namespace

void on_receive_interrupt() {
  auto&& ir = hw::reg(f::kBase, f::kIr);
  const uint32_t flags = ir & (f::kIrRf0n | f::kIrRf0l | f::kIrRf1n | f::kIrRf1l);
  ir = flags;  // write 1 to clear, before draining: a frame arriving meanwhile raises it again
  if ((flags & (f::kIrRf0l | f::kIrRf1l)) != 0) ++g_counters.fifo_lost;
  drain_fifo(f::kRxf1s, f::kRxf1a, fdcan::kRxFifo1Offset);
  drain_fifo(f::kRxf0s, f::kRxf0a, fdcan::kRxFifo0Offset);
}

void on_status_interrupt() {
  auto&& ir = hw::reg(f::kBase, f::kIr);
  const uint32_t flags = ir & (f::kIrEp | f::kIrEw | f::kIrBo);
  ir = flags;
  const uint32_t psr = hw::reg(f::kBase, f::kPsr);
  if ((flags & f::kIrEw) != 0 && (psr & f::kPsrEw) != 0) ++g_counters.error_warning_events;
  if ((flags & f::kIrEp) != 0 && (psr & f::kPsrEp) != 0) ++g_counters.error_passive_events;
  if ((flags & f::kIrBo) != 0 && (psr & f::kPsrBo) != 0) ++g_counters.bus_off_events;
}

bool fdcan_init(const fdcan::FdcanRegisterPlan& plan) {
  auto&& ccipr = hw::reg(hw::rcc::kBase, hw::rcc::kCcipr);
  ccipr = (ccipr & ~(0x3u << hw::rcc::kCciprFdcanSelShift)) |
          (hw::rcc::kFdcanSelPclk1 << hw::rcc::kCciprFdcanSelShift);
  hw::reg(hw::rcc::kBase, hw::rcc::kApb1enr1) |= hw::rcc::kApb1Fdcan;
  hw::reg(hw::rcc::kBase, hw::rcc::kAhb2enr) |= hw::rcc::kAhb2GpioA | hw::rcc::kAhb2GpioB;
  hw::read_back(hw::rcc::kBase, hw::rcc::kApb1enr1);
  gpio_alternate(kCanRx, true);
  gpio_alternate(kCanTx, true);
  gpio_output(kCanStandby, false);  // transceiver in normal mode

  auto&& cccr = hw::reg(f::kBase, f::kCccr);
  cccr |= f::kCccrInit;
  bool acknowledged = false;
  for (uint32_t i = 0; i < 100'000 && !acknowledged; ++i) acknowledged = (cccr & f::kCccrInit) != 0;
  if (!acknowledged) return false;
  cccr |= f::kCccrCce;  // configuration registers writable while INIT and CCE are set

  hw::reg(f::kBase, f::kNbtp) = plan.nbtp;
  hw::reg(f::kBase, f::kDbtp) = plan.dbtp;
  hw::reg(f::kBase, f::kTdcr) = plan.tdcr;
  cccr = (cccr & ~fdcan::kCccrPlanMask) | (plan.cccr & fdcan::kCccrPlanMask);
  hw::reg(f::kBase, f::kRxgfc) = plan.rxgfc;
  hw::reg(f::kBase, f::kTxbc) = plan.txbc;

  // Message RAM: clear it all (filters not in use must read as disabled), then the filters.
  for (uint32_t offset = 0; offset < fdcan::kInstanceBytes; offset += 4) ram_word(offset) = 0;
  for (uint32_t i = 0; i < plan.standard_filters.size(); ++i) {
    ram_word(fdcan::kStandardFilterOffset + 4 * i) = plan.standard_filters[i];
  }

  hw::reg(f::kBase, f::kIr) = 0xFFFFFFFFu;  // stale flags from before the reset
  hw::reg(f::kBase, f::kIe) = plan.ie;
  hw::reg(f::kBase, f::kIls) = plan.ils;
  hw::reg(f::kBase, f::kIle) = plan.ile;
  nvic_enable(hw::irq::kFdcan1It0, kPriorityFdcanRx);
  nvic_enable(hw::irq::kFdcan1It1, kPriorityFdcanStatus);

  cccr &= ~f::kCccrInit;  // join the bus after 11 recessive bits (CCE clears with INIT)
  return true;
}

RxQueue& fdcan_rx_queue() {
  return g_rx_queue;
}

bool fdcan_send(const CanFrame& frame) {
  const uint32_t fifo_status = hw::reg(f::kBase, f::kTxfqs);
  if ((fifo_status & f::kTxfqsFull) != 0 || (hw::reg(f::kBase, f::kPsr) & f::kPsrBo) != 0) {
    ++g_counters.transmit_refused;
    return false;
  }
  fdcan::BufferElement element{};
  if (fdcan::encode_tx_element(frame, g_message_marker++, element) != fdcan::EncodeStatus::kOk) {
    ++g_counters.transmit_refused;
    return false;
  }
  const uint32_t put = (fifo_status >> f::kTxfqsPutShift) & 0x3u;
  const uint32_t base = fdcan::element_offset(fdcan::kTxBufferOffset, put);
  const uint32_t words = fdcan::element_words_for_dlc(dlc_for_length(frame.length), frame.fd);
  for (uint32_t i = 0; i < words; ++i) ram_word(base + 4 * i) = element[i];
  hw::reg(f::kBase, f::kTxbar) = 1u << put;
  ++g_counters.transmitted;
  return true;
}

void fdcan_poll_bus(uint32_t now_ms) {
  const bool bus_off = (hw::reg(f::kBase, f::kPsr) & f::kPsrBo) != 0;
  if (g_recovery.poll(bus_off, now_ms) == fdcan::BusAction::kLeaveInit) {
    hw::reg(f::kBase, f::kCccr) &= ~f::kCccrInit;
  }
}

const FdcanCounters& fdcan_counters() {
  return g_counters;
}
const fdcan::BusOffRecovery& fdcan_recovery() {
  return g_recovery;
}
uint32_t fdcan_error_counters() {
  return hw::reg(f::kBase, f::kEcr);
}

}  // namespace ltp::board::stm32g474::target

// Line 0: the receive FIFOs, the control FIFO (1: emergency stop, mode, parameters) first.
extern "C" void fdcan1_it0_handler() {
  ltp::board::stm32g474::target::on_receive_interrupt();
}

// Line 1: bus state changes, counted; recovery runs in the main loop (fdcan_poll_bus).
extern "C" void fdcan1_it1_handler() {
  ltp::board::stm32g474::target::on_status_interrupt();
}
