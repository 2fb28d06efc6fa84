// Reset and fault handling for the Cortex-M4 test target (QEMU mps2-an386).
//
// The reset handler enables the FPU before any floating-point instruction can run, copies
// .data from its load address, zeroes .bss, runs static constructors and calls main(); main's
// return value leaves QEMU as its exit status (semihosting). A fault prints its name and ends
// the program with status 3, so a crash is a failed test, never a hang.
#include <cstdint>

#include "ltp/board/console.hpp"

extern "C" {
extern uint32_t _stack_top;
extern uint32_t _data_start, _data_end, _data_load, _bss_start, _bss_end;
extern void (*_init_array_start[])();
extern void (*_init_array_end[])();
int main();
void reset_handler();
void systick_handler();  // board/qemu-mps2-an386/instruction_counter.cpp
}

namespace {

constexpr uintptr_t kCpacr = 0xE000ED88;  // Coprocessor Access Control Register

[[noreturn]] void fault(const char* name) {
  ltp::board::console_write("FAULT ");
  ltp::board::console_write(name);
  ltp::board::console_write("\n");
  ltp::board::exit_program(3);
}

void nmi_handler() {
  fault("NMI");
}
void hard_fault_handler() {
  fault("HardFault");
}
void mem_manage_handler() {
  fault("MemManage");
}
void bus_fault_handler() {
  fault("BusFault");
}
void usage_fault_handler() {
  fault("UsageFault");
}
void unexpected_handler() {
  fault("unexpected interrupt");
}

}  // namespace

extern "C" void reset_handler() {
  // CP10 and CP11 full access: the FPU, before any float instruction.
  auto* cpacr = reinterpret_cast<volatile uint32_t*>(kCpacr);
  *cpacr = *cpacr | (0xFu << 20);
  asm volatile("dsb\n isb" ::: "memory");

  uint32_t* src = &_data_load;
  for (uint32_t* dst = &_data_start; dst < &_data_end;) *dst++ = *src++;
  for (uint32_t* dst = &_bss_start; dst < &_bss_end;) *dst++ = 0;
  for (auto* ctor = _init_array_start; ctor < _init_array_end; ++ctor) (*ctor)();

  ltp::board::exit_program(main());
}

using Handler = void (*)();

// Vector table: initial stack pointer, then the 15 system exceptions (SysTick is entry 15).
__attribute__((section(".vectors"), used)) const Handler kVectorTable[16] = {
    reinterpret_cast<Handler>(&_stack_top),
    reset_handler,
    nmi_handler,
    hard_fault_handler,
    mem_manage_handler,
    bus_fault_handler,
    usage_fault_handler,
    nullptr,
    nullptr,
    nullptr,
    nullptr,
    unexpected_handler,  // SVCall
    unexpected_handler,  // DebugMonitor
    nullptr,
    unexpected_handler,  // PendSV
    systick_handler,
};
