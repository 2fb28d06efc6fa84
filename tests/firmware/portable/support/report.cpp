#include "report.hpp"

#include "ltp/board/console.hpp"

namespace ltp::test {

void print(const char* text) {
  ltp::board::console_write(text);
}

void print_u64(uint64_t v) {
  char buf[21];
  int pos = 20;
  buf[pos] = '\0';
  do {
    buf[--pos] = static_cast<char>('0' + v % 10);
    v /= 10;
  } while (v != 0);
  print(&buf[pos]);
}

void print_i64(int64_t v) {
  if (v < 0) {
    print("-");
    // Negate in unsigned arithmetic: defined for INT64_MIN too.
    print_u64(0u - static_cast<uint64_t>(v));
  } else {
    print_u64(static_cast<uint64_t>(v));
  }
}

void print_hex64(uint64_t v) {
  char buf[17];
  for (int i = 15; i >= 0; --i) {
    buf[i] = "0123456789abcdef"[v & 0xFu];
    v >>= 4;
  }
  buf[16] = '\0';
  print(buf);
}

int32_t SplitMix64::next_raw_log_uniform() {
  const uint64_t r = next_u64();
  const uint32_t selector = static_cast<uint32_t>(r & 0x3Fu);
  if (selector == 0) {
    constexpr int32_t kExtremes[8] = {0,          1,           -1,   2147483647, -2147483647 - 1,
                                      2147483646, -2147483647, 65536};
    return kExtremes[(r >> 6) & 7u];
  }
  const uint32_t width = static_cast<uint32_t>((r >> 8) % 32u);  // magnitude below 2^width
  const uint32_t bits = static_cast<uint32_t>(r >> 32);
  const uint32_t magnitude = width == 0 ? 0u : bits >> (32u - width);
  const bool negative = ((r >> 16) & 1u) != 0;
  // magnitude < 2^31, so both signs are representable.
  return negative ? -static_cast<int32_t>(magnitude) : static_cast<int32_t>(magnitude);
}

Report::Report() {
  print("PLATFORM ");
  print(ltp::board::platform_name());
  print("\n");
}

void Report::check(bool ok, const char* expression, const char* file, int line) {
  ++checks_;
  if (ok) return;
  ++failures_;
  print("FAIL ");
  print(file);
  print(":");
  print_i64(line);
  print(" ");
  print(expression);
  print("\n");
}

void Report::out(const char* label, const Digest& digest) {
  print("OUT ");
  print(label);
  print(" ");
  print_u64(digest.count());
  print(" ");
  print_hex64(digest.value());
  print("\n");
}

void Report::info(const char* text) {
  print("INFO ");
  print(text);
  print("\n");
}

void Report::info_value(const char* label, int64_t value) {
  print("INFO ");
  print(label);
  print(" ");
  print_i64(value);
  print("\n");
}

int Report::finish() {
  print(failures_ == 0 ? "RESULT passed" : "RESULT failed");
  print(" checks=");
  print_u64(checks_);
  print(" failures=");
  print_u64(failures_);
  print("\n");
  return failures_ == 0 ? 0 : 1;
}

void print_bench(const char* label, uint64_t instructions_x100) {
  print("BENCH ");
  print(label);
  print(" instructions_per_call=");
  print_u64(instructions_x100 / 100);
  print(".");
  const uint64_t frac = instructions_x100 % 100;
  if (frac < 10) print("0");
  print_u64(frac);
  print("\n");
}

}  // namespace ltp::test
