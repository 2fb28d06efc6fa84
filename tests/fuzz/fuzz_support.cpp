#include <cstdio>
#include <cstdlib>

#include "fuzz_input.hpp"

namespace ltp::fuzz {

void fail(const char* what) {
  std::fprintf(stderr, "fuzz invariant failed: %s\n", what);
  std::abort();
}

}  // namespace ltp::fuzz
