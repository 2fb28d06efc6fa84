// ltp version: the tool's version.
#include <cstdio>

#include "ltp/command.hpp"
#include "ltp/program_options.hpp"

namespace {

int run_version(ltp::cli::Args args) {
  if (!args.empty()) {
    std::fprintf(stderr, "usage: ltp version\n");
    return ltp::cli::kExitUsage;
  }
  std::printf("ltp %s\n", ltp::cli::kVersion);
  return ltp::cli::kExitOk;
}

}  // namespace

static const ltp::cli::Registration kVersion{"version", "print the version", run_version};
