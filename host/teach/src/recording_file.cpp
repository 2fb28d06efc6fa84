#include "ltp/teach/recording_file.hpp"

#include "ltp/crc/crc32.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <iomanip>
#include <ostream>
#include <sstream>

namespace ltp::teach {
namespace {

constexpr char kMagic[8] = {'L', 'T', 'P', 'D', 'E', 'M', 'O', '1'};
constexpr uint16_t kVersion = 1;
constexpr size_t kRobotNameBytes = 28;
constexpr uint32_t kRecordSyncSize = sizeof(uint32_t);  // the sequence number leads a record

// Little-endian byte writer/reader over a raw buffer (the host is x86-64 or aarch64, both
// little-endian, but the format must not depend on that).
class ByteWriter {
 public:
  explicit ByteWriter(uint8_t* out) : out_(out) {}
  void u16(uint16_t v) {
    for (int i = 0; i < 2; ++i) out_[pos_++] = static_cast<uint8_t>(v >> (8 * i));
  }
  void u32(uint32_t v) {
    for (int i = 0; i < 4; ++i) out_[pos_++] = static_cast<uint8_t>(v >> (8 * i));
  }
  void u64(uint64_t v) {
    for (int i = 0; i < 8; ++i) out_[pos_++] = static_cast<uint8_t>(v >> (8 * i));
  }
  void f64(double v) {
    uint64_t bits;
    std::memcpy(&bits, &v, sizeof bits);
    u64(bits);
  }
  void bytes(const void* data, size_t n) {
    std::memcpy(out_ + pos_, data, n);
    pos_ += n;
  }
  size_t pos() const { return pos_; }

 private:
  uint8_t* out_;
  size_t pos_ = 0;
};

class ByteReader {
 public:
  explicit ByteReader(const uint8_t* in) : in_(in) {}
  uint16_t u16() {
    uint16_t v = 0;
    for (int i = 0; i < 2; ++i) v = static_cast<uint16_t>(v | in_[pos_++] << (8 * i));
    return v;
  }
  uint32_t u32() {
    uint32_t v = 0;
    for (int i = 0; i < 4; ++i) v |= uint32_t{in_[pos_++]} << (8 * i);
    return v;
  }
  uint64_t u64() {
    uint64_t v = 0;
    for (int i = 0; i < 8; ++i) v |= uint64_t{in_[pos_++]} << (8 * i);
    return v;
  }
  double f64() {
    const uint64_t bits = u64();
    double v;
    std::memcpy(&v, &bits, sizeof v);
    return v;
  }
  void bytes(void* out, size_t n) {
    std::memcpy(out, in_ + pos_, n);
    pos_ += n;
  }
  size_t pos() const { return pos_; }

 private:
  const uint8_t* in_;
  size_t pos_ = 0;
};

std::string errno_text() {
  return std::strerror(errno);
}

}  // namespace

size_t record_size_bytes(int joint_count) {
  return kRecordSyncSize + 8 + 3 * 8 * static_cast<size_t>(joint_count) + 6 * 8 + 4;
}

RecordingWriter::RecordingWriter(const std::filesystem::path& path, const DemonstrationInfo& info,
                                 RecordingOptions options)
    : path_(path), joint_count_(info.joint_count), options_(options) {
  if (info.joint_count < 1 || info.joint_count > kMaxJoints) {
    throw FileError(path.string() + ": joint count " + std::to_string(info.joint_count) +
                    " outside 1.." + std::to_string(kMaxJoints));
  }
  if (!(info.rate_hz > 0)) throw FileError(path.string() + ": rate must be positive");
  if (info.robot_name.size() >= kRobotNameBytes) {
    throw FileError(path.string() + ": robot name longer than " +
                    std::to_string(kRobotNameBytes - 1) + " bytes");
  }
  if (!(options.flush_interval_s > 0 && options.flush_interval_s <= 0.1)) {
    throw FileError(path.string() + ": flush interval must be in (0, 0.1] s");
  }
  // Never through a symbolic link; owner read-write, group read (a demonstration is the
  // operator's data, not the world's).
  const int flags =
      O_WRONLY | O_CREAT | O_CLOEXEC | O_NOFOLLOW | (options.overwrite ? O_TRUNC : O_EXCL);
  fd_ = ::open(path.c_str(), flags, 0640);
  if (fd_ < 0) throw FileError(path.string() + ": cannot create: " + errno_text());

  std::array<uint8_t, kHeaderSizeBytes> header{};
  ByteWriter w(header.data());
  w.bytes(kMagic, sizeof kMagic);
  w.u16(kVersion);
  w.u16(static_cast<uint16_t>(info.joint_count));
  w.f64(info.rate_hz);
  w.u64(static_cast<uint64_t>(info.start_unix_ns));
  char name[kRobotNameBytes] = {};
  std::memcpy(name, info.robot_name.data(), info.robot_name.size());
  w.bytes(name, sizeof name);
  w.u32(0);
  static_assert(sizeof kMagic + 2 + 2 + 8 + 8 + kRobotNameBytes + 4 + 4 == kHeaderSizeBytes);
  w.u32(crc::crc32(header.data(), w.pos()));
  write_all(header.data(), header.size());

  // Room for a full flush interval at the stated rate, plus margin for rate jitter.
  const size_t records = static_cast<size_t>(info.rate_hz * options.flush_interval_s * 2) + 4;
  buffer_.resize(records * record_size_bytes(joint_count_));
}

RecordingWriter::~RecordingWriter() {
  try {
    close();
  } catch (const FileError&) {
  }
}

void RecordingWriter::append(const Sample& s) {
  const size_t size = record_size_bytes(joint_count_);
  if (buffered_ + size > buffer_.size()) flush();
  uint8_t* rec = buffer_.data() + buffered_;
  ByteWriter w(rec);
  w.u32(sequence_++);
  w.f64(s.time_s);
  for (int j = 0; j < joint_count_; ++j) w.f64(s.q_rad[j]);
  for (int j = 0; j < joint_count_; ++j) w.f64(s.qd_rad_s[j]);
  for (int j = 0; j < joint_count_; ++j) w.f64(s.tau_ext_nm[j]);
  for (double v : s.wrench) w.f64(v);
  w.u32(crc::crc32(rec, w.pos()));
  buffered_ += size;
  if (s.time_s - last_flush_time_s_ >= options_.flush_interval_s) {
    flush();
    last_flush_time_s_ = s.time_s;
  }
}

void RecordingWriter::flush() {
  if (fd_ < 0 || buffered_ == 0) return;
  write_all(buffer_.data(), buffered_);
  buffered_ = 0;
  if (options_.sync_on_flush && ::fdatasync(fd_) != 0) {
    throw FileError(path_.string() + ": fdatasync: " + errno_text());
  }
}

void RecordingWriter::close() {
  if (fd_ < 0) return;
  flush();
  const int fd = fd_;
  fd_ = -1;
  if (::close(fd) != 0) throw FileError(path_.string() + ": close: " + errno_text());
}

void RecordingWriter::write_all(const uint8_t* data, size_t size) {
  while (size > 0) {
    const ssize_t n = ::write(fd_, data, size);
    if (n < 0) {
      if (errno == EINTR) continue;
      throw FileError(path_.string() + ": write: " + errno_text());
    }
    data += n;
    size -= static_cast<size_t>(n);
  }
}

Demonstration read_demonstration(const std::filesystem::path& path, ReadReport* report) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw FileError(path.string() + ": cannot open");
  const std::vector<uint8_t> bytes((std::istreambuf_iterator<char>(in)),
                                   std::istreambuf_iterator<char>());
  return read_demonstration_bytes(bytes, path, report);
}

Demonstration read_demonstration_bytes(std::span<const uint8_t> bytes,
                                       const std::filesystem::path& path, ReadReport* report) {
  if (bytes.size() < kHeaderSizeBytes) {
    throw FileError(path.string() + ": " + std::to_string(bytes.size()) +
                    " bytes, shorter than the header");
  }
  if (std::memcmp(bytes.data(), kMagic, sizeof kMagic) != 0) {
    throw FileError(path.string() + ": not a demonstration file (bad magic)");
  }
  ByteReader h(bytes.data() + sizeof kMagic);
  Demonstration demo;
  const uint16_t version = h.u16();
  demo.info.joint_count = h.u16();
  demo.info.rate_hz = h.f64();
  demo.info.start_unix_ns = static_cast<int64_t>(h.u64());
  char name[kRobotNameBytes + 1] = {};
  h.bytes(name, kRobotNameBytes);
  demo.info.robot_name = name;
  h.u32();
  const size_t crc_offset = sizeof kMagic + h.pos();
  const uint32_t stored_crc = h.u32();
  if (crc::crc32(bytes.data(), crc_offset) != stored_crc)
    throw FileError(path.string() + ": header CRC mismatch");
  if (version != kVersion) {
    throw FileError(path.string() + ": format version " + std::to_string(version) +
                    ", this reader knows " + std::to_string(kVersion));
  }
  const int n = demo.info.joint_count;
  if (n < 1 || n > kMaxJoints)
    throw FileError(path.string() + ": joint count " + std::to_string(n) + " out of range");

  if (!(std::isfinite(demo.info.rate_hz) && demo.info.rate_hz > 0)) {
    throw FileError(path.string() + ": sample rate " + std::to_string(demo.info.rate_hz) +
                    " Hz is not a positive number");
  }

  // Records are fixed-size, CRC-checked and numbered. A damaged one is skipped, counted and
  // reported, and reading goes on at the next record that checks out (its CRC right and its
  // number above the last good one): a flipped byte costs its record, not the rest of the
  // file. Found by scanning byte by byte from the damage, so inserted or lost bytes resync too.
  const size_t size = record_size_bytes(n);
  auto record_at = [&](size_t at, Sample& s, uint32_t& sequence) {
    if (bytes.size() - at < size) return false;
    const uint8_t* rec = bytes.data() + at;
    ByteReader r(rec);
    sequence = r.u32();
    s.time_s = r.f64();
    for (int j = 0; j < n; ++j) s.q_rad[j] = r.f64();
    for (int j = 0; j < n; ++j) s.qd_rad_s[j] = r.f64();
    for (int j = 0; j < n; ++j) s.tau_ext_nm[j] = r.f64();
    for (double& v : s.wrench) v = r.f64();
    const size_t body = r.pos();
    return crc::crc32(rec, body) == r.u32();
  };
  size_t offset = kHeaderSizeBytes;
  ReadReport local;
  int64_t next_sequence = 0;  // the number the next good record must have at least
  while (offset < bytes.size()) {
    if (bytes.size() - offset < size) {
      if (local.dropped_reason.empty()) local.dropped_reason = "torn last record";
      break;
    }
    Sample s;
    uint32_t sequence = 0;
    const bool crc_ok = record_at(offset, s, sequence);
    if (crc_ok && static_cast<int64_t>(sequence) == next_sequence) {
      demo.samples.push_back(s);
      ++local.records;
      ++next_sequence;
      offset += size;
      continue;
    }
    // Damage at this record: its reason is the first one reported; look for the next record
    // that checks out.
    const std::string why = crc_ok ? "sequence " + std::to_string(sequence) + " where " +
                                         std::to_string(next_sequence) + " was due"
                                   : std::string("CRC mismatch");
    if (local.dropped_reason.empty())
      local.dropped_reason = "record " + std::to_string(next_sequence) + ": " + why;
    if (local.first_damaged_record < 0) local.first_damaged_record = next_sequence;
    size_t found = 0;
    for (size_t at = offset + 1; at + size <= bytes.size(); ++at) {
      // The record's number first (4 bytes, little-endian): most offsets fail it, and only the
      // rest pay for decoding and the CRC over the whole record.
      const uint32_t candidate = ByteReader(bytes.data() + at).u32();
      if (static_cast<int64_t>(candidate) < next_sequence ||
          candidate >= next_sequence + (1u << 24))
        continue;
      Sample t;
      uint32_t seq = 0;
      if (record_at(at, t, seq) && static_cast<int64_t>(seq) > next_sequence - 1 &&
          seq < next_sequence + (1u << 24)) {
        found = at;
        break;
      }
    }
    if (found == 0) {
      local.dropped_bytes = static_cast<int64_t>(bytes.size() - offset);
      if (report) *report = local;
      return demo;
    }
    // What lies between is lost: the records it held (by their numbers), and its bytes.
    Sample t;
    uint32_t seq = 0;
    (void)record_at(found, t, seq);
    local.skipped_records += static_cast<int64_t>(seq) - next_sequence;
    local.skipped_bytes += static_cast<int64_t>(found - offset);
    ++local.damaged_spans;
    next_sequence = seq;
    offset = found;
  }
  local.dropped_bytes = static_cast<int64_t>(bytes.size() - offset);
  if (report) *report = local;
  return demo;
}

std::string describe_damage(const ReadReport& r) {
  std::string s;
  if (r.damaged_spans > 0) {
    s = std::to_string(r.skipped_records) + " records skipped in " +
        std::to_string(r.damaged_spans) + (r.damaged_spans == 1 ? " place" : " places") +
        " from record " + std::to_string(r.first_damaged_record) + " (" +
        std::to_string(r.skipped_bytes) + " bytes; first: " + r.dropped_reason + ")";
  }
  if (r.dropped_bytes > 0) {
    s += (s.empty() ? "" : "; ") + std::to_string(r.dropped_bytes) +
         " bytes of a torn tail not read";
    if (r.damaged_spans == 0) s += " (" + r.dropped_reason + ")";
  }
  return s;
}

void write_csv(const Demonstration& demo, std::ostream& out) {
  const int n = demo.info.joint_count;
  out << "time_s";
  for (const char* prefix : {"q", "qd", "tau_ext"}) {
    for (int j = 1; j <= n; ++j) out << ',' << prefix << j;
  }
  out << ",fx_n,fy_n,fz_n,tx_nm,ty_nm,tz_nm\n";
  out << std::setprecision(17);
  for (const Sample& s : demo.samples) {
    out << s.time_s;
    for (int j = 0; j < n; ++j) out << ',' << s.q_rad[j];
    for (int j = 0; j < n; ++j) out << ',' << s.qd_rad_s[j];
    for (int j = 0; j < n; ++j) out << ',' << s.tau_ext_nm[j];
    for (double v : s.wrench) out << ',' << v;
    out << '\n';
  }
}

void export_csv(const Demonstration& demo, const std::filesystem::path& csv_path, bool overwrite) {
  const int flags = O_WRONLY | O_CREAT | O_CLOEXEC | O_NOFOLLOW | (overwrite ? O_TRUNC : O_EXCL);
  const int fd = ::open(csv_path.c_str(), flags, 0640);
  if (fd < 0) {
    const int err = errno;
    if (err == EEXIST) throw FileError(csv_path.string() + ": exists (overwrite not asked for)");
    if (err == ELOOP)
      throw FileError(csv_path.string() + ": is a symbolic link; not writing through it");
    throw FileError(csv_path.string() + ": cannot create: " + std::strerror(err));
  }
  std::ostringstream text;
  write_csv(demo, text);
  const std::string bytes = text.str();
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      const int err = errno;
      ::close(fd);
      throw FileError(csv_path.string() + ": write failed: " + std::strerror(err));
    }
    done += static_cast<std::size_t>(n);
  }
  if (::close(fd) != 0)
    throw FileError(csv_path.string() + ": write failed: " + std::strerror(errno));
}

}  // namespace ltp::teach
