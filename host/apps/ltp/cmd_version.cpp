// ltp version: the tool's version.
#include <cstdio>

#include "ltp/command.hpp"

namespace {

int run_version(ltp::cli::Args args) {
  if (!args.empty()) {
    std::fprintf(stderr, "usage: ltp version\n");
    return ltp::cli::kExitUsage;
  }
  std::printf("ltp 0.1.0\n");
  return ltp::cli::kExitOk;
}

}  // namespace

static const ltp::cli::Registration kVersion{"version", "print the version", run_version};
