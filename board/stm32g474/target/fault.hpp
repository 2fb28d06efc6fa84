// Fault handling of the joint board: what every fault path does, in one place.
#pragma once

#include <cstdint>

namespace ltp::board::stm32g474::target {

enum class FaultKind : uint32_t {
  kNone = 0,
  kNmi,
  kHardFault,
  kMemManage,
  kBusFault,
  kUsageFault,
  kUnexpectedInterrupt,
  kMainReturned,
  kClockFailure,   // HSE or PLL did not start
  kConfiguration,  // a peripheral refused the configuration (e.g. FDCAN timing)
};

// Kept in .noinit: survives the watchdog reset that follows a fault, so the next boot (or a
// debugger) can read why the board reset. Valid when magic == kFaultRecordMagic.
struct FaultRecord {
  uint32_t magic;
  FaultKind kind;
  uint32_t pc;     // the faulting instruction (from the exception frame), 0 if none
  uint32_t cfsr;   // SCB configurable fault status
  uint32_t hfsr;   // SCB hard fault status
  uint32_t count;  // faults since power-on (the record outlives resets, not power loss)
};
inline constexpr uint32_t kFaultRecordMagic = 0x544C5546u;  // "FULT"

// Disables interrupts, records the fault, drives the fault output to its fault level and the
// gate driver enable low, then waits for the independent watchdog to reset the chip. If the
// watchdog was not started yet (a fault during start-up), it stays there: a stopped board
// with the fault output asserted is the safe state.
[[noreturn]] void enter_fault(FaultKind kind, uint32_t pc);

// The NMI: a double ECC error in the parameter pages (a save torn by a power loss) is
// cleared and survived, counted in flash_ecc_errors_survived(); anything else is a fault.
void handle_nmi(uint32_t pc);
uint32_t flash_ecc_errors_survived();

// The record of the fault before the last reset (nullptr if none), and its removal.
const FaultRecord* previous_fault();
void clear_previous_fault();

}  // namespace ltp::board::stm32g474::target
