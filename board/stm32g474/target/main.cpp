// The STM32G474 joint board: start-up and the main loop.
//
// Start-up order, each step safe if it is the last one that runs: outputs to their safe
// levels (bridge disabled, fault output asserted), clocks, the independent watchdog, the
// parameter block from flash (defaults if none is valid), current-sense offset with the
// bridge off, encoder, FDCAN with this joint's filters, the joint node, the control tick.
// Only then does the fault output go to "healthy".
//
// The main loop sleeps between interrupts and does the slow things no interrupt may wait for:
// watchdog refresh (only when the tick has advanced), bus-off recovery, and saving a joint
// parameter block the host wrote (flash bank 2, while the code runs from bank 1).
#include <cstdint>

#include "board_config.hpp"
#include "clock.hpp"
#include "fault.hpp"
#include "fdcan.hpp"
#include "gpio.hpp"
#include "joint_board.hpp"
#include "ltp/board/stm32g474/parameter_store.hpp"
#include "peripherals.hpp"
#include "registers.hpp"

namespace lb = ltp::board::stm32g474;
namespace t = ltp::board::stm32g474::target;
namespace hw = ltp::board::stm32g474::hw;

namespace {

// Layout version of StoredParameters: the board block's version in the high byte. A record of
// another version or size is not loaded (parameter_store.hpp), the board starts on defaults.
constexpr uint16_t kStoredParametersVersion =
    static_cast<uint16_t>((lb::kBoardParametersVersion << 8) | 1u);

constexpr uint32_t kOffsetSamples = 256;
constexpr uint16_t kOffsetMaxDeviationCounts = 200;  // ~5 % of full scale from mid-rail

t::StoredParameters g_stored;
volatile uint32_t g_reset_flags = 0;
t::BoardFlash g_flash;

void save_joint_block(const t::JointBlockSnapshot& snapshot) {
  lb::ParameterStore<t::BoardFlash> store(g_flash, t::parameter_page_a(), t::parameter_page_b(),
                                          kStoredParametersVersion);
  g_stored.joint_block_bytes = snapshot.bytes;
  for (uint32_t i = 0; i < snapshot.bytes && i < sizeof g_stored.joint_block; ++i) {
    g_stored.joint_block[i] = snapshot.block[i];
  }
  t::watchdog_refresh();  // the save blocks this loop for up to ~45 ms
  // A failed save leaves the previous record intact (parameter_store.hpp); the block stays
  // active in RAM and is saved again with the next write.
  store.save(reinterpret_cast<const uint8_t*>(&g_stored), static_cast<uint16_t>(sizeof g_stored));
}

}  // namespace

int main() {
  hw::reg(hw::rcc::kBase, hw::rcc::kAhb2enr) |=
      hw::rcc::kAhb2GpioA | hw::rcc::kAhb2GpioB | hw::rcc::kAhb2GpioC;
  hw::read_back(hw::rcc::kBase, hw::rcc::kAhb2enr);
  t::gpio_output(t::kBridgeEnable, false);
  t::gpio_output(t::kHealthy, false);

  // MemManage, BusFault and UsageFault get their own handlers (else they escalate to
  // HardFault), and an integer division by zero traps instead of yielding 0.
  hw::reg(hw::scb::kBase, hw::scb::kShcsr) |=
      hw::scb::kShcsrUsgFaultEna | hw::scb::kShcsrBusFaultEna | hw::scb::kShcsrMemFaultEna;
  hw::reg(hw::scb::kBase, hw::scb::kCcr) |= hw::scb::kCcrDiv0Trap;
  // Why the last reset happened (RCC_CSR flags 31:24, e.g. IWDGRSTF bit 29), kept for a
  // debugger, then cleared so the next reset reports only itself.
  g_reset_flags = hw::reg(hw::rcc::kBase, hw::rcc::kCsr) >> 24;
  hw::reg(hw::rcc::kBase, hw::rcc::kCsr) |= hw::rcc::kCsrRmvf;

  t::clock_init();

  lb::IwdgConfig watchdog;
  if (!lb::iwdg_for_timeout(t::kWatchdogMinTimeoutUs, watchdog))
    t::enter_fault(t::FaultKind::kConfiguration, 0);
  t::watchdog_start(watchdog);

  // Parameters: the stored record if valid and consistent with this board's clocks.
  g_stored.board = lb::default_board_parameters();
  g_stored.board.node_id = t::kDefaultNodeId;
  g_stored.joint_block_bytes = 0;
  {
    lb::ParameterStore<t::BoardFlash> store(g_flash, t::parameter_page_a(), t::parameter_page_b(),
                                            kStoredParametersVersion);
    t::StoredParameters loaded{};
    if (store.load(reinterpret_cast<uint8_t*>(&loaded), static_cast<uint16_t>(sizeof loaded)) ==
            lb::LoadStatus::kLoaded &&
        lb::validate(loaded.board, t::kFdcanClockHz, t::kTim6ClockHz) ==
            lb::ParameterError::kNone &&
        loaded.joint_block_bytes <= sizeof loaded.joint_block) {
      g_stored = loaded;
    }
  }
  const lb::BoardParameters& board = g_stored.board;

  // Current-sense offset, bridge off (it has never been enabled).
  t::adc_init();
  lb::CurrentOffsetCalibration calibration;
  for (uint32_t i = 0; i < kOffsetSamples; ++i) {
    uint16_t raw = 0;
    if (t::adc_read(raw)) calibration.add_sample(raw);
  }
  const bool current_sense_ok = calibration.plausible(kOffsetMaxDeviationCounts);

  t::encoder_init();
  t::encoder_read();  // primes the one-frame-late answers
  const t::EncoderSample probe = t::encoder_read();
  const bool encoder_ok = probe.angle_valid && probe.diagnostics_valid &&
                          lb::as5047p::diagnostics_healthy(probe.diaagc);

  lb::fdcan::FdcanSettings can;
  can.kernel_clock_hz = t::kFdcanClockHz;
  can.nominal_bit_rate_bps = board.nominal_bit_rate_bps;
  can.data_bit_rate_bps = board.data_bit_rate_bps;
  can.joint = board.node_id;
  lb::fdcan::FdcanRegisterPlan plan;
  if (lb::fdcan::plan_fdcan(can, plan) != lb::fdcan::ConfigStatus::kOk || !t::fdcan_init(plan)) {
    t::enter_fault(t::FaultKind::kConfiguration, 0);
  }

  t::joint_board_init(board, g_stored.joint_block, g_stored.joint_block_bytes,
                      calibration.offset_counts(), current_sense_ok && encoder_ok);

  lb::TimerDivider divider;
  if (!lb::timer_divider_for_rate(t::kTim6ClockHz, board.tick_rate_hz, divider)) {
    t::enter_fault(t::FaultKind::kConfiguration, 0);
  }
  t::tick_timer_start(divider);

  // From here the tick drives the fault output ("healthy" only with working sensors and no
  // latched stop fault: joint_board.cpp).

  uint32_t last_refresh_tick = t::tick_count();
  uint32_t last_time_tick = last_refresh_tick;
  uint32_t now_ms = 0;
  uint32_t ms_remainder = 0;  // in units of 1/tick_rate ms
  for (;;) {
    const uint32_t tick = t::tick_count();
    // Milliseconds from the tick, exact over any number of ticks (no 64-bit product).
    ms_remainder += (tick - last_time_tick) * 1000u;
    last_time_tick = tick;
    now_ms += ms_remainder / board.tick_rate_hz;
    ms_remainder %= board.tick_rate_hz;

    if (tick != last_refresh_tick) {
      t::watchdog_refresh();
      last_refresh_tick = tick;
    }
    t::fdcan_poll_bus(now_ms);

    t::JointBlockSnapshot snapshot;
    if (t::joint_block_snapshots().pop(snapshot)) save_joint_block(snapshot);

    asm volatile("wfi");  // until the next interrupt (at least the tick)
  }
}
