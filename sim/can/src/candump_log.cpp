#include "ltp/sim/can/candump_log.hpp"

#include <cerrno>
#include <cstring>
#include <stdexcept>

namespace ltp::sim::can {
namespace {

constexpr char kHex[] = "0123456789ABCDEF";

bool valid_interface(std::string_view name) {
  if (name.empty() || name.size() > 15) return false;  // IFNAMSIZ - 1
  for (char c : name) {
    if (c == ' ' || c == '\t' || c == '\n' || c == '(' || c == ')' || c == '#') return false;
  }
  return true;
}

}  // namespace

std::size_t format_candump_line(char* out, std::size_t capacity, uint64_t time_ns,
                                const CanFrame& frame, bool error_state_indicator,
                                const CandumpOptions& options) {
  if (!valid_interface(options.interface_name) || !protocol::is_well_formed(frame)) return 0;
  const uint64_t t_us = (time_ns + options.epoch_offset_ns) / 1000;
  char head[64];
  const int head_len = std::snprintf(head, sizeof head, "(%010llu.%06llu) ",
                                     static_cast<unsigned long long>(t_us / 1'000'000),
                                     static_cast<unsigned long long>(t_us % 1'000'000));
  if (head_len <= 0) return 0;
  const std::size_t need = static_cast<std::size_t>(head_len) + options.interface_name.size() + 1 +
                           8 + 3 + 2u * frame.length + 2;
  if (capacity < need) return 0;
  std::size_t n = 0;
  std::memcpy(out, head, static_cast<std::size_t>(head_len));
  n += static_cast<std::size_t>(head_len);
  std::memcpy(out + n, options.interface_name.data(), options.interface_name.size());
  n += options.interface_name.size();
  out[n++] = ' ';
  const int digits = frame.extended ? 8 : 3;
  for (int i = digits - 1; i >= 0; --i) out[n++] = kHex[(frame.id >> (4 * i)) & 0xFu];
  out[n++] = '#';
  if (frame.fd) {
    out[n++] = '#';
    unsigned flags = 0;
    if (frame.bit_rate_switch) flags |= 1u;
    if (error_state_indicator) flags |= 2u;
    if (options.fdf_flag) flags |= 4u;
    out[n++] = kHex[flags];
  }
  for (uint8_t i = 0; i < frame.length; ++i) {
    out[n++] = kHex[frame.data[i] >> 4];
    out[n++] = kHex[frame.data[i] & 0xFu];
  }
  out[n++] = '\n';
  return n;
}

std::size_t format_candump_error_line(char* out, std::size_t capacity, uint64_t time_ns,
                                      const CandumpOptions& options) {
  if (!valid_interface(options.interface_name)) return 0;
  const uint64_t t_us = (time_ns + options.epoch_offset_ns) / 1000;
  const int n = std::snprintf(out, capacity, "(%010llu.%06llu) %s 20000088#0000000800000000\n",
                              static_cast<unsigned long long>(t_us / 1'000'000),
                              static_cast<unsigned long long>(t_us % 1'000'000),
                              options.interface_name.c_str());
  if (n <= 0 || static_cast<std::size_t>(n) >= capacity) return 0;
  return static_cast<std::size_t>(n);
}

CandumpLogWriter::CandumpLogWriter(const std::string& path, CandumpOptions options)
    : options_(std::move(options)), path_(path) {
  if (!valid_interface(options_.interface_name)) {
    throw std::invalid_argument("candump log '" + path + "': interface_name '" +
                                options_.interface_name +
                                "' must be 1..15 characters without blanks, '(', ')' or '#'");
  }
  file_ = std::fopen(path.c_str(), "w");
  if (file_ == nullptr) {
    throw std::runtime_error("candump log '" + path +
                             "': cannot open for writing: " + std::strerror(errno));
  }
}

CandumpLogWriter::~CandumpLogWriter() {
  if (file_ != nullptr) std::fclose(file_);
}

void CandumpLogWriter::attach_to(VirtualBus& bus) {
  bus.add_observer([this](const BusEvent& event) {
    if (event.kind == BusEventKind::frame && event.frame != nullptr) {
      write(event.time_ns, *event.frame, event.error_passive);
    } else if (event.kind == BusEventKind::error_frame && options_.log_error_frames) {
      write_error_frame(event.time_ns);
    }
  });
}

void CandumpLogWriter::write(uint64_t time_ns, const CanFrame& frame, bool error_state_indicator) {
  char line[kCandumpLineMax + 32];
  const std::size_t n =
      format_candump_line(line, sizeof line, time_ns, frame, error_state_indicator, options_);
  if (n == 0 || std::fwrite(line, 1, n, file_) != n) {
    failed_ = true;
    return;
  }
  ++lines_;
}

void CandumpLogWriter::write_error_frame(uint64_t time_ns) {
  char line[kCandumpLineMax + 32];
  const std::size_t n = format_candump_error_line(line, sizeof line, time_ns, options_);
  if (n == 0 || std::fwrite(line, 1, n, file_) != n) {
    failed_ = true;
    return;
  }
  ++lines_;
}

void CandumpLogWriter::flush() {
  if (std::fflush(file_) != 0) failed_ = true;
}

}  // namespace ltp::sim::can
