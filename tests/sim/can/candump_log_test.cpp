// candump log output of the virtual bus: exact line format, and two independent readers
// (can-utils log2asc, python-can's CanutilsLogReader) reading a log the bus wrote.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cctype>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "ltp/sim/can/candump_log.hpp"
#include "ltp/sim/can/virtual_bus.hpp"

#ifndef LTP_LOG2ASC
#define LTP_LOG2ASC ""
#endif
#ifndef LTP_PYTHON_CAN
#define LTP_PYTHON_CAN ""
#endif

namespace ltp::sim::can {
namespace {

CanFrame make(uint32_t id, bool extended, bool fd, bool brs, std::vector<uint8_t> data) {
  CanFrame f;
  f.id = id;
  f.extended = extended;
  f.fd = fd;
  f.bit_rate_switch = brs;
  f.length = static_cast<uint8_t>(data.size());
  for (std::size_t i = 0; i < data.size(); ++i) f.data[i] = data[i];
  return f;
}

std::string line_of(uint64_t t_ns, const CanFrame& f, bool esi = false, CandumpOptions o = {}) {
  char buf[kCandumpLineMax + 32];
  const std::size_t n = format_candump_line(buf, sizeof buf, t_ns, f, esi, o);
  return std::string(buf, n);
}

TEST(SimCanCandumpFormat, ClassicStandardExtendedAndEmpty) {
  EXPECT_EQ(line_of(1'000'250'999, make(0x123, false, false, false, {0x11, 0x22, 0xAB})),
            "(0000000001.000250) vcan0 123#1122AB\n");
  EXPECT_EQ(line_of(0, make(0x1ABCDE01, true, false, false, {0xDE, 0xAD})),
            "(0000000000.000000) vcan0 1ABCDE01#DEAD\n");
  EXPECT_EQ(line_of(5, make(0x001, false, false, false, {})), "(0000000000.000000) vcan0 001#\n");
}

TEST(SimCanCandumpFormat, FdFlagsNibble) {
  const CanFrame brs = make(0x321, false, true, true, {0xAA, 0xBB});
  const CanFrame plain = make(0x321, false, true, false, {0xAA});
  EXPECT_EQ(line_of(0, brs), "(0000000000.000000) vcan0 321##1AABB\n");
  EXPECT_EQ(line_of(0, plain), "(0000000000.000000) vcan0 321##0AA\n");
  EXPECT_EQ(line_of(0, brs, true), "(0000000000.000000) vcan0 321##3AABB\n");
  CandumpOptions newer;
  newer.fdf_flag = true;
  newer.interface_name = "can1";
  newer.epoch_offset_ns = 1'700'000'000'000'000'000ull;
  EXPECT_EQ(line_of(2'500, brs, true, newer), "(1700000000.000002) can1 321##7AABB\n");
  EXPECT_EQ(line_of(0, plain, false, newer), "(1700000000.000000) can1 321##4AA\n");
}

TEST(SimCanCandumpFormat, ErrorFrameLine) {
  char buf[kCandumpLineMax + 32];
  const std::size_t n = format_candump_error_line(buf, sizeof buf, 1'000'300'000, {});
  EXPECT_EQ(std::string(buf, n), "(0000000001.000300) vcan0 20000088#0000000800000000\n");
  EXPECT_EQ(format_candump_error_line(buf, 20, 0, {}), 0u);
}

TEST(SimCanCandumpFormat, RejectsBadInterfaceAndSmallBuffer) {
  char buf[16];
  CandumpOptions bad;
  bad.interface_name = "has space";
  EXPECT_EQ(format_candump_line(buf, sizeof buf, 0, make(1, false, false, false, {}), false, {}),
            0u);
  char big[kCandumpLineMax + 32];
  EXPECT_EQ(format_candump_line(big, sizeof big, 0, make(1, false, false, false, {}), false, bad),
            0u);
  CanFrame malformed = make(1, false, false, false, {});
  malformed.length = 12;
  EXPECT_EQ(format_candump_line(big, sizeof big, 0, malformed, false, {}), 0u);
  EXPECT_THROW(CandumpLogWriter("/nonexistent-dir/x.log"), std::runtime_error);
  EXPECT_THROW(CandumpLogWriter(std::filesystem::temp_directory_path() / "ltp_bad_iface.log", bad),
               std::invalid_argument);
}

// --- A log written by the bus, read by the tools ---------------------------------------------

struct Expected {
  uint64_t time_us = 0;  // absolute, with the epoch offset
  CanFrame frame;
  bool esi = false;
  bool error_frame = false;
};

struct Scenario {
  std::filesystem::path path;
  std::vector<Expected> frames;
};

constexpr uint64_t kEpochNs = 1'700'000'000'000'000'000ull;

// Joints and a host exchange classic and FD frames, one node goes error-passive (ESI = 1).
// With error_frames the log also has the 16 error frames of j2's corrupted attempts.
Scenario write_scenario(const std::string& name, bool fdf_flag, bool error_frames) {
  Scenario sc;
  sc.path = std::filesystem::temp_directory_path() /
            ("ltp_sim_can_" + name + "_" + std::to_string(::getpid()) + ".log");
  BusSettings s;
  VirtualBus bus(s);
  const NodeId host = bus.attach("host");
  const NodeId j1 = bus.attach("j1");
  const NodeId j2 = bus.attach("j2");
  CandumpOptions o;
  o.epoch_offset_ns = kEpochNs;
  o.fdf_flag = fdf_flag;
  o.log_error_frames = error_frames;
  {
    CandumpLogWriter log(sc.path.string(), o);
    log.attach_to(bus);
    bus.add_observer([&](const BusEvent& e) {
      if (e.kind == BusEventKind::frame)
        sc.frames.push_back({(e.time_ns + kEpochNs) / 1000, *e.frame, e.error_passive, false});
      if (e.kind == BusEventKind::error_frame && error_frames)
        sc.frames.push_back({(e.time_ns + kEpochNs) / 1000, {}, false, true});
    });
    FaultRule corrupt;
    corrupt.action = FaultAction::corrupt;
    corrupt.sender = j2;
    corrupt.max_fires = 16;  // j2 ends error-passive: its next frame carries ESI
    bus.add_fault_rule(corrupt);
    std::vector<uint8_t> big(64);
    for (std::size_t i = 0; i < big.size(); ++i) big[i] = static_cast<uint8_t>(i * 37 + 1);
    for (uint64_t cycle = 0; cycle < 20; ++cycle) {
      bus.advance_to(cycle * 1'000'000 + 123'456);
      const uint8_t c = static_cast<uint8_t>(cycle);
      bus.send(host, make(0x010, false, true, true, big));
      bus.send(j1, make(0x101, false, true, true, {c, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11}));
      bus.send(j1, make(0x181, false, false, false, {c, 0xFF}));
      bus.send(j2, make(0x102, false, true, false, {c, 0x00, 0x80}));
      if (cycle % 5 == 0) bus.send(host, make(0x18DA00F1, true, false, false, {c}));
      if (cycle % 7 == 0) bus.send(j2, make(0x182, false, false, false, {}));
      if (cycle == 3) bus.send(j2, make(0x1CAFE000, true, true, true, {0xCA, 0xFE}));
    }
    bus.advance_to(21'000'000);
    EXPECT_FALSE(log.write_failed());
    EXPECT_EQ(log.lines_written(), sc.frames.size());
  }
  return sc;
}

std::string run(const std::string& command) {
  std::string out;
  FILE* pipe = ::popen(command.c_str(), "r");
  if (pipe == nullptr) return out;
  char buf[4096];
  std::size_t n = 0;
  while ((n = std::fread(buf, 1, sizeof buf, pipe)) > 0) out.append(buf, n);
  const int status = ::pclose(pipe);
  EXPECT_EQ(status, 0) << command;
  return out;
}

std::string hex_data(const CanFrame& f) {
  std::string s;
  char b[4];
  for (uint8_t i = 0; i < f.length; ++i) {
    std::snprintf(b, sizeof b, "%02X", f.data[i]);
    s += b;
  }
  return s;
}

void check_python_reader(bool fdf_flag, bool error_frames) {
  const std::string python = LTP_PYTHON_CAN;
  if (python.empty())
    GTEST_SKIP() << "no python3 with python-can (Debian python3-can) was found at configure time";
  const Scenario sc = write_scenario(fdf_flag ? "py_fdf" : "py", fdf_flag, error_frames);
  // Every frame sent got through, and 16 error frames if logged.
  ASSERT_EQ(sc.frames.size(), 20u * 4 + 4 + 3 + 1 + (error_frames ? 16u : 0u));
  const std::filesystem::path script = sc.path.string() + ".py";
  {
    std::ofstream py(script);
    py << "import can, sys\n"
          "for m in can.CanutilsLogReader(sys.argv[1]):\n"
          "    if m.is_error_frame:\n"
          "        print('%d ERR' % round(m.timestamp * 1e6))\n"
          "        continue\n"
          "    print('%d %X %d %d %d %d %s' % (round(m.timestamp * 1e6), m.arbitration_id, "
          "m.is_extended_id,\n"
          "          m.is_fd, m.bitrate_switch, m.error_state_indicator, "
          "bytes(m.data).hex().upper()))\n";
  }
  const std::string out =
      run("'" + python + "' '" + script.string() + "' '" + sc.path.string() + "'");
  std::istringstream lines(out);
  std::string line;
  std::size_t i = 0;
  std::size_t esi_frames = 0;
  while (std::getline(lines, line)) {
    ASSERT_LT(i, sc.frames.size()) << "extra line: " << line;
    const Expected& e = sc.frames[i];
    char want[256];
    if (e.error_frame) {
      std::snprintf(want, sizeof want, "%llu ERR", static_cast<unsigned long long>(e.time_us));
    } else {
      std::snprintf(want, sizeof want, "%llu %X %d %d %d %d %s",
                    static_cast<unsigned long long>(e.time_us), static_cast<unsigned>(e.frame.id),
                    e.frame.extended ? 1 : 0, e.frame.fd ? 1 : 0, e.frame.bit_rate_switch ? 1 : 0,
                    e.frame.fd && e.esi ? 1 : 0, hex_data(e.frame).c_str());
    }
    EXPECT_EQ(line, want) << "frame " << i;
    if (e.esi) ++esi_frames;
    ++i;
  }
  EXPECT_EQ(i, sc.frames.size());
  EXPECT_GE(esi_frames, 1u) << "the scenario should log at least one frame with ESI";
  std::filesystem::remove(script);
  std::filesystem::remove(sc.path);
}

TEST(SimCanCandumpTools, PythonCanReadsTheLog) {
  check_python_reader(false, false);
}
TEST(SimCanCandumpTools, PythonCanReadsTheLogWithFdfFlagAndErrorFrames) {
  check_python_reader(true, true);
}

// log2asc prints, per frame, relative seconds with 6 decimals, then for classic frames
// "<channel> <id>[x] Rx d <dlc> <bytes...>" and for FD frames
// "CANFD <channel> Rx <id>[x] <brs> <esi> <dlc> <length> <bytes...> ...".
void check_log2asc(bool fdf_flag, bool error_frames) {
  const std::string tool = LTP_LOG2ASC;
  if (tool.empty()) GTEST_SKIP() << "log2asc (Debian can-utils) was not found at configure time";
  const Scenario sc = write_scenario(fdf_flag ? "asc_fdf" : "asc", fdf_flag, error_frames);
  const std::string out = run("'" + tool + "' -I '" + sc.path.string() + "' vcan0");
  std::istringstream lines(out);
  std::string line;
  std::size_t i = 0;
  while (std::getline(lines, line)) {
    std::istringstream tok(line);
    std::string first;
    tok >> first;
    if (first.empty() || first.find('.') == std::string::npos ||
        !std::isdigit(static_cast<unsigned char>(first[0]))) {
      continue;  // header lines
    }
    ASSERT_LT(i, sc.frames.size()) << "extra line: " << line;
    const Expected& e = sc.frames[i];
    // Relative time in microseconds, against the first frame.
    const std::size_t dot = first.find('.');
    const uint64_t rel_us =
        std::stoull(first.substr(0, dot)) * 1'000'000 + std::stoull(first.substr(dot + 1));
    EXPECT_EQ(rel_us, e.time_us - sc.frames[0].time_us) << line;
    std::string id_text;
    std::vector<std::string> bytes;
    std::string second;
    tok >> second;
    if (e.error_frame) {
      std::string what;
      tok >> what;
      EXPECT_EQ(second + " " + what, "1 ErrorFrame") << line;
      ++i;
      continue;
    }
    bool fd = false;
    int brs = 0;
    int esi = 0;
    int length = 0;
    if (second == "CANFD") {
      fd = true;
      std::string channel, dir, dlc;
      tok >> channel >> dir >> id_text >> brs >> esi >> dlc >> length;
      EXPECT_EQ(channel, "1");
      EXPECT_EQ(dir, "Rx");
    } else {
      std::string dir, d;
      tok >> id_text >> dir >> d >> length;
      EXPECT_EQ(second, "1");
    }
    for (int b = 0; b < length; ++b) {
      std::string byte;
      tok >> byte;
      bytes.push_back(byte);
    }
    const bool extended = !id_text.empty() && id_text.back() == 'x';
    if (extended) id_text.pop_back();
    EXPECT_EQ(std::stoul(id_text, nullptr, 16), e.frame.id) << line;
    EXPECT_EQ(extended, e.frame.extended) << line;
    EXPECT_EQ(fd, e.frame.fd) << line;
    if (fd) {
      EXPECT_EQ(brs, e.frame.bit_rate_switch ? 1 : 0) << line;
      EXPECT_EQ(esi, e.esi ? 1 : 0) << line;
    }
    ASSERT_EQ(length, e.frame.length) << line;
    std::string joined;
    for (const std::string& b : bytes) joined += b;
    EXPECT_EQ(joined, hex_data(e.frame)) << line;
    ++i;
  }
  EXPECT_EQ(i, sc.frames.size());
  std::filesystem::remove(sc.path);
}

TEST(SimCanCandumpTools, Log2ascReadsTheLog) {
  check_log2asc(false, false);
}
TEST(SimCanCandumpTools, Log2ascReadsTheLogWithFdfFlagAndErrorFrames) {
  check_log2asc(true, true);
}

}  // namespace
}  // namespace ltp::sim::can
