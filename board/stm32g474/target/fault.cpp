#include "fault.hpp"

#include "board_config.hpp"
#include "gpio.hpp"
#include "ltp/board/stm32g474/flash_layout.hpp"
#include "registers.hpp"

namespace ltp::board::stm32g474::target {

namespace {

__attribute__((section(".noinit"))) FaultRecord g_fault_record;

volatile uint32_t g_ecc_errors_survived = 0;

constexpr uint32_t kScbCfsr = 0x28;  // SCB + 0x28: CFSR, + 0x2C: HFSR
constexpr uint32_t kScbHfsr = 0x2C;

}  // namespace

void enter_fault(FaultKind kind, uint32_t pc) {
  asm volatile("cpsid i" ::: "memory");
  // Outputs first: whatever else fails, the bridge is off and the fault is visible.
  gpio_write(kBridgeEnable, false);
  gpio_write(kHealthy, false);
  const uint32_t count = g_fault_record.magic == kFaultRecordMagic ? g_fault_record.count + 1 : 1;
  g_fault_record.kind = kind;
  g_fault_record.pc = pc;
  g_fault_record.cfsr = hw::reg(hw::scb::kBase, kScbCfsr);
  g_fault_record.hfsr = hw::reg(hw::scb::kBase, kScbHfsr);
  g_fault_record.count = count;
  g_fault_record.magic = kFaultRecordMagic;
  for (;;) {
    asm volatile("" ::: "memory");  // no watchdog refresh: the IWDG resets the chip
  }
}

void handle_nmi(uint32_t pc) {
  const uint32_t eccr = hw::reg(hw::flash::kBase, hw::flash::kEccr);
  if (flash::ecc_double_error_in_parameter_pages(eccr)) {
    hw::reg(hw::flash::kBase, hw::flash::kEccr) = flash::kEccrDoubleError;  // write 1 to clear
    g_ecc_errors_survived = g_ecc_errors_survived + 1;
    return;
  }
  enter_fault(FaultKind::kNmi, pc);  // clock security (HSE failure), or ECC in the code: stop
}

uint32_t flash_ecc_errors_survived() {
  return g_ecc_errors_survived;
}

const FaultRecord* previous_fault() {
  return g_fault_record.magic == kFaultRecordMagic && g_fault_record.kind != FaultKind::kNone
             ? &g_fault_record
             : nullptr;
}

void clear_previous_fault() {
  g_fault_record.kind = FaultKind::kNone;
}

}  // namespace ltp::board::stm32g474::target
