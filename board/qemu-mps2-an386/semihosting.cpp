// Arm semihosting calls used by the test target, written here (not newlib's rdimon) so that
// test images link no stdio, and so no heap: console output and exit status only.
#include <cstdint>

#include "ltp/board/console.hpp"

namespace {

constexpr uint32_t kSysWrite0 = 0x04;           // write a NUL-terminated string
constexpr uint32_t kSysExit = 0x18;             // exit (reason only)
constexpr uint32_t kSysExitExtended = 0x20;     // exit with reason and status
constexpr uint32_t kApplicationExit = 0x20026;  // ADP_Stopped_ApplicationExit

uint32_t semihost_call(uint32_t op, const void* arg) {
  register uint32_t r0 asm("r0") = op;
  register const void* r1 asm("r1") = arg;
  asm volatile("bkpt 0xAB" : "+r"(r0) : "r"(r1) : "memory");
  return r0;
}

}  // namespace

namespace ltp::board {

void console_write(const char* text) {
  semihost_call(kSysWrite0, text);
}

void exit_program(int status) {
  const uint32_t block[2] = {kApplicationExit, static_cast<uint32_t>(status)};
  semihost_call(kSysExitExtended, block);
  // A host without SYS_EXIT_EXTENDED returns here: plain exit, success or failure only.
  semihost_call(kSysExit, reinterpret_cast<const void*>(status == 0 ? kApplicationExit : 0x20023));
  for (;;) {
  }
}

const char* platform_name() {
  return "cortex-m4-qemu-mps2-an386";
}

}  // namespace ltp::board
