// Host implementation of the board console: the firmware test programs built for the host.
#include <cstdio>
#include <cstdlib>

#include "ltp/board/console.hpp"

namespace ltp::board {

void console_write(const char* text) {
  std::fputs(text, stdout);
  std::fflush(stdout);
}

void exit_program(int status) {
  std::exit(status);
}

const char* platform_name() {
#if defined(__x86_64__)
  return "host-x86_64";
#elif defined(__aarch64__)
  return "host-aarch64";
#else
  return "host";
#endif
}

}  // namespace ltp::board
