// Frames in the candump log format (`candump -l`), which can-utils (log2asc, canplayer) and
// python-can's CanutilsLogReader read:
//   (0000000001.000250) vcan0 123#11223344          classic, 3 hex digits standard identifier
//   (0000000001.000250) vcan0 12345678#DEAD         classic, 8 hex digits extended identifier
//   (0000000001.000400) vcan0 321##1112233          FD: '##', one flags nibble, then the data
// Flags nibble: BRS = 1, ESI = 2, and FDF = 4 in the form newer candump writes. Debian 12's
// can-utils 2020.11 (log2asc) and python3-can 4.1 read both forms; by default the writer omits
// FDF as can-utils 2020.11's own candump does (tests/sim/can/candump_tools_test.cpp checks both
// readers on both forms).
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <string>
#include <string_view>

#include "ltp/protocol/frame.hpp"
#include "ltp/sim/can/virtual_bus.hpp"

namespace ltp::sim::can {

struct CandumpOptions {
  std::string interface_name = "vcan0";
  uint64_t epoch_offset_ns = 0;  // added to bus time: the log's absolute time of bus time 0
  bool fdf_flag = false;         // write FDF (4) in the flags nibble of FD frames
  // Also log each error frame as SocketCAN reports a CRC error (candump -e):
  // CAN_ERR_FLAG | CAN_ERR_PROT | CAN_ERR_BUSERROR, data[3] = CAN_ERR_PROT_LOC_CRC_SEQ:
  //   (0000000001.000300) vcan0 20000088#0000000800000000
  bool log_error_frames = false;
};

// Longest line: "(" 10 "." 6 ") " iface " " 8 "##" 1 + 128 data digits + "\n".
inline constexpr std::size_t kCandumpLineMax = 32 + 16 + 8 + 3 + 128 + 2;

// Writes one line (with '\n') into out, returns its length, or 0 if out is too small or the
// interface name is empty, longer than 15 characters or contains a blank. Timestamps are
// truncated to microseconds, as candump prints them.
std::size_t format_candump_line(char* out, std::size_t capacity, uint64_t time_ns,
                                const CanFrame& frame, bool error_state_indicator,
                                const CandumpOptions& options);

// The error-frame line above, stamped at time_ns; same return convention.
std::size_t format_candump_error_line(char* out, std::size_t capacity, uint64_t time_ns,
                                      const CandumpOptions& options);

// Appends every frame the bus transmits without error, stamped with its end of frame (what a
// listen-only candump on the bus would record), to a file; error frames (at the time the
// error is signalled) only with CandumpOptions::log_error_frames.
class CandumpLogWriter {
 public:
  // Throws std::runtime_error naming the path if the file cannot be opened, and
  // std::invalid_argument for a bad interface name.
  CandumpLogWriter(const std::string& path, CandumpOptions options = {});
  ~CandumpLogWriter();
  CandumpLogWriter(const CandumpLogWriter&) = delete;
  CandumpLogWriter& operator=(const CandumpLogWriter&) = delete;

  // Subscribe to a bus; the writer must outlive the bus's use of it.
  void attach_to(VirtualBus& bus);
  void write(uint64_t time_ns, const CanFrame& frame, bool error_state_indicator);
  void write_error_frame(uint64_t time_ns);
  void flush();
  uint64_t lines_written() const { return lines_; }
  bool write_failed() const { return failed_; }

 private:
  std::FILE* file_ = nullptr;
  CandumpOptions options_;
  std::string path_;
  uint64_t lines_ = 0;
  bool failed_ = false;
};

}  // namespace ltp::sim::can
