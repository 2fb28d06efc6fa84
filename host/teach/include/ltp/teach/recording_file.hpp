// The demonstration file (.ltpdemo): survives a crash of the recording process.
//
// Layout (little-endian): a 64-byte header, then one record per sample.
//   header: magic "LTPDEMO1" | u16 version | u16 joint_count | f64 rate_hz | i64 start_unix_ns
//           | char[28] robot_name (NUL-padded) | u32 reserved | u32 CRC-32 of the 60 bytes before
//   record: u32 sequence | f64 time_s | f64 q[n] | f64 qd[n] | f64 tau_ext[n] | f64 wrench[6]
//           | u32 CRC-32 of the record's bytes before it
// Records are appended with write(2) at least every flush interval (default 50 ms of samples),
// so a kill -9 loses at most that much: bytes handed to the kernel survive the process. A torn
// last record (the writer died inside write) fails its length or CRC check and the reader stops
// there, reporting how many bytes it dropped; everything before it is intact.
// (Power loss is another matter: pass `sync_on_flush` to fdatasync every flush.)
#pragma once

#include <cstdint>
#include <filesystem>
#include <iosfwd>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "ltp/teach/demonstration.hpp"

namespace ltp::teach {

struct FileError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct RecordingOptions {
  double flush_interval_s = 0.05;  // hand buffered samples to the kernel at least this often
  bool sync_on_flush = false;      // also fdatasync (power-loss safety, costs milliseconds)
  bool overwrite = false;          // refuse to replace an existing file unless set
};

class RecordingWriter {
 public:
  // Creates the file and writes its header at once. Throws FileError naming the path.
  RecordingWriter(const std::filesystem::path& path, const DemonstrationInfo& info,
                  RecordingOptions options = {});
  ~RecordingWriter();  // flushes and closes; errors there are swallowed (use close() to see them)
  RecordingWriter(const RecordingWriter&) = delete;
  RecordingWriter& operator=(const RecordingWriter&) = delete;

  // Buffers one sample; writes the buffer when the flush interval is reached. Allocates
  // nothing after construction. Throws FileError when the write fails (disk full, ...).
  void append(const Sample& sample);
  void flush();
  void close();

  int64_t samples_written() const { return sequence_; }

 private:
  void write_all(const uint8_t* data, size_t size);

  std::filesystem::path path_;
  int fd_ = -1;
  int joint_count_;
  RecordingOptions options_;
  std::vector<uint8_t> buffer_;
  size_t buffered_ = 0;
  double last_flush_time_s_ = 0;
  uint32_t sequence_ = 0;
};

struct ReadReport {
  int64_t records = 0;         // good records read
  int64_t dropped_bytes = 0;   // a torn or corrupt tail, not read
  std::string dropped_reason;  // the first damage (empty when the file is whole)
  // Damage inside the file: the reader skipped it and went on at the next good record.
  int64_t damaged_spans = 0;    // places where records were skipped
  int64_t skipped_records = 0;  // records lost there (by their numbers)
  int64_t skipped_bytes = 0;
  int64_t first_damaged_record = -1;
  bool damaged() const { return damaged_spans > 0 || !dropped_reason.empty(); }
};

// What a damaged file lost, in words ("" for a whole file): "3 records skipped in 1 place from
// record 20 (696 bytes; first: record 20: CRC mismatch); 10 bytes of a torn tail not read".
std::string describe_damage(const ReadReport& report);

// Reads a whole demonstration. Throws FileError for a file that is not a demonstration (bad
// magic, version or header CRC, a sample rate that is not a positive number); damaged records
// are skipped and reported (the reading resynchronises on the next good record), a damaged
// tail is reported, never thrown.
Demonstration read_demonstration(const std::filesystem::path& path, ReadReport* report = nullptr);
// The same from a file's bytes (path names it in messages): what read_demonstration does after
// reading the file, for tests and the fuzzer.
Demonstration read_demonstration_bytes(std::span<const uint8_t> bytes,
                                       const std::filesystem::path& path,
                                       ReadReport* report = nullptr);

// Writes the samples as CSV: time_s, q1..qn, qd1..qn, tau_ext1..tau_extn, fx, fy, fz, tx, ty, tz.
// Creates csv_path (0640, never through a symbolic link; an existing file is kept unless
// overwrite) and writes the CSV; FileError says why not.
void export_csv(const Demonstration& demo, const std::filesystem::path& csv_path,
                bool overwrite = false);
void write_csv(const Demonstration& demo, std::ostream& out);

size_t record_size_bytes(int joint_count);
inline constexpr size_t kHeaderSizeBytes = 64;

}  // namespace ltp::teach
