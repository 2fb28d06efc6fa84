// The daemon's logic without its process: one cycle (drain the bus, run the arm's cycle, send,
// record), the control requests (status, mode, rearm, admittance, teach, save, list, replay,
// stop, export, shutdown) and the demonstration folder. ltpd (host/apps/ltpd) wraps it in the
// deadline loop, the SocketCAN port and the control socket; tests drive it directly.
//
// Demonstrations live in one folder: a teach session records into "unsaved.ltpdemo" (replaced
// by the next session), `save NAME` renames it to NAME.ltpdemo. After a crash (kill -9) the
// unsaved file is still there, readable up to its last flush, and can still be saved.
//
// Control requests run between cycles in the cycle's thread. Most take microseconds; those that
// read a demonstration (replay, export, list) take as long as the file read (about 1 ms per
// 10 s of a 7-joint recording) and may cost a deadline, which the statistics then show.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "ltp/daemon/arm_control.hpp"
#include "ltp/daemon/cycle_clock.hpp"
#include "ltp/protocol/frame.hpp"
#include "ltp/teach/recording_file.hpp"
#include "ltp/teach/replay.hpp"

namespace ltp::daemon {

// The bus as the daemon sees it (the SocketCAN port in ltpd; an in-memory bus in tests).
class FrameIo {
 public:
  virtual ~FrameIo() = default;
  virtual bool receive(protocol::CanFrame& frame) = 0;  // false: nothing more this cycle
  virtual bool send(const protocol::CanFrame& frame) = 0;  // false: dropped (queue full)
  virtual std::string describe() const = 0;  // counters for `status`, one line
};

struct DaemonSettings {
  std::filesystem::path demo_dir = ".";
  double rate_hz = 1000;
  double waypoint_tolerance_rad = 0.001;  // replay: max deviation of the waypoints' path
  double start_tolerance_rad = 0.02;      // replay refuses farther than this from the start
  double approach_speed_fraction = 0.1;   // --approach: moves there at this share of the limits
  int max_frames_drained_per_cycle = 512; // bounds one cycle's receive work
  teach::RecordingOptions recording{};    // flush interval 50 ms by default
};

inline constexpr const char* kUnsavedName = "unsaved";

// Valid demonstration names: 1..64 of [A-Za-z0-9_.-], not starting with '.', not "unsaved".
bool valid_demo_name(std::string_view name);

class Daemon {
 public:
  using Log = std::function<void(const std::string&)>;

  // Throws std::invalid_argument for bad settings and when the folder does not exist.
  Daemon(ArmControl& arm, FrameIo& bus, DaemonSettings settings, Log log = {});
  ~Daemon();

  // One host cycle at time_s (seconds of the daemon's monotonic time base).
  void cycle(double time_s);
  // One control request line; returns the complete response (control_socket.hpp's form).
  std::string handle(std::string_view request_line);

  void set_cycle_statistics(const CycleStatistics& s) { stats_ = s; }
  bool shutdown_requested() const { return shutdown_; }
  bool recording() const { return writer_ != nullptr; }
  uint64_t frames_dropped() const { return frames_dropped_; }
  std::filesystem::path demo_path(std::string_view name) const;

 private:
  std::string cmd_status();
  std::string cmd_mode(const std::vector<std::string>& w);
  std::string cmd_rearm();
  std::string cmd_admittance(const std::vector<std::string>& w);
  std::string cmd_teach(const std::vector<std::string>& w);
  std::string cmd_save(const std::vector<std::string>& w);
  std::string cmd_list();
  std::string cmd_replay(const std::vector<std::string>& w);
  std::string cmd_stop();
  std::string cmd_export(const std::vector<std::string>& w);
  std::string stop_recording(const char* why);
  void log(const std::string& s) const;

  ArmControl& arm_;
  FrameIo& bus_;
  DaemonSettings settings_;
  Log log_;
  double time_s_ = 0;
  bool shutdown_ = false;
  uint64_t frames_dropped_ = 0;
  uint64_t frames_sent_ = 0;
  uint64_t frames_received_ = 0;
  CycleStatistics stats_{};

  std::unique_ptr<teach::RecordingWriter> writer_;
  double record_start_s_ = 0;
  std::string recording_error_;
  bool was_safe_stop_ = false;
  std::string replay_name_;
};

}  // namespace ltp::daemon
