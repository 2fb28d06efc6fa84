// The demonstration file reader (host/teach recording_file.hpp) against damaged files: a real
// recording of 40 records (7 joints), written once by the project's writer, then damaged as the
// fuzzer says (bytes changed, ranges cut out or repeated, the tail cut) and read back.
// Invariants: no crash, no sanitizer report; every sample returned is one of the records
// written (the reader never invents data), in order; what it reports adds up.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <vector>

#include <unistd.h>

#include "ltp/teach/recording_file.hpp"

namespace {

constexpr int kRecords = 40;

ltp::teach::Sample sample(int k) {
  ltp::teach::Sample s;
  s.time_s = 0.004 * k;
  for (int j = 0; j < 7; ++j) s.q_rad[static_cast<std::size_t>(j)] = 0.01 * k + j;
  return s;
}

const std::vector<uint8_t>& original() {
  static const std::vector<uint8_t> bytes = [] {
    const auto path = std::filesystem::temp_directory_path() /
                      ("ltp_fuzz_rec_" + std::to_string(::getpid()) + ".ltpdemo");
    {
      ltp::teach::DemonstrationInfo info;
      info.joint_count = 7;
      info.rate_hz = 250;
      info.robot_name = "fuzz";
      ltp::teach::RecordingOptions o;
      o.overwrite = true;
      ltp::teach::RecordingWriter w(path, info, o);
      for (int k = 0; k < kRecords; ++k) w.append(sample(k));
    }
    std::ifstream in(path, std::ios::binary);
    std::vector<uint8_t> b((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    std::filesystem::remove(path);
    return b;
  }();
  return bytes;
}

void invariant(bool ok, const char* what) {
  if (!ok) {
    std::fprintf(stderr, "fuzz invariant failed: %s\n", what);
    std::abort();
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::vector<uint8_t> file = original();
  // Edits of 4 bytes each: kind, position (2 bytes), value.
  for (size_t i = 0; i + 4 <= size && !file.empty(); i += 4) {
    const uint8_t kind = data[i] % 4;
    const size_t at = (size_t{data[i + 1]} | size_t{data[i + 2]} << 8) % file.size();
    const uint8_t value = data[i + 3];
    if (kind == 0) file[at] ^= value;  // bytes changed
    if (kind == 1)
      file.erase(file.begin() + static_cast<std::ptrdiff_t>(at),  // bytes lost
                 file.begin() + static_cast<std::ptrdiff_t>(std::min(file.size(), at + value)));
    if (kind == 2) {  // bytes repeated
      const std::vector<uint8_t> copy(
          file.begin() + static_cast<std::ptrdiff_t>(at),
          file.begin() + static_cast<std::ptrdiff_t>(std::min(file.size(), at + value)));
      file.insert(file.begin() + static_cast<std::ptrdiff_t>(at), copy.begin(), copy.end());
    }
    if (kind == 3) file.resize(std::max<size_t>(at, 1));  // tail cut
  }
  ltp::teach::ReadReport report;
  try {
    const ltp::teach::Demonstration d =
        ltp::teach::read_demonstration_bytes(file, "fuzz.ltpdemo", &report);
    invariant(static_cast<int64_t>(d.samples.size()) == report.records, "samples == records");
    invariant(report.records + report.skipped_records <= kRecords + 1,
              "records + skipped within what was written");
    double last_time = -1.0;
    for (const auto& s : d.samples) {
      // Every sample is one of those written: its time is 0.004 k and its joints match k.
      const int k = static_cast<int>(s.time_s / 0.004 + 0.5);
      invariant(k >= 0 && k < kRecords && s.q_rad[0] == sample(k).q_rad[0],
                "a sample that was never written");
      invariant(s.time_s > last_time, "samples out of order");
      last_time = s.time_s;
    }
  } catch (const ltp::teach::FileError&) {
    // A header the edits broke: refused, as it must be.
  }
  return 0;
}
