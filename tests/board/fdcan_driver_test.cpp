// The FDCAN1 driver (board/stm32g474/target/fdcan.cpp) run on the host against a model of
// the peripheral's registers: the same driver code, built with LTP_STM32_FAKE_REGISTERS so
// every register access reaches FakeFdcan below. The model implements what the driver relies
// on (RM0440 FDCAN): write-1-to-clear interrupt flags, Rx FIFO fill level and get index that
// advance when the driver acknowledges an element, the Tx FIFO put index and full flag, the
// message RAM, and INIT acknowledgement. It is a model, not the silicon: it shows the driver
// does what it was written to do with registers that behave as documented.
#include <gtest/gtest.h>

#include <cstdint>
#include <unordered_map>

#include "fdcan.hpp"
#include "ltp/board/stm32g474/fdcan_config.hpp"
#include "ltp/board/stm32g474/fdcan_message_ram.hpp"
#include "ltp/protocol/messages.hpp"
#include "registers.hpp"

namespace bs = ltp::board::stm32g474;
namespace fd = ltp::board::stm32g474::fdcan;
namespace hw = ltp::board::stm32g474::hw;
namespace target = ltp::board::stm32g474::target;
namespace proto = ltp::protocol;
namespace f = hw::fdcan1;

namespace {

struct FakeFdcan {
  std::unordered_map<uintptr_t, uint32_t> regs;
  uint32_t rx_fill[2] = {0, 0};
  uint32_t rx_get[2] = {0, 0};
  uint32_t acknowledged[2] = {~0u, ~0u};  // last index written to RXFxA
  uint32_t tx_put = 0;
  uint32_t tx_pending = 0;
  bool init_stuck_low = false;  // a controller that never acknowledges INIT
  bool rx_fill_stuck = false;   // a FIFO whose fill level never drops

  void reset() { *this = FakeFdcan{}; }
  static uintptr_t at(uint32_t offset) { return f::kBase + offset; }

  uint32_t read(uintptr_t a) {
    if (a == at(f::kRxf0s)) return rx_fill[0] | (rx_get[0] << 8);
    if (a == at(f::kRxf1s)) return rx_fill[1] | (rx_get[1] << 8);
    if (a == at(f::kTxfqs))
      return (tx_put << 16) | (tx_pending == 3 ? f::kTxfqsFull : 0u) | (3u - tx_pending);
    if (a == at(f::kCccr) && init_stuck_low) return regs[a] & ~f::kCccrInit;
    return regs[a];
  }

  void write(uintptr_t a, uint32_t v) {
    if (a == at(f::kIr)) {
      regs[a] &= ~v;  // write 1 to clear
    } else if (a == at(f::kRxf0a) || a == at(f::kRxf1a)) {
      const int fifo = a == at(f::kRxf0a) ? 0 : 1;
      acknowledged[fifo] = v;
      if (!rx_fill_stuck && rx_fill[fifo] > 0) {
        --rx_fill[fifo];
        rx_get[fifo] = (v + 1) % 3;
      }
    } else if (a >= hw::nvic::kIser && a < hw::nvic::kIser + 16) {
      regs[a] |= v;  // NVIC set-enable: writing 1 sets, 0 leaves (reads show what is enabled)
    } else if (a == at(f::kTxbar)) {
      regs[a] = v;
      tx_put = (tx_put + 1) % 3;
      ++tx_pending;
    } else {
      regs[a] = v;
    }
  }

  uint32_t ram(uint32_t offset) { return regs[f::kMessageRam + offset]; }
  void put_rx(int fifo, uint32_t index, const fd::BufferElement& e) {
    const uint32_t base =
        fd::element_offset(fifo == 0 ? fd::kRxFifo0Offset : fd::kRxFifo1Offset, index);
    for (uint32_t i = 0; i < fd::kBufferElementWords; ++i)
      regs[f::kMessageRam + base + 4 * i] = e[i];
  }
};

FakeFdcan g_fake;

fd::BufferElement element_of(const proto::CanFrame& frame) {
  fd::BufferElement e{};
  EXPECT_EQ(fd::encode_tx_element(frame, 0, e), fd::EncodeStatus::kOk);
  return e;
}

void drain_queue() {
  bs::CanFrame frame;
  while (target::fdcan_rx_queue().pop(frame)) {
  }
}

fd::FdcanRegisterPlan joint_plan(uint8_t joint) {
  fd::FdcanSettings s;
  s.kernel_clock_hz = 170'000'000;
  s.nominal_bit_rate_bps = 1'000'000;
  s.data_bit_rate_bps = 5'000'000;
  s.joint = joint;
  fd::FdcanRegisterPlan plan;
  EXPECT_EQ(fd::plan_fdcan(s, plan), fd::ConfigStatus::kOk);
  return plan;
}

}  // namespace

namespace ltp::board::stm32g474::hw {
uint32_t fake_register_read(uintptr_t address) {
  return g_fake.read(address);
}
void fake_register_write(uintptr_t address, uint32_t value) {
  g_fake.write(address, value);
}
}  // namespace ltp::board::stm32g474::hw

TEST(FdcanDriver, InitWritesThePlanTheFiltersAndJoinsTheBus) {
  g_fake.reset();
  for (uint32_t offset = 0; offset < fd::kInstanceBytes; offset += 4)
    g_fake.regs[f::kMessageRam + offset] = 0xFFFFFFFFu;
  g_fake.regs[FakeFdcan::at(f::kCccr)] = f::kCccrInit;  // the reset value: in initialisation
  const fd::FdcanRegisterPlan plan = joint_plan(3);
  ASSERT_TRUE(target::fdcan_init(plan));

  EXPECT_EQ(g_fake.regs[FakeFdcan::at(f::kNbtp)], plan.nbtp);
  EXPECT_EQ(g_fake.regs[FakeFdcan::at(f::kDbtp)], plan.dbtp);
  EXPECT_EQ(g_fake.regs[FakeFdcan::at(f::kTdcr)], plan.tdcr);
  EXPECT_EQ(g_fake.regs[FakeFdcan::at(f::kRxgfc)], plan.rxgfc);
  EXPECT_EQ(g_fake.regs[FakeFdcan::at(f::kTxbc)], plan.txbc);
  EXPECT_EQ(g_fake.regs[FakeFdcan::at(f::kIe)], plan.ie);
  EXPECT_EQ(g_fake.regs[FakeFdcan::at(f::kIls)], plan.ils);
  EXPECT_EQ(g_fake.regs[FakeFdcan::at(f::kIle)], plan.ile);
  const uint32_t cccr = g_fake.regs[FakeFdcan::at(f::kCccr)];
  EXPECT_EQ(cccr & fd::kCccrPlanMask, plan.cccr);
  EXPECT_EQ(cccr & f::kCccrInit, 0u);  // left initialisation: on the bus
  // Message RAM: the five filters, every other word cleared.
  for (uint32_t offset = 0; offset < fd::kInstanceBytes; offset += 4) {
    const uint32_t index = offset / 4;
    const uint32_t want = index < plan.standard_filters.size() ? plan.standard_filters[index] : 0u;
    ASSERT_EQ(g_fake.ram(offset), want) << "message RAM offset 0x" << std::hex << offset;
  }
  // Kernel clock PCLK1 (FDCANSEL = 10), bus clock on, PA11/PA12 in AF9.
  EXPECT_EQ((g_fake.regs[hw::rcc::kBase + hw::rcc::kCcipr] >> 24) & 0x3u, 0x2u);
  EXPECT_NE(g_fake.regs[hw::rcc::kBase + hw::rcc::kApb1enr1] & hw::rcc::kApb1Fdcan, 0u);
  EXPECT_EQ((g_fake.regs[hw::gpio::kPortA + hw::gpio::kModer] >> 22) & 0xFu,
            0xAu);  // pins 11, 12: AF
  EXPECT_EQ((g_fake.regs[hw::gpio::kPortA + hw::gpio::kAfrh] >> 12) & 0xFFu, 0x99u);
  // Both interrupt lines enabled in the NVIC, the receive line at the higher priority.
  const uint32_t iser0 = g_fake.regs[hw::nvic::kIser];
  EXPECT_NE(iser0 & (1u << hw::irq::kFdcan1It0), 0u);
  EXPECT_NE(iser0 & (1u << hw::irq::kFdcan1It1), 0u);
  const uint32_t ipr5 = g_fake.regs[hw::nvic::kIpr + 20];  // IRQs 20..23
  EXPECT_LT((ipr5 >> 8) & 0xFFu, (ipr5 >> 16) & 0xFFu);
}

TEST(FdcanDriver, InitReportsAControllerThatNeverEntersInitialisation) {
  g_fake.reset();
  g_fake.init_stuck_low = true;
  EXPECT_FALSE(target::fdcan_init(joint_plan(1)));
  EXPECT_EQ(g_fake.regs.count(FakeFdcan::at(f::kNbtp)), 0u);  // nothing configured
}

TEST(FdcanDriver, ReceiveDrainsTheControlFifoFirstAndAcknowledgesEachElement) {
  g_fake.reset();
  drain_queue();
  const uint32_t received_before = target::fdcan_counters().received;
  proto::ModeCommand mode;
  mode.joint = 1;
  g_fake.put_rx(1, 2, element_of(proto::encode(proto::Profile::fd, mode)));
  g_fake.rx_get[1] = 2;
  g_fake.rx_fill[1] = 1;
  g_fake.put_rx(0, 1, element_of(proto::encode(proto::Profile::fd, proto::Sync{7})));
  g_fake.put_rx(0, 2, element_of(proto::encode(proto::Profile::fd, proto::Sync{8})));
  g_fake.rx_get[0] = 1;
  g_fake.rx_fill[0] = 2;
  g_fake.regs[FakeFdcan::at(f::kIr)] = f::kIrRf0n | f::kIrRf1n;

  target::on_receive_interrupt();

  EXPECT_EQ(g_fake.regs[FakeFdcan::at(f::kIr)], 0u);  // flags cleared
  EXPECT_EQ(g_fake.acknowledged[1], 2u);
  EXPECT_EQ(g_fake.acknowledged[0], 2u);
  EXPECT_EQ(g_fake.rx_fill[0] + g_fake.rx_fill[1], 0u);
  EXPECT_EQ(target::fdcan_counters().received - received_before, 3u);
  bs::CanFrame frame;
  ASSERT_TRUE(target::fdcan_rx_queue().pop(frame));
  EXPECT_EQ(frame.id, proto::kIdModeCommand);  // the control FIFO first
  ASSERT_TRUE(target::fdcan_rx_queue().pop(frame));
  EXPECT_EQ(frame.id, proto::kIdSync);
  EXPECT_EQ(frame.data[0], 7);
  EXPECT_TRUE(frame.fd);
  ASSERT_TRUE(target::fdcan_rx_queue().pop(frame));
  EXPECT_EQ(frame.data[0], 8);
  EXPECT_FALSE(target::fdcan_rx_queue().pop(frame));
}

TEST(FdcanDriver, ReceiveCountsLostAndRemoteFramesAndIsBoundedPerInterrupt) {
  g_fake.reset();
  drain_queue();
  const target::FdcanCounters before = target::fdcan_counters();
  // A remote frame (RTR) is dropped and counted, never queued.
  proto::CanFrame remote;
  remote.id = proto::kIdSync;
  fd::BufferElement e = element_of(remote);
  e[0] |= fd::kWord0Rtr;
  g_fake.put_rx(0, 0, e);
  g_fake.rx_fill[0] = 1;
  g_fake.regs[FakeFdcan::at(f::kIr)] = f::kIrRf0n | f::kIrRf0l;
  target::on_receive_interrupt();
  EXPECT_EQ(target::fdcan_counters().remote_dropped - before.remote_dropped, 1u);
  EXPECT_EQ(target::fdcan_counters().fifo_lost - before.fifo_lost, 1u);
  EXPECT_EQ(target::fdcan_rx_queue().size(), 0u);

  // A FIFO whose fill level never drops (a broken controller): the interrupt still ends,
  // after at most the FIFO's three elements.
  g_fake.rx_fill_stuck = true;
  g_fake.put_rx(0, 0, element_of(proto::encode(proto::Profile::fd, proto::Sync{1})));
  g_fake.rx_get[0] = 0;
  g_fake.rx_fill[0] = 1;
  target::on_receive_interrupt();
  EXPECT_EQ(target::fdcan_rx_queue().size(), 3u);
  drain_queue();
}

TEST(FdcanDriver, SendWritesTheElementAtThePutIndexAndRequestsIt) {
  g_fake.reset();
  g_fake.tx_put = 1;
  proto::CanFrame frame;
  frame.id = proto::kIdStateBase + 3;
  frame.fd = true;
  frame.bit_rate_switch = true;
  frame.length = 12;
  for (uint8_t i = 0; i < 12; ++i) frame.data[i] = static_cast<uint8_t>(0x30 + i);
  ASSERT_TRUE(target::fdcan_send(frame));
  EXPECT_EQ(g_fake.regs[FakeFdcan::at(f::kTxbar)], 1u << 1);
  const uint32_t base = fd::element_offset(fd::kTxBufferOffset, 1);
  fd::BufferElement want{};
  const uint8_t marker = static_cast<uint8_t>(g_fake.ram(base + 4) >> 24);
  ASSERT_EQ(fd::encode_tx_element(frame, marker, want), fd::EncodeStatus::kOk);
  for (uint32_t i = 0; i < fd::element_words_for_dlc(9, true); ++i)
    EXPECT_EQ(g_fake.ram(base + 4 * i), want[i]) << i;
}

TEST(FdcanDriver, SendRefusesAFullFifoABusOffControllerAndABadFrame) {
  g_fake.reset();
  const uint32_t refused_before = target::fdcan_counters().transmit_refused;
  proto::CanFrame frame;
  frame.id = 0x201;
  frame.length = 8;
  g_fake.tx_pending = 3;  // full
  EXPECT_FALSE(target::fdcan_send(frame));
  g_fake.tx_pending = 0;
  g_fake.regs[FakeFdcan::at(f::kPsr)] = f::kPsrBo;
  EXPECT_FALSE(target::fdcan_send(frame));
  g_fake.regs[FakeFdcan::at(f::kPsr)] = 0;
  proto::CanFrame bad = frame;
  bad.length = 9;  // classic frames carry at most 8
  EXPECT_FALSE(target::fdcan_send(bad));
  EXPECT_EQ(target::fdcan_counters().transmit_refused - refused_before, 3u);
  EXPECT_EQ(g_fake.regs.count(FakeFdcan::at(f::kTxbar)), 0u);  // nothing requested
  EXPECT_TRUE(target::fdcan_send(frame));
}

TEST(FdcanDriver, BusOffIsCountedAndRecoveredAfterTheHoldOff) {
  g_fake.reset();
  const target::FdcanCounters before = target::fdcan_counters();
  // The controller goes bus-off: PSR.BO and CCCR.INIT set by the hardware, IR.BO raised.
  g_fake.regs[FakeFdcan::at(f::kPsr)] = f::kPsrBo | f::kPsrEp | f::kPsrEw;
  g_fake.regs[FakeFdcan::at(f::kCccr)] = f::kCccrInit | fd::kCccrFdoe;
  g_fake.regs[FakeFdcan::at(f::kIr)] = f::kIrBo | f::kIrEp | f::kIrEw;
  target::on_status_interrupt();
  EXPECT_EQ(target::fdcan_counters().bus_off_events - before.bus_off_events, 1u);
  EXPECT_EQ(target::fdcan_counters().error_passive_events - before.error_passive_events, 1u);
  EXPECT_EQ(g_fake.regs[FakeFdcan::at(f::kIr)], 0u);

  const uint32_t t0 = 50'000;
  target::fdcan_poll_bus(t0);
  target::fdcan_poll_bus(t0 + 9);
  EXPECT_NE(g_fake.regs[FakeFdcan::at(f::kCccr)] & f::kCccrInit, 0u);  // still waiting
  target::fdcan_poll_bus(t0 + 10);
  EXPECT_EQ(g_fake.regs[FakeFdcan::at(f::kCccr)] & f::kCccrInit, 0u);   // restarted
  EXPECT_NE(g_fake.regs[FakeFdcan::at(f::kCccr)] & fd::kCccrFdoe, 0u);  // nothing else touched
  g_fake.regs[FakeFdcan::at(f::kPsr)] = 0;  // 129 x 11 recessive bits later: back on the bus
  target::fdcan_poll_bus(t0 + 30);
  EXPECT_EQ(target::fdcan_recovery().state(), fd::BusState::kActive);
}
