// The smallest board interface the firmware's test programs need: a text console and a way to
// end the program with a status. Implemented once per board:
//   board/host/             stdout and exit(), for the host build of the firmware tests;
//   board/qemu-mps2-an386/  Arm semihosting (SYS_WRITE0, SYS_EXIT_EXTENDED) under QEMU.
#pragma once

#include <cstdint>

namespace ltp::board {

// Writes a NUL-terminated string to the console, unbuffered.
void console_write(const char* text);

// Ends the program; the status becomes the process's (or QEMU's) exit status.
[[noreturn]] void exit_program(int status);

// A short name of the platform the program runs on, printed by test programs so that a log
// shows where a result was computed ("host-x86_64", "cortex-m4-qemu-mps2-an386").
const char* platform_name();

}  // namespace ltp::board
