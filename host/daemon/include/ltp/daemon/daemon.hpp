// The daemon's logic without its process: one cycle (drain the bus, run the arm's cycle, send,
// record), the control requests (status, mode, rearm, admittance, teach, save, list, replay,
// identify, stop, export, shutdown) and the demonstration folder. ltpd (host/apps/ltpd) wraps it in the
// deadline loop, the SocketCAN port and the control socket; tests drive it directly.
//
// Demonstrations live in one folder: a teach session records into "unsaved.ltpdemo" (replaced
// by the next session), `save NAME` renames it to NAME.ltpdemo. After a crash (kill -9) the
// unsaved file is still there, readable up to its last flush, and can still be saved.
//
// `identify friction JOINT --range MIN MAX ...` and `identify gravity ...`
// (docs/identification.md) run one joint's friction experiment (ltp/identify/friction_plan.hpp)
// or the payload's sweeps through postures (gravity_plan.hpp) from hold as a replay, the boards
// on their designed block, recording every cycle into "identification.ltpdemo" with the plan's
// time; it ends at the plan's end (the arm holds), at `stop`, at a safe stop, or when a joint's
// estimate (a held one's, for friction) says a hand is on the arm. The client fits it.
//
// Control requests start between cycles in the cycle's thread, which alone touches the arm and
// the recording writer. The quick ones (status, mode, rearm, admittance, teach, stop, shutdown)
// are answered there at once. Those that work on demonstration files (save, list, export,
// replay's read and planning) take as long as their files, so after their checks of the
// daemon's state they go to a worker thread (file_worker.hpp) and are answered by a later
// collect(); a replay's plan comes back to the cycle thread, which hands it to the arm after
// checking again that it may. A `teach start`, which truncates "unsaved", waits while a file
// request that reads or renames "unsaved" is pending (so a save never renames, and a list or
// export never reads, the next session's file).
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
  virtual bool receive(protocol::CanFrame& frame) = 0;     // false: nothing more this cycle
  virtual bool send(const protocol::CanFrame& frame) = 0;  // false: dropped (queue full)
  virtual std::string describe() const = 0;                // counters for `status`, one line
};

struct DaemonSettings {
  std::filesystem::path demo_dir = ".";
  // Where `export` writes its CSV files, by name only (empty: demo_dir). ltpd writes nowhere
  // else: no path, no symbolic link followed, no file replaced unless asked (--overwrite).
  std::filesystem::path export_dir;
  double rate_hz = 1000;
  double waypoint_tolerance_rad = 0.001;   // replay: max deviation of the waypoints' path
  double start_tolerance_rad = 0.02;       // replay refuses farther than this from the start
  double approach_speed_fraction = 0.1;    // --approach: moves there at this share of the limits
  int max_frames_drained_per_cycle = 512;  // bounds one cycle's receive work
  teach::RecordingOptions recording{};     // flush interval 50 ms by default
  // Tests: called in the worker thread before each file request's work, with its request line
  // (to hold or slow the file work). Empty in ltpd.
  std::function<void(std::string_view request_line)> file_work_hook;
};

inline constexpr const char* kUnsavedName = "unsaved";
// Where `identify` records (replaced by the next identification); like "unsaved", not a name
// a demonstration can be saved under.
inline constexpr const char* kIdentificationName = "identification";

// Valid demonstration names: 1..64 of [A-Za-z0-9_.-], not starting with '.', not "unsaved"
// nor "identification".
bool valid_demo_name(std::string_view name);

class FileWorker;

class Daemon {
 public:
  using Log = std::function<void(const std::string&)>;
  using RequestId = uint64_t;  // the control server's ids (ControlServer::RequestId)
  using Answer = std::function<void(RequestId id, std::string response)>;

  // Throws std::invalid_argument for bad settings and when the folder does not exist. Starts
  // the worker thread, which inherits the caller's scheduling: construct the daemon before
  // switching the cycle thread to SCHED_FIFO, so that file work runs below the cycle.
  Daemon(ArmControl& arm, FrameIo& bus, DaemonSettings settings, Log log = {});
  ~Daemon();  // stops (joins) the worker, then closes a recording in progress
  Daemon(const Daemon&) = delete;
  Daemon& operator=(const Daemon&) = delete;

  // One host cycle at time_s (seconds of the daemon's monotonic time base).
  void cycle(double time_s);
  // Starts one control request line (cycle thread, between cycles): its complete response
  // (control_socket.hpp's form), or nullopt when the worker does it or it waits for the worker;
  // then collect() answers it under `id`. Never waits for file work.
  std::optional<std::string> submit(RequestId id, std::string_view request_line);
  // Cycle thread: answers the requests the worker has finished (handing a replay's plan to the
  // arm), then those that waited for them, in that order. Never blocks. Returns how many.
  int collect(const Answer& answer);
  // One request's complete response: submit(), then wait for the worker if it went there.
  // For callers without a control server (tests, scripts); it waits, so never in a cycle.
  std::string handle(std::string_view request_line);
  // Stops the worker: the file request running finishes, the queued ones are answered "ltpd is
  // shutting down" by the next collect(), later ones are refused so. Joins the thread.
  void stop_worker();
  // File requests handed to the worker and not answered, and teach starts waiting for them.
  std::size_t requests_pending() const;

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
  std::string cmd_params(const std::vector<std::string>& w);
  std::filesystem::path export_dir() const {
    return settings_.export_dir.empty() ? settings_.demo_dir : settings_.export_dir;
  }
  std::string cmd_teach(const std::vector<std::string>& w);
  std::string cmd_identify(const std::vector<std::string>& w);
  std::string cmd_identify_gravity(const std::vector<std::string>& w);
  // Both identifications from here: records into "identification" and hands the plan over.
  std::string start_identification(teach::ReplayPlan plan, std::vector<double> plan_knots_s,
                                   std::vector<double> replay_knots_s, int joint,
                                   double hand_threshold_nm, const std::string& what,
                                   const std::string& plan_line);
  // Cycle thread, after the sample was recorded: ends an identification that is over.
  void watch_identification();
  void end_identification(const std::string& outcome);
  std::string identification_status() const;
  std::string recording_refusal() const;
  std::optional<std::string> identification_refusal()
      const;  // why a request waits for the recording to end
  std::string cmd_stop();
  std::string stop_recording(const char* why);
  void log(const std::string& s) const;

  // The file requests' checks of the daemon's state (cycle thread): a refusal, or nullopt with
  // the job filled in for the worker.
  struct FileJob;
  std::optional<std::string> cmd_save(const std::vector<std::string>& w, FileJob& job);
  std::optional<std::string> cmd_export(const std::vector<std::string>& w, FileJob& job);
  std::optional<std::string> cmd_replay(const std::vector<std::string>& w, FileJob& job);
  std::string run_quick(const std::vector<std::string>& w);
  std::optional<std::string> start_file_job(RequestId id, std::unique_ptr<FileJob> job);
  std::string finish_file_job(FileJob& job);
  std::string hand_over_replay(FileJob& job);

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
  const char* recording_name_ = kUnsavedName;  // what writer_ writes: a teach session or identify
  double record_start_s_ = 0;
  // The identification running or last run (its outcome stays for `status`).
  struct Identification {
    bool started = false;  // one has run since ltpd started
    bool gravity = false;  // the payload's experiment (every joint), else one joint's friction
    int joint = -1;        // friction: model index
    double duration_s = 0;
    double hand_threshold_nm = 0;
    bool running = false;
    std::string outcome;  // once over: "finished", or "stopped: why"
    int64_t samples = 0;
    // The plan's waypoint times and the replay's (the same unless the replay slowed a segment
    // for the limits): the recording's time is the plan's.
    std::vector<double> plan_knots_s, replay_knots_s;
    double plan_time_s(double replay_time_s) const;
    std::string subject() const {
      return gravity ? "the payload" : "joint " + std::to_string(joint + 1);
    }
  };
  Identification identification_;
  std::string recording_error_;
  bool was_safe_stop_ = false;
  std::string replay_name_;

  std::unique_ptr<FileWorker> worker_;
  int unsaved_users_ = 0;  // file requests pending that read or rename "unsaved"
  std::vector<std::pair<RequestId, std::string>> held_;         // teach starts waiting for them
  std::vector<std::pair<RequestId, std::string>> undelivered_;  // answers handle() took for others
  RequestId internal_ids_ = 0;
  uint64_t file_requests_done_ = 0;
  double file_work_longest_ms_ = 0;
};

}  // namespace ltp::daemon
