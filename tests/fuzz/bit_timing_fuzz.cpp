// Frame bit counts for any frame, including malformed ones (lengths no DLC has, identifiers
// wider than their format): no undefined behaviour; exact stuffing never exceeds the worst case
// for well-formed frames; durations are monotonic in the bit rates.
#include "fuzz_input.hpp"
#include "ltp/protocol/bit_timing.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  ltp::fuzz::Input in(data, size);
  while (!in.empty()) {
    using namespace ltp::protocol;
    const CanFrame f = in.frame(in.u16());
    const FrameBits exact = exact_frame_bits(f);
    const FrameBits worst = worst_case_frame_bits(f);
    if (is_well_formed(f)) {
      LTP_FUZZ_CHECK(exact.nominal_bits + exact.data_bits <= worst.nominal_bits + worst.data_bits);
      LTP_FUZZ_CHECK(exact.nominal_bits <= worst.nominal_bits);
    }
    const uint32_t nominal = 10'000u + in.u16() * 100u;
    const BitRates slow{nominal, nominal};
    const BitRates fast{nominal, nominal * 5};
    LTP_FUZZ_CHECK(frame_duration_ns(worst, fast) <= frame_duration_ns(worst, slow));
  }
  return 0;
}
