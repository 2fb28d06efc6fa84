// ltp: the command-line tool of the lead-through programming stack.
//   ltp <command> [arguments...]     ltp help     ltp <command> --help
#include <cstdio>
#include <string_view>
#include <vector>

#include "ltp/command.hpp"
#include "ltp/program_options.hpp"

namespace {

void print_usage(std::FILE* out) {
  std::fprintf(out, "usage: ltp <command> [arguments...]\n\ncommands:\n");
  for (const auto& c : ltp::cli::commands()) {
    std::fprintf(out, "  %-14.*s %.*s\n", static_cast<int>(c.name.size()), c.name.data(),
                 static_cast<int>(c.summary.size()), c.summary.data());
  }
  std::fprintf(out, "\n'ltp <command> --help' describes a command's arguments.\n");
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string_view> args(argv + 1, argv + argc);
  if (args.empty()) {
    print_usage(stderr);
    return ltp::cli::kExitUsage;
  }
  if (args[0] == "help") {
    print_usage(stdout);
    return ltp::cli::kExitOk;
  }
  if (const auto status = ltp::cli::standard_option(args[0], "ltp", print_usage)) return *status;
  for (const auto& c : ltp::cli::commands()) {
    if (c.name == args[0]) {
      return c.run(ltp::cli::Args(args).subspan(1));
    }
  }
  std::fprintf(stderr, "ltp: unknown command '%.*s'\n\n", static_cast<int>(args[0].size()),
               args[0].data());
  print_usage(stderr);
  return ltp::cli::kExitUsage;
}
