#include <gtest/gtest.h>

#include <signal.h>
#include <sys/mman.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include "ltp/teach/recording_file.hpp"

namespace {

using namespace ltp::teach;
namespace fs = std::filesystem;

class TempDir {
 public:
  TempDir() {
    char pattern[] = "/tmp/ltp-teach-XXXXXX";
    path_ = ::mkdtemp(pattern);
  }
  ~TempDir() { fs::remove_all(path_); }
  fs::path operator/(const std::string& name) const { return path_ / name; }

 private:
  fs::path path_;
};

DemonstrationInfo info7() {
  DemonstrationInfo info;
  info.joint_count = 7;
  info.rate_hz = 1000;
  info.start_unix_ns = 1'700'000'000'000'000'000;
  info.robot_name = "yumi_right_arm";
  return info;
}

Sample make_sample(int k) {
  Sample s;
  s.time_s = k * 1e-3;
  for (int j = 0; j < 7; ++j) {
    s.q_rad[j] = std::sin(0.01 * k + j);
    s.qd_rad_s[j] = std::cos(0.01 * k + j);
    s.tau_ext_nm[j] = 0.1 * j - 0.001 * k;
  }
  s.wrench = {1, 2, 3, 0.1, 0.2, 0.3};
  return s;
}

TEST(RecordingFile, RoundTripsEverySampleBitForBit) {
  TempDir dir;
  {
    RecordingWriter w(dir / "a.ltpdemo", info7());
    for (int k = 0; k < 2500; ++k) w.append(make_sample(k));
    w.close();
    EXPECT_EQ(w.samples_written(), 2500);
  }
  ReadReport report;
  const Demonstration demo = read_demonstration(dir / "a.ltpdemo", &report);
  EXPECT_EQ(report.records, 2500);
  EXPECT_EQ(report.dropped_bytes, 0);
  EXPECT_EQ(demo.info.joint_count, 7);
  EXPECT_EQ(demo.info.rate_hz, 1000);
  EXPECT_EQ(demo.info.robot_name, "yumi_right_arm");
  EXPECT_EQ(demo.info.start_unix_ns, 1'700'000'000'000'000'000);
  ASSERT_EQ(demo.samples.size(), 2500u);
  for (int k = 0; k < 2500; k += 97) {
    const Sample e = make_sample(k);
    EXPECT_EQ(demo.samples[k].time_s, e.time_s);
    for (int j = 0; j < 7; ++j) {
      EXPECT_EQ(demo.samples[k].q_rad[j], e.q_rad[j]);
      EXPECT_EQ(demo.samples[k].qd_rad_s[j], e.qd_rad_s[j]);
      EXPECT_EQ(demo.samples[k].tau_ext_nm[j], e.tau_ext_nm[j]);
    }
    EXPECT_EQ(demo.samples[k].wrench, e.wrench);
  }
}

TEST(RecordingFile, RefusesToOverwriteUnlessAsked) {
  TempDir dir;
  { RecordingWriter w(dir / "a.ltpdemo", info7()); }
  EXPECT_THROW(RecordingWriter(dir / "a.ltpdemo", info7()), FileError);
  RecordingOptions overwrite;
  overwrite.overwrite = true;
  EXPECT_NO_THROW(RecordingWriter(dir / "a.ltpdemo", info7(), overwrite));
}

TEST(RecordingFile, RejectsBadInfoWithAClearMessage) {
  TempDir dir;
  DemonstrationInfo bad = info7();
  bad.joint_count = 15;
  try {
    RecordingWriter w(dir / "b.ltpdemo", bad);
    FAIL() << "accepted 15 joints";
  } catch (const FileError& e) {
    EXPECT_NE(std::string(e.what()).find("joint count 15"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(dir / "b.ltpdemo"));  // nothing half-made
}

TEST(RecordingFile, TornTailIsDroppedAndReportedEverythingBeforeItSurvives) {
  TempDir dir;
  {
    RecordingWriter w(dir / "c.ltpdemo", info7());
    for (int k = 0; k < 100; ++k) w.append(make_sample(k));
  }
  const auto size = fs::file_size(dir / "c.ltpdemo");
  fs::resize_file(dir / "c.ltpdemo", size - 10);  // the writer died inside the last write
  ReadReport report;
  const Demonstration demo = read_demonstration(dir / "c.ltpdemo", &report);
  EXPECT_EQ(demo.samples.size(), 99u);
  EXPECT_EQ(report.dropped_bytes, static_cast<int64_t>(record_size_bytes(7) - 10));
  EXPECT_EQ(report.dropped_reason, "torn last record");
}

// One flipped byte in record 20 of 50: that record is skipped and reported, the 29 after it
// are read (issue 14: everything after the damage was dropped, silently to replay and export).
TEST(RecordingFile, ACorruptRecordIsSkippedAndTheRestIsRead) {
  TempDir dir;
  {
    RecordingWriter w(dir / "d.ltpdemo", info7());
    for (int k = 0; k < 50; ++k) w.append(make_sample(k));
  }
  {
    std::fstream f(dir / "d.ltpdemo", std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(static_cast<std::streamoff>(kHeaderSizeBytes + 20 * record_size_bytes(7) + 13));
    f.put('\x5A');
  }
  ReadReport report;
  const Demonstration demo = read_demonstration(dir / "d.ltpdemo", &report);
  EXPECT_EQ(demo.samples.size(), 49u);
  EXPECT_EQ(report.records, 49);
  EXPECT_EQ(report.dropped_reason, "record 20: CRC mismatch");
  EXPECT_EQ(report.damaged_spans, 1);
  EXPECT_EQ(report.skipped_records, 1);
  EXPECT_EQ(report.first_damaged_record, 20);
  EXPECT_EQ(report.skipped_bytes, static_cast<int64_t>(record_size_bytes(7)));
  EXPECT_EQ(report.dropped_bytes, 0);
  EXPECT_TRUE(report.damaged());
  EXPECT_DOUBLE_EQ(demo.samples[19].time_s, make_sample(19).time_s);
  EXPECT_DOUBLE_EQ(demo.samples[20].time_s, make_sample(21).time_s);  // 20 is gone
}

// Bytes lost from the middle (a record cut short): the reader finds the next good record by
// scanning and goes on; the records lost are counted by their numbers.
TEST(RecordingFile, LostBytesInTheMiddleResynchroniseOnTheNextRecord) {
  TempDir dir;
  {
    RecordingWriter w(dir / "d.ltpdemo", info7());
    for (int k = 0; k < 50; ++k) w.append(make_sample(k));
  }
  std::vector<char> bytes;
  {
    std::ifstream in(dir / "d.ltpdemo", std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  const std::size_t cut_at = kHeaderSizeBytes + 10 * record_size_bytes(7) + 100;
  bytes.erase(bytes.begin() + static_cast<std::ptrdiff_t>(cut_at),
              bytes.begin() + static_cast<std::ptrdiff_t>(cut_at + 37));
  {
    std::ofstream(dir / "d.ltpdemo", std::ios::binary | std::ios::trunc)
        .write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  }
  ReadReport report;
  const Demonstration demo = read_demonstration(dir / "d.ltpdemo", &report);
  EXPECT_EQ(demo.samples.size(), 49u);
  EXPECT_EQ(report.skipped_records, 1);
  EXPECT_EQ(report.first_damaged_record, 10);
  EXPECT_DOUBLE_EQ(demo.samples.back().time_s, make_sample(49).time_s);
}

TEST(RecordingFile, NotADemonstrationIsAnError) {
  TempDir dir;
  {
    std::ofstream(dir / "e.ltpdemo")
        << "this is a text file, long enough to hold a header of 64 bytes......";
  }
  EXPECT_THROW(read_demonstration(dir / "e.ltpdemo"), FileError);
  EXPECT_THROW(read_demonstration(dir / "missing.ltpdemo"), FileError);
}

TEST(RecordingFile, CsvExportHasHeaderAndOneRowPerSample) {
  TempDir dir;
  {
    RecordingWriter w(dir / "f.ltpdemo", info7());
    for (int k = 0; k < 10; ++k) w.append(make_sample(k));
  }
  export_csv(read_demonstration(dir / "f.ltpdemo"), dir / "f.csv");
  std::ifstream in(dir / "f.csv");
  std::string header;
  std::getline(in, header);
  EXPECT_EQ(header.rfind("time_s,q1,q2,", 0), 0u);
  EXPECT_NE(header.find(",tau_ext7,fx_n,"), std::string::npos);
  int rows = 0;
  for (std::string line; std::getline(in, line);) ++rows;
  EXPECT_EQ(rows, 10);
}

double monotonic_s() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

// A child process records at 1 kHz of real time, stamping samples with CLOCK_MONOTONIC, and
// publishes the time of the last sample it appended in shared memory; the parent kills it with
// SIGKILL mid-recording. The file must open and hold every sample up to at most 100 ms before
// the last one appended (measured against appended samples, not the kill time, so a child the
// scheduler starved is not mistaken for lost data).
TEST(RecordingFile, KillNineMidRecordingLosesAtMost100ms) {
  TempDir dir;
  const fs::path path = dir / "crash.ltpdemo";
  auto* last_appended_s = static_cast<volatile double*>(
      ::mmap(nullptr, sizeof(double), PROT_READ | PROT_WRITE, MAP_SHARED | MAP_ANONYMOUS, -1, 0));
  ASSERT_NE(last_appended_s, MAP_FAILED);
  *last_appended_s = -1;
  int ready[2];
  ASSERT_EQ(::pipe(ready), 0);
  const double t0 = monotonic_s();
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    ::close(ready[0]);
    RecordingWriter w(path, info7());
    if (::write(ready[1], "r", 1) != 1) ::_exit(3);
    for (int k = 0;; ++k) {
      Sample s = make_sample(k);
      s.time_s = monotonic_s() - t0;
      w.append(s);
      *last_appended_s = s.time_s;
      ::usleep(1000);
    }
  }
  ::close(ready[1]);
  char c = 0;
  ASSERT_EQ(::read(ready[0], &c, 1), 1);
  ::usleep(430'000);  // mid-way between two flushes is as likely as any other moment
  const double kill_time_s = monotonic_s() - t0;
  ASSERT_EQ(::kill(child, SIGKILL), 0);
  int status = 0;
  ::waitpid(child, &status, 0);
  ASSERT_TRUE(WIFSIGNALED(status));

  ReadReport report;
  const Demonstration demo = read_demonstration(path, &report);
  ASSERT_FALSE(demo.samples.empty());
  const double lost_s = *last_appended_s - demo.samples.back().time_s;
  EXPECT_GE(lost_s, 0);
  EXPECT_LE(lost_s, 0.100) << "last on disk " << demo.samples.back().time_s << " s, last appended "
                           << *last_appended_s << " s";
  EXPECT_GT(demo.samples.size(), 100u);
  std::printf(
      "kill -9 at %.0f ms: %zu samples on disk, the last %.1f ms before the last appended one\n",
      kill_time_s * 1e3, demo.samples.size(), lost_s * 1e3);
  ::munmap(const_cast<double*>(last_appended_s), sizeof(double));
}

}  // namespace
