// Subcommands of the `ltp` tool. A subcommand is a function from its arguments (after the
// subcommand's name) to an exit status; it registers itself with a static Registration in its
// own source file:
//
//   namespace { int run_bus_budget(ltp::cli::Args args); }
//   static const ltp::cli::Registration kBusBudget{"bus-budget", "worst-case CAN bus load",
// run_bus_budget};
//
// Exit statuses: 0 success, 1 the operation failed, 2 bad usage (the message says what).
#pragma once

#include <span>
#include <string_view>
#include <vector>

namespace ltp::cli {

using Args = std::span<const std::string_view>;
using CommandFn = int (*)(Args args);

inline constexpr int kExitOk = 0;
inline constexpr int kExitFailure = 1;
inline constexpr int kExitUsage = 2;

struct Command {
  std::string_view name;
  std::string_view summary;
  CommandFn run;
};

// All registered commands, sorted by name.
std::vector<Command> commands();

struct Registration {
  Registration(std::string_view name, std::string_view summary, CommandFn run);
};

}  // namespace ltp::cli
