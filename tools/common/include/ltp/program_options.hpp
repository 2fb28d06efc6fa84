// What every program of the project does with the same arguments (issue 14: they disagreed):
//   --help, -h   usage on stdout, exit 0
//   --version    "<program> <version>" on stdout, exit 0 (the version of CMakeLists' project())
// and an unknown option names itself and exits 2 (each program's own parser).
#pragma once

#include <cstdio>
#include <optional>
#include <string_view>

#ifndef LTP_VERSION
#error "LTP_VERSION comes from the ltp_program_options target (CMakeLists.txt)"
#endif

namespace ltp::cli {

inline constexpr const char* kVersion = LTP_VERSION;
inline constexpr int kExitUsageError = 2;

// If arg is --help/-h or --version: does it (usage(stdout) for help) and returns the exit
// status; otherwise nothing.
template <typename Usage>
std::optional<int> standard_option(std::string_view arg, const char* program, Usage&& usage) {
  if (arg == "--help" || arg == "-h") {
    usage(stdout);
    return 0;
  }
  if (arg == "--version") {
    std::printf("%s %s\n", program, kVersion);
    return 0;
  }
  return std::nullopt;
}

}  // namespace ltp::cli
