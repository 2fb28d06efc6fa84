#include "fault.hpp"

#include "board_config.hpp"
#include "gpio.hpp"
#include "registers.hpp"

namespace ltp::board::stm32g474::target {

namespace {

__attribute__((section(".noinit"))) FaultRecord g_fault_record;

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

const FaultRecord* previous_fault() {
  return g_fault_record.magic == kFaultRecordMagic && g_fault_record.kind != FaultKind::kNone ? &g_fault_record
                                                                                             : nullptr;
}

void clear_previous_fault() { g_fault_record.kind = FaultKind::kNone; }

}  // namespace ltp::board::stm32g474::target
