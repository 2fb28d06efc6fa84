// Reset and exception entry of the STM32G474 joint board.
//
// The vector table holds the initial stack pointer, the 15 Cortex-M4 system exceptions and
// the STM32G474's 102 peripheral interrupts (RM0440 NVIC vector table). Only the interrupts
// the board uses have handlers (FDCAN1 lines 0 and 1, TIM6); every other entry goes to
// unexpected_interrupt, which treats it as a fault: an interrupt nobody enabled means the
// image and the hardware disagree.
//
// Reset: enable the FPU (before any floating-point instruction: the compiler may use FPU
// registers for copies), copy .data from flash, zero .bss, run static constructors, call
// main(). A fault records what happened in .noinit RAM (it survives the watchdog reset that
// follows), drives the fault output to its fault level and waits for the independent
// watchdog to reset the chip. The power stage is never enabled by this image (see
// torque_command.hpp), and the fault pin tells the gate driver and the rest of the system.
#include <cstdint>

#include "fault.hpp"
#include "registers.hpp"

extern "C" {
extern uint32_t _stack_top;
extern uint32_t _data_start, _data_end, _data_load, _bss_start, _bss_end;
extern void (*_init_array_start[])();
extern void (*_init_array_end[])();
int main();
void reset_handler();
void fdcan1_it0_handler();  // fdcan.cpp
void fdcan1_it1_handler();  // fdcan.cpp
void tim6_dac_handler();    // control_tick.cpp
}

namespace hw = ltp::board::stm32g474::hw;
namespace target = ltp::board::stm32g474::target;

namespace {

// Hardware stacks r0-r3, r12, lr, pc, xPSR on exception entry: the faulting pc is word 6.
[[noreturn]] void fault_from_frame(target::FaultKind kind, const uint32_t* frame) {
  target::enter_fault(kind, frame != nullptr ? frame[6] : 0);
}

}  // namespace

// Fault entries: find which stack the exception frame is on (EXC_RETURN bit 2) and pass it on.
#define LTP_FAULT_ENTRY(name, kind)                                                      \
  extern "C" [[noreturn]] void name##_c(const uint32_t* frame) {                         \
    fault_from_frame(kind, frame);                                                       \
  }                                                                                      \
  extern "C" __attribute__((naked)) void name() {                                        \
    asm volatile("tst lr, #4\n ite eq\n mrseq r0, msp\n mrsne r0, psp\n b " #name "_c"); \
  }

// The NMI may return (a survivable flash ECC error in the parameter pages: fault.hpp).
extern "C" void nmi_handler_c(const uint32_t* frame) {
  target::handle_nmi(frame != nullptr ? frame[6] : 0);
}
extern "C" __attribute__((naked)) void nmi_handler() {
  asm volatile("tst lr, #4\n ite eq\n mrseq r0, msp\n mrsne r0, psp\n b nmi_handler_c");
}
LTP_FAULT_ENTRY(hard_fault_handler, target::FaultKind::kHardFault)
LTP_FAULT_ENTRY(mem_manage_handler, target::FaultKind::kMemManage)
LTP_FAULT_ENTRY(bus_fault_handler, target::FaultKind::kBusFault)
LTP_FAULT_ENTRY(usage_fault_handler, target::FaultKind::kUsageFault)
LTP_FAULT_ENTRY(unexpected_interrupt, target::FaultKind::kUnexpectedInterrupt)

extern "C" void reset_handler() {
  hw::reg(hw::scb::kBase, hw::scb::kCpacr) |= 0xFu << 20;  // CP10, CP11 full access: the FPU
  asm volatile("dsb\n isb" ::: "memory");

  uint32_t* src = &_data_load;
  for (uint32_t* dst = &_data_start; dst < &_data_end;) *dst++ = *src++;
  for (uint32_t* dst = &_bss_start; dst < &_bss_end;) *dst++ = 0;
  for (auto* ctor = _init_array_start; ctor < _init_array_end; ++ctor) (*ctor)();

  main();
  // main() never returns; if it did, the board would stop feeding the watchdog: a fault.
  target::enter_fault(target::FaultKind::kMainReturned, 0);
}

using Handler = void (*)();

namespace {

constexpr uint32_t kSystemEntries = 16;
constexpr uint32_t kVectorEntries = kSystemEntries + hw::irq::kCount;

struct VectorTable {
  Handler entries[kVectorEntries];
};

constexpr VectorTable make_vector_table() {
  VectorTable t{};
  t.entries[1] = reset_handler;
  t.entries[2] = nmi_handler;
  t.entries[3] = hard_fault_handler;
  t.entries[4] = mem_manage_handler;
  t.entries[5] = bus_fault_handler;
  t.entries[6] = usage_fault_handler;
  // 7..10 reserved
  t.entries[11] = unexpected_interrupt;  // SVCall: no OS, never used
  t.entries[12] = unexpected_interrupt;  // DebugMonitor
  t.entries[14] = unexpected_interrupt;  // PendSV
  t.entries[15] = unexpected_interrupt;  // SysTick: not used (time comes from the tick)
  for (uint32_t irq = 0; irq < hw::irq::kCount; ++irq)
    t.entries[kSystemEntries + irq] = unexpected_interrupt;
  t.entries[kSystemEntries + hw::irq::kFdcan1It0] = fdcan1_it0_handler;
  t.entries[kSystemEntries + hw::irq::kFdcan1It1] = fdcan1_it1_handler;
  t.entries[kSystemEntries + hw::irq::kTim6Dac] = tim6_dac_handler;
  return t;
}

}  // namespace

// Entry 0 is the initial stack pointer, an address only the linker knows; constinit makes
// the whole table a constant in flash (never a run-time initialised copy in RAM).
struct InitialVectors {
  const void* stack_top;
  Handler entries[kVectorEntries - 1];
};

namespace {
constexpr InitialVectors make_initial_vectors(const void* stack_top) {
  InitialVectors v{};
  v.stack_top = stack_top;
  const VectorTable t = make_vector_table();
  for (uint32_t i = 1; i < kVectorEntries; ++i) v.entries[i - 1] = t.entries[i];
  return v;
}
}  // namespace

extern "C"
    __attribute__((section(".vectors"), used)) constinit const InitialVectors ltp_vector_table =
        make_initial_vectors(&_stack_top);
