#include "ltp/daemon/daemon.hpp"

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <limits>
#include <stdexcept>
#include <system_error>

#include <fcntl.h>

#include "ltp/daemon/control_socket.hpp"
#include "ltp/daemon/file_worker.hpp"
#include "ltp/identify/friction_plan.hpp"
#include "ltp/identify/gravity_plan.hpp"

namespace ltp::daemon {
namespace {

std::optional<double> parse_number(std::string_view s) {
  double v = 0;
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec != std::errc{} || end != s.data() + s.size() || !std::isfinite(v)) return std::nullopt;
  return v;
}

__attribute__((format(printf, 1, 2))) std::string format(const char* fmt, ...) {
  char buf[512];
  va_list ap;
  va_start(ap, fmt);
  const int n = std::vsnprintf(buf, sizeof buf, fmt, ap);
  va_end(ap);
  return std::string(buf,
                     static_cast<std::size_t>(std::clamp(n, 0, static_cast<int>(sizeof buf) - 1)));
}

const char* joint_mode_name(protocol::JointMode m) {
  switch (m) {
    case protocol::JointMode::off:
      return "off";
    case protocol::JointMode::passive_lead_through:
      return "passive";
    case protocol::JointMode::active_lead_through:
      return "active";
    case protocol::JointMode::position_hold:
      return "hold";
    case protocol::JointMode::trajectory_replay:
      return "replay";
    case protocol::JointMode::safe_stop:
      return "safe_stop";
  }
  return "?";
}

// Ids handle() gives its own requests: never one of a control server's (which count from 1).
constexpr uint64_t kInternalIdBit = uint64_t{1} << 63;

// Renames without ever replacing `to` (another process may create it between a check and a
// plain rename): renameat2(RENAME_NOREPLACE), or on a file system without it, check + rename.
std::error_code rename_no_replace(const std::filesystem::path& from,
                                  const std::filesystem::path& to) {
  if (::renameat2(AT_FDCWD, from.c_str(), AT_FDCWD, to.c_str(), RENAME_NOREPLACE) == 0) return {};
  const int err = errno;
  if (err != EINVAL && err != ENOSYS) return std::error_code(err, std::generic_category());
  std::error_code ec;
  if (std::filesystem::exists(to, ec)) return std::make_error_code(std::errc::file_exists);
  std::filesystem::rename(from, to, ec);
  return ec;
}

}  // namespace

// One file request as the worker sees it: what it needs, copied from the cycle thread's state
// when the request arrived, and what it produces, taken back by the cycle thread.
struct Daemon::FileJob final : WorkerJob {
  enum class Kind : uint8_t { save, list, export_csv, replay };
  Kind kind = Kind::list;
  RequestId id = 0;
  bool uses_unsaved = false;  // reads or renames "unsaved": a teach start waits for it
  std::string line;           // the request, for the test hook
  const std::function<void(std::string_view)>* hook = nullptr;
  std::filesystem::path dir;
  std::string name;  // save: the new name; export, replay: the demonstration
  std::string csv_path;
  bool overwrite = false;  // export: replace an existing CSV file
  // replay
  int joint_count = 0;
  teach::JointArray q_at_request{};
  teach::JointLimits limits{};
  teach::ReplayOptions options{};
  double tolerance_rad = 0;

  // Results. `response` is complete unless a replay's plan is ready for the cycle thread.
  std::string response;
  bool plan_ready = false;
  teach::ReplayPlan plan;
  std::size_t waypoints = 0;
  double plan_duration_s = 0, plan_stretch = 1;
  std::size_t plan_phases = 0;
  double work_ms = 0;

  std::filesystem::path path_of(std::string_view n) const {
    return dir / (std::string(n) + ".ltpdemo");
  }
  void run() override;  // never throws: a failure becomes the response
  void save();
  void list();
  void export_csv();
  void replay();
};

// A recorded position may lie this far beyond a joint's limit (the boards stop a joint that
// leaves its range; what they recorded on the way is no further out than this).
constexpr double kReplayLimitMarginRad = 0.01;

void Daemon::FileJob::run() {
  const auto started = std::chrono::steady_clock::now();
  try {
    if (hook && *hook) (*hook)(line);
    switch (kind) {
      case Kind::save:
        save();
        break;
      case Kind::list:
        list();
        break;
      case Kind::export_csv:
        export_csv();
        break;
      case Kind::replay:
        replay();
        break;
    }
  } catch (const std::exception& e) {
    plan_ready = false;
    response = response_error("failed", e.what());
  }
  work_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - started).count();
}

void Daemon::FileJob::save() {
  const auto from = path_of(kUnsavedName);
  const auto to = path_of(name);
  std::error_code ec;
  if (!std::filesystem::exists(from, ec)) {
    response = response_error("refused", "nothing to save: no teach session recorded");
    return;
  }
  if (std::filesystem::exists(to, ec)) {
    response = response_error("refused", "a demonstration called '" + name + "' exists");
    return;
  }
  teach::ReadReport report;
  (void)teach::read_demonstration(from, &report);  // refuse a file that is not one (throws)
  ec = rename_no_replace(from, to);
  if (ec == std::errc::file_exists) {
    response = response_error("refused", "a demonstration called '" + name + "' exists");
    return;
  }
  if (ec) {
    response = response_error(
        "failed", "cannot rename " + from.string() + " to " + to.string() + ": " + ec.message());
    return;
  }
  std::string note;
  if (report.damaged_spans > 0) {
    note = " (damaged: " + teach::describe_damage(report) + ")";
  } else if (report.dropped_bytes > 0) {
    note = format(" (%lld bytes of a torn tail not kept: %s)",
                  static_cast<long long>(report.dropped_bytes), report.dropped_reason.c_str());
  }
  response = response_ok(
      {}, format("saved '%s': %lld samples", name.c_str(), static_cast<long long>(report.records)) +
              note);
}

void Daemon::FileJob::list() {
  std::vector<std::filesystem::path> files;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    if (e.is_regular_file() && e.path().extension() == ".ltpdemo") files.push_back(e.path());
  }
  std::sort(files.begin(), files.end());
  std::string d;
  for (const auto& f : files) {
    const std::string n = f.stem().string();
    try {
      teach::ReadReport report;
      const teach::Demonstration demo = teach::read_demonstration(f, &report);
      const double duration =
          demo.samples.empty() ? 0.0 : demo.samples.back().time_s - demo.samples.front().time_s;
      d += format("%s joints %d samples %lld seconds %.3f robot %s%s", n.c_str(),
                  demo.info.joint_count, static_cast<long long>(report.records), duration,
                  demo.info.robot_name.c_str(),
                  n == kUnsavedName          ? " (not saved)"
                  : n == kIdentificationName ? " (the last identification; ltp identify keeps it)"
                                             : "");
      d += report.damaged_spans > 0 ? " damaged: " + teach::describe_damage(report) + "\n" : "\n";
    } catch (const teach::FileError& e) {
      d += n + " unreadable: " + e.what() + "\n";
    }
  }
  response = response_ok(d, format("%zu demonstrations", files.size()));
}

void Daemon::FileJob::export_csv() {
  const auto path = path_of(name);
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) {
    response = response_error("refused", "no demonstration called '" + name + "'");
    return;
  }
  teach::ReadReport report;
  const teach::Demonstration demo = teach::read_demonstration(path, &report);
  try {
    teach::export_csv(demo, csv_path, overwrite);
  } catch (const teach::FileError& e) {
    response = response_error("refused", e.what());
    return;
  }
  // (not format(): its 512-byte buffer would cut a long path)
  response = response_ok(
      {}, std::to_string(report.records) + " samples written to " + csv_path +
              (report.damaged() ? " (the file is damaged: " + teach::describe_damage(report) + ")"
                                : ""));
}

void Daemon::FileJob::replay() {
  const auto path = path_of(name);
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) {
    response = response_error("refused", "no demonstration called '" + name + "'");
    return;
  }
  teach::ReadReport report;
  const teach::Demonstration demo = teach::read_demonstration(path, &report);
  // The arm moves along what the file says: not along a file with holes, nor along positions
  // no joint can take.
  if (report.damaged_spans > 0) {
    response =
        response_error("refused", "'" + name + "' is damaged: " + teach::describe_damage(report) +
                                      "; not replaying it ('ltp export' shows what is left)");
    return;
  }
  for (std::size_t k = 0; k < demo.samples.size(); ++k) {
    const teach::Sample& s = demo.samples[k];
    for (int j = 0; j < demo.info.joint_count && j < teach::kMaxJoints; ++j) {
      const auto i = static_cast<std::size_t>(j);
      const double q = s.q_rad[i];
      const bool outside =
          limits.has_position_limits && (q < limits.position_min_rad[i] - kReplayLimitMarginRad ||
                                         q > limits.position_max_rad[i] + kReplayLimitMarginRad);
      if (!std::isfinite(q) || !std::isfinite(s.qd_rad_s[i]) || !std::isfinite(s.time_s) ||
          outside) {
        response = response_error(
            "refused",
            format("'%s' sample %zu: joint %d at %g rad (%g rad/s) is not a position of this arm "
                   "(limits %g..%g); not replaying it",
                   name.c_str(), k, j + 1, q, s.qd_rad_s[i],
                   limits.has_position_limits ? limits.position_min_rad[i]
                                              : -std::numeric_limits<double>::infinity(),
                   limits.has_position_limits ? limits.position_max_rad[i]
                                              : std::numeric_limits<double>::infinity()));
        return;
      }
    }
  }
  if (demo.info.joint_count != joint_count) {
    response = response_error("refused", format("'%s' has %d joints, the arm %d", name.c_str(),
                                                demo.info.joint_count, joint_count));
    return;
  }
  if (demo.samples.size() < 2) {
    response = response_error("refused", "'" + name + "' has fewer than two samples");
    return;
  }
  const auto points = teach::reduce_to_waypoints(demo, tolerance_rad);
  try {
    plan = teach::plan_replay(q_at_request, points, limits, options);
  } catch (const teach::ReplayError& e) {
    response = response_error(
        "refused", std::string(e.what()) +
                       (options.approach_first ? "" : " (--approach moves there slowly first)"));
    return;
  }
  waypoints = points.size();
  plan_duration_s = plan.duration_s();
  plan_phases = plan.phases.size();
  plan_stretch = plan.phases.back().limit_stretch();
  plan_ready = true;
}

bool valid_demo_name(std::string_view name) {
  if (name.empty() || name.size() > 64 || name.front() == '.' || name == kUnsavedName ||
      name == kIdentificationName)
    return false;
  return std::all_of(name.begin(), name.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' ||
           c == '-' || c == '.';
  });
}

Daemon::Daemon(ArmControl& arm, FrameIo& bus, DaemonSettings settings, Log log)
    : arm_(arm), bus_(bus), settings_(std::move(settings)), log_(std::move(log)) {
  if (!(settings_.rate_hz > 0)) throw std::invalid_argument("rate_hz must be positive");
  if (!(settings_.waypoint_tolerance_rad > 0))
    throw std::invalid_argument("waypoint_tolerance_rad must be positive");
  if (!(settings_.start_tolerance_rad > 0))
    throw std::invalid_argument("start_tolerance_rad must be positive");
  if (!(settings_.approach_speed_fraction > 0 && settings_.approach_speed_fraction <= 1)) {
    throw std::invalid_argument("approach_speed_fraction must be in (0, 1]");
  }
  if (settings_.max_frames_drained_per_cycle < 1)
    throw std::invalid_argument("max_frames_drained_per_cycle must be >= 1");
  std::error_code ec;
  if (!std::filesystem::is_directory(settings_.demo_dir, ec)) {
    throw std::invalid_argument("demonstration folder '" + settings_.demo_dir.string() +
                                "' does not exist");
  }
  // Room for every teach start that may wait (submit refuses more), reserved once.
  held_.reserve(FileWorker::kMaxJobs);
  worker_ = std::make_unique<FileWorker>();
}

Daemon::~Daemon() {
  worker_->stop();  // a file job still running finishes first; none reads this object
  if (writer_) {
    try {
      writer_->close();
    } catch (const std::exception&) {
    }
  }
}

void Daemon::log(const std::string& s) const {
  if (log_) log_(s);
}

std::filesystem::path Daemon::demo_path(std::string_view name) const {
  return settings_.demo_dir / (std::string(name) + ".ltpdemo");
}

void Daemon::cycle(double time_s) {
  time_s_ = time_s;
  // 1. Everything that arrived since the last cycle; the arm keeps the newest state per joint.
  protocol::CanFrame frame;
  for (int i = 0; i < settings_.max_frames_drained_per_cycle && bus_.receive(frame); ++i) {
    arm_.receive(frame);
    ++frames_received_;
  }
  // 2. The arm's cycle, 3. its frames.
  protocol::CanFrame out[kMaxFramesPerCycle];
  const std::size_t n = arm_.cycle(time_s, out);
  for (std::size_t i = 0; i < n; ++i) {
    if (bus_.send(out[i])) {
      ++frames_sent_;
    } else {
      ++frames_dropped_;
    }
  }
  for (const std::string& line : arm_.take_log_lines()) log(line);
  const ArmView& v = arm_.view();
  if (v.safe_stop && !was_safe_stop_) {
    std::string why = "arm entered safe stop";
    if (v.first_implausible_joint >= 0) {
      why += format(
          ": joint %d (CAN node %d) sent an implausible state: %s (%.4g); nothing was computed "
          "from it",
          v.first_implausible_joint + 1,
          v.joints[static_cast<std::size_t>(v.first_implausible_joint)].can_node_id,
          v.first_implausible_reason, v.first_implausible_value);
    } else if (v.first_missing_joint >= 0) {
      why += format(": joint %d (CAN node %d) stopped answering", v.first_missing_joint + 1,
                    v.joints[static_cast<std::size_t>(v.first_missing_joint)].can_node_id);
    } else if (v.first_stopped_joint >= 0) {
      why += format(": joint %d stopped by itself (fault, watchdog or reset)",
                    v.first_stopped_joint + 1);
    }
    log(why + "; 'ltp rearm' once it answers again");
    if (identification_.running) end_identification("stopped: " + why);
    if (writer_) log(stop_recording("safe stop"));
  }
  was_safe_stop_ = v.safe_stop;
  // 4. The demonstration, at the host rate.
  if (writer_) {
    teach::Sample s;
    // An identification records the plan's time (the replay's, mapped back through the knots):
    // what the client reads the samples against.
    s.time_s = recording_name_ == kIdentificationName ? identification_.plan_time_s(v.replay_time_s)
                                                      : time_s - record_start_s_;
    for (int j = 0; j < v.joint_count; ++j) {
      const auto& jv = v.joints[static_cast<std::size_t>(j)];
      s.q_rad[static_cast<std::size_t>(j)] = jv.q_rad;
      s.qd_rad_s[static_cast<std::size_t>(j)] = jv.qd_rad_s;
      s.tau_ext_nm[static_cast<std::size_t>(j)] = jv.tau_ext_nm;
    }
    s.wrench = v.wrench;
    try {
      writer_->append(s);
    } catch (const teach::FileError& e) {
      // A full disk (or any failed write) ends the recording, not the session: the arm keeps its
      // mode, and what reached the file before the failed write stays readable ("unsaved";
      // the reader drops a torn last record).
      recording_error_ = std::string(e.what()) +
                         "; the samples written before it are in 'unsaved' ('ltp save NAME')";
      writer_.reset();
      log("recording stopped: " + recording_error_);
    }
  }
  if (identification_.running) watch_identification();
}

std::optional<std::string> Daemon::submit(RequestId id, std::string_view request_line) {
  const std::vector<std::string> w = split_words(request_line);
  if (w.empty()) return response_error("usage", "empty request");
  const std::string& c = w[0];
  try {
    if (c == "save" || c == "list" || c == "export" || c == "replay") {
      auto job = std::make_unique<FileJob>();
      job->line = std::string(request_line);
      std::optional<std::string> refusal;
      if (c == "save") {
        refusal = cmd_save(w, *job);
      } else if (c == "list") {
        if (w.size() != 1) return response_error("usage", "list takes no arguments");
        job->kind = FileJob::Kind::list;
        job->uses_unsaved = true;  // reads it too
      } else if (c == "export") {
        refusal = cmd_export(w, *job);
      } else {
        refusal = cmd_replay(w, *job);
      }
      if (refusal) return refusal;
      return start_file_job(id, std::move(job));
    }
    // A new session truncates "unsaved": not while a file request reads or renames it.
    if (c == "teach" && w.size() == 2 && w[1] == "start" &&
        (unsaved_users_ > 0 || !held_.empty())) {
      if (held_.size() >= FileWorker::kMaxJobs)
        return response_error("failed", "too many requests waiting; try again");
      held_.emplace_back(id, std::string(request_line));
      return std::nullopt;
    }
    return run_quick(w);
  } catch (const std::exception& e) {
    return response_error("failed", e.what());
  }
}

std::string Daemon::run_quick(const std::vector<std::string>& w) {
  if (w.empty()) return response_error("usage", "empty request");
  const std::string& c = w[0];
  try {
    if (c == "status")
      return w.size() == 1 ? cmd_status() : response_error("usage", "status takes no arguments");
    if (c == "mode") return cmd_mode(w);
    if (c == "rearm")
      return w.size() == 1 ? cmd_rearm() : response_error("usage", "rearm takes no arguments");
    if (c == "admittance") return cmd_admittance(w);
    if (c == "params") return cmd_params(w);
    if (c == "teach") return cmd_teach(w);
    if (c == "identify") return cmd_identify(w);
    if (c == "stop")
      return w.size() == 1 ? cmd_stop() : response_error("usage", "stop takes no arguments");
    if (c == "shutdown") {
      shutdown_ = true;
      return response_ok({}, "shutting down");
    }
  } catch (const std::exception& e) {
    return response_error("failed", e.what());
  }
  return response_error("usage", "unknown request '" + c + "'");
}

std::optional<std::string> Daemon::start_file_job(RequestId id, std::unique_ptr<FileJob> job) {
  job->id = id;
  job->dir = settings_.demo_dir;
  job->hook = &settings_.file_work_hook;
  const bool uses_unsaved = job->uses_unsaved;
  if (worker_->submit(std::move(job))) {  // given back: not taken
    if (worker_->stopped()) return response_error("failed", "ltpd is shutting down");
    return response_error("failed", "too many file requests pending; try again");
  }
  if (uses_unsaved) ++unsaved_users_;
  return std::nullopt;
}

int Daemon::collect(const Answer& answer) {
  int answered = 0;
  if (!undelivered_.empty()) {
    auto pending = std::move(undelivered_);
    undelivered_.clear();
    for (auto& [id, response] : pending) {
      answer(id, std::move(response));
      ++answered;
    }
  }
  while (std::unique_ptr<WorkerJob> done = worker_->take_done()) {
    auto& job = static_cast<FileJob&>(*done);
    if (job.uses_unsaved) --unsaved_users_;
    std::string response =
        job.cancelled ? response_error("failed", "ltpd is shutting down; the request did not run")
                      : finish_file_job(job);
    answer(job.id, std::move(response));
    ++answered;
  }
  if (unsaved_users_ == 0 && !held_.empty()) {
    // In the order they came; each runs now as it would have then (state permitting). Not
    // after shutdown began: a save the shutdown cancelled left "unsaved" to keep.
    const bool stopping = worker_->stopped();
    for (std::size_t i = 0; i < held_.size(); ++i) {
      answer(held_[i].first,
             stopping ? response_error("failed", "ltpd is shutting down; the request did not run")
                      : run_quick(split_words(held_[i].second)));
      ++answered;
    }
    held_.clear();
  }
  return answered;
}

std::string Daemon::finish_file_job(FileJob& job) {
  ++file_requests_done_;
  file_work_longest_ms_ = std::max(file_work_longest_ms_, job.work_ms);
  if (job.kind == FileJob::Kind::replay && job.plan_ready) {
    try {
      return hand_over_replay(job);
    } catch (const std::exception& e) {
      return response_error("failed", e.what());
    }
  }
  return std::move(job.response);
}

// The plan was made from the arm's state when the request came; the arm may have changed since.
// It starts only if it still may: the same checks as at the request, and the arm still within
// the start tolerance of the plan's first point (with --approach: where the arm was).
std::string Daemon::hand_over_replay(FileJob& job) {
  if (writer_)
    return response_error("refused", "a teach session started while the replay was planned");
  const ArmView& v = arm_.view();
  if (v.safe_stop)
    return response_error(
        "refused", "the arm entered safe stop while the replay was planned; 'ltp rearm' first");
  const teach::JointArray start = job.plan.phases.front().sample(0).q_rad;
  for (int j = 0; j < v.joint_count; ++j) {
    const auto& jv = v.joints[static_cast<std::size_t>(j)];
    if (!jv.seen || jv.missing)
      return response_error("refused", format("joint %d does not answer", j + 1));
    const double off_rad = std::abs(jv.q_rad - start[static_cast<std::size_t>(j)]);
    if (off_rad > settings_.start_tolerance_rad) {
      return response_error(
          "refused", format("joint %d moved while the replay was planned: %.4f rad from its start "
                            "(tolerance %.4f); ask again",
                            j + 1, off_rad, settings_.start_tolerance_rad));
    }
  }
  const std::string why = arm_.start_replay(std::move(job.plan));
  if (!why.empty()) return response_error("refused", why);
  replay_name_ = job.name;
  return response_ok(
      {}, format("replaying '%s': %zu waypoints, %.3f s%s, limit stretch %.3f", job.name.c_str(),
                 job.waypoints, job.plan_duration_s,
                 job.plan_phases > 1 ? " including the approach" : "", job.plan_stretch));
}

std::string Daemon::handle(std::string_view request_line) {
  const RequestId id = kInternalIdBit | ++internal_ids_;
  if (auto response = submit(id, request_line)) return std::move(*response);
  std::optional<std::string> mine;
  for (;;) {
    collect([&](RequestId got, std::string response) {
      if (got == id) {
        mine = std::move(response);
      } else {
        undelivered_.emplace_back(got, std::move(response));
      }
    });
    if (mine) return std::move(*mine);
    (void)worker_->wait_done(100);
  }
}

void Daemon::stop_worker() {
  worker_->stop();
}

std::size_t Daemon::requests_pending() const {
  return worker_->in_flight() + held_.size();
}

std::string Daemon::cmd_status() {
  const ArmView& v = arm_.view();
  std::string d;
  d += format("robot %s joints %d rate_hz %.1f\n", arm_.robot_name().c_str(), v.joint_count,
              settings_.rate_hz);
  d += format("mode %s requested %s confirmed %s\n", to_string(v.mode), to_string(v.requested_mode),
              v.mode_confirmed ? "yes" : "no");
  if (v.safe_stop) {
    std::string why = "safe_stop yes";
    if (v.first_missing_joint >= 0) why += format(" missing_joint %d", v.first_missing_joint + 1);
    if (v.first_implausible_joint >= 0)
      why += format(" implausible_joint %d", v.first_implausible_joint + 1);
    if (v.first_stopped_joint >= 0) why += format(" stopped_joint %d", v.first_stopped_joint + 1);
    d += why + " (ltp rearm)\n";
  } else {
    d += "safe_stop no\n";
  }
  for (int j = 0; j < v.joint_count; ++j) {
    const auto& jv = v.joints[static_cast<std::size_t>(j)];
    d +=
        format("joint %d node %d %s q_rad %.5f qd_rad_s %.5f tau_ext_nm %.4f mode %s%s states %u\n",
               j + 1, jv.can_node_id, !jv.seen ? "never_seen" : (jv.missing ? "missing" : "ok"),
               jv.q_rad, jv.qd_rad_s, jv.tau_ext_nm, joint_mode_name(jv.mode),
               jv.fault ? " fault" : "", jv.states_received);
  }
  if (writer_ && recording_name_ == kUnsavedName) {
    d += format("teach recording samples %lld seconds %.3f\n",
                static_cast<long long>(writer_->samples_written()), time_s_ - record_start_s_);
  } else if (!recording_error_.empty()) {
    d += "teach stopped_by_error " + recording_error_ + "\n";
  } else {
    d += "teach idle\n";
  }
  d += identification_status();
  if (v.mode == HostMode::active) {
    d += format("grip_damping factor %.2f ringing %.2f\n", v.grip_damping_factor,
                v.grip_ringing_ratio);
  }
  if (v.mode == HostMode::replay) {
    d += format("replay %s t_s %.3f of %.3f%s\n", replay_name_.c_str(), v.replay_time_s,
                v.replay_duration_s, v.replay_finished ? " finished" : "");
  }
  d += format("cycles %llu deadline_misses %llu\n", static_cast<unsigned long long>(stats_.cycles),
              static_cast<unsigned long long>(stats_.deadline_misses));
  d += format("latency_us min %.1f mean %.1f max %.1f p99 %.1f\n", stats_.latency_min_us,
              stats_.latency_mean_us, stats_.latency_max_us, stats_.latency_p99_us);
  d += format("work_us mean %.1f max %.1f p99 %.1f\n", stats_.work_mean_us, stats_.work_max_us,
              stats_.work_p99_us);
  d += format("file_requests pending %zu done %llu longest_ms %.1f\n", requests_pending(),
              static_cast<unsigned long long>(file_requests_done_), file_work_longest_ms_);
  d += format("frames received %llu sent %llu dropped %llu decode_errors %llu\n",
              static_cast<unsigned long long>(frames_received_),
              static_cast<unsigned long long>(frames_sent_),
              static_cast<unsigned long long>(frames_dropped_),
              static_cast<unsigned long long>(v.decode_errors));
  if (v.wire_clipped_total > 0) {
    d += format(
        "wire_clipped %llu first joint %d %s (a host value beyond its CAN signal's range, "
        "saturated)\n",
        static_cast<unsigned long long>(v.wire_clipped_total), v.first_clipped_joint + 1,
        v.first_clipped_signal);
  } else {
    d += "wire_clipped 0\n";
  }
  if (v.first_implausible_joint >= 0) {
    d +=
        format("implausible_states %llu first joint %d %s (%.4g)\n",
               static_cast<unsigned long long>(v.implausible_states), v.first_implausible_joint + 1,
               v.first_implausible_reason, v.first_implausible_value);
  } else {
    d += format("implausible_states %llu\n", static_cast<unsigned long long>(v.implausible_states));
  }
  if (v.boards_verified < 0) {
    d += "parameters not_managed\n";
  } else {
    d += format("parameters verified %d/%d failed %d\n", v.boards_verified, v.joint_count,
                v.boards_failed);
  }
  d += "bus " + bus_.describe();
  return response_ok(d);
}

std::string Daemon::cmd_mode(const std::vector<std::string>& w) {
  if (w.size() != 2) return response_error("usage", "mode passive|active|hold|off");
  HostMode m;
  if (w[1] == "passive")
    m = HostMode::passive;
  else if (w[1] == "active")
    m = HostMode::active;
  else if (w[1] == "hold")
    m = HostMode::hold;
  else if (w[1] == "off")
    m = HostMode::off;
  else
    return response_error("usage", "unknown mode '" + w[1] + "' (passive, active, hold, off)");
  if (arm_.view().safe_stop && m != HostMode::off) {
    return response_error("refused", "the arm is in safe stop; 'ltp rearm' first");
  }
  if (identification_.running) {
    return response_error("refused",
                          identification_.subject() + " is being identified; 'ltp stop' ends it");
  }
  if (writer_ && (m == HostMode::hold || m == HostMode::off)) {
    return response_error("refused", "a teach session is recording; 'ltp teach stop' first");
  }
  const std::string why = arm_.request_mode(m);
  if (!why.empty()) return response_error("refused", why);
  return response_ok({}, std::string("mode ") + to_string(m));
}

std::string Daemon::cmd_rearm() {
  const ArmView& v = arm_.view();
  if (!v.safe_stop) return response_error("refused", "the arm is not in safe stop");
  for (int j = 0; j < v.joint_count; ++j) {
    if (v.joints[static_cast<std::size_t>(j)].missing) {
      return response_error("refused", format("joint %d still does not answer", j + 1));
    }
  }
  const std::string why = arm_.request_rearm();
  if (!why.empty()) return response_error("refused", why);
  return response_ok({}, "re-armed: holding the measured position, choose a mode");
}

std::string Daemon::cmd_params(const std::vector<std::string>& w) {
  if (w.size() == 1 || (w.size() == 2 && w[1] == "show"))
    return response_ok(arm_.board_parameters_report());
  if (w.size() == 2 && w[1] == "diff") return response_ok(arm_.board_parameters_diff());
  if (w[1] != "push" || w.size() > 3)
    return response_error("usage", "params [show | diff | push [JOINT]]");
  int joint = -1;
  if (w.size() == 3) {
    const auto j = parse_number(w[2]);
    if (!j || *j != static_cast<int>(*j) || *j < 1 || *j > arm_.joint_count()) {
      return response_error("usage", format("params push: '%s' is not a joint (1..%d)",
                                            w[2].c_str(), arm_.joint_count()));
    }
    joint = static_cast<int>(*j) - 1;
  }
  const ArmView& v = arm_.view();
  if (!v.safe_stop && v.mode != HostMode::off) {
    return response_error("refused",
                          "boards take parameters only in off or safe stop: 'ltp mode off' first");
  }
  const std::string why = arm_.push_board_parameters(joint);
  if (!why.empty()) return response_error("refused", why);
  return response_ok(
      {}, joint < 0 ? "checking every board's parameters ('ltp params' shows the outcome)"
                    : format("checking joint %d's parameters ('ltp params' shows the outcome)",
                             joint + 1));
}

std::string Daemon::cmd_admittance(const std::vector<std::string>& w) {
  if (w.size() == 1) {
    std::string d;
    for (const auto& [name, value] : arm_.admittance())
      d += format("%s %.6g\n", name.c_str(), value);
    return response_ok(d);
  }
  if (w.size() % 2 != 1) return response_error("usage", "admittance [NAME VALUE]...");
  std::vector<std::pair<std::string, double>> changes;
  for (std::size_t i = 1; i < w.size(); i += 2) {
    const auto value = parse_number(w[i + 1]);
    if (!value)
      return response_error("usage", "admittance " + w[i] + ": '" + w[i + 1] + "' is not a number");
    changes.emplace_back(w[i], *value);
  }
  const std::string why = arm_.set_admittance(changes);
  if (!why.empty()) return response_error("refused", why);
  return response_ok({}, "admittance changed (ramped in by the controller)");
}

std::string Daemon::stop_recording(const char* why) {
  const int64_t n = writer_->samples_written();
  std::string result;
  try {
    writer_->close();
    result =
        format("recording stopped (%s): %lld samples, %.3f s in %s", why, static_cast<long long>(n),
               time_s_ - record_start_s_, demo_path(recording_name_).c_str());
  } catch (const teach::FileError& e) {
    recording_error_ = e.what();
    result = std::string("recording stopped with an error: ") + e.what();
  }
  writer_.reset();
  return result;
}

std::string Daemon::cmd_teach(const std::vector<std::string>& w) {
  if (w.size() != 2 || (w[1] != "start" && w[1] != "stop"))
    return response_error("usage", "teach start|stop");
  if (w[1] == "stop") {
    if (!writer_ || recording_name_ != kUnsavedName)
      return response_error("refused", "no teach session is recording");
    const int64_t n = writer_->samples_written();
    const double duration_s = time_s_ - record_start_s_;
    recording_error_.clear();
    stop_recording("teach stop");
    if (!recording_error_.empty())
      return response_error("failed", "closing the recording: " + recording_error_);
    return response_ok({}, format("recorded %lld samples (%.3f s); 'ltp save NAME' keeps it",
                                  static_cast<long long>(n), duration_s));
  }
  if (identification_.running)
    return response_error("refused", "an identification is running; 'ltp stop' ends it");
  if (writer_) return response_error("refused", "a teach session is already recording");
  const ArmView& v = arm_.view();
  if (v.safe_stop) return response_error("refused", "the arm is in safe stop; 'ltp rearm' first");
  if (v.mode != HostMode::passive && v.mode != HostMode::active) {
    return response_error("refused", std::string("teaching needs lead-through (mode is ") +
                                         to_string(v.mode) +
                                         "): 'ltp mode passive' or 'ltp mode active' first");
  }
  teach::DemonstrationInfo info;
  info.joint_count = arm_.joint_count();
  info.rate_hz = settings_.rate_hz;
  info.start_unix_ns = std::chrono::duration_cast<std::chrono::nanoseconds>(
                           std::chrono::system_clock::now().time_since_epoch())
                           .count();
  info.robot_name = arm_.robot_name().substr(0, 27);
  teach::RecordingOptions options = settings_.recording;
  options.overwrite = true;  // "unsaved" is the scratch recording
  writer_ = std::make_unique<teach::RecordingWriter>(demo_path(kUnsavedName), info, options);
  recording_name_ = kUnsavedName;
  record_start_s_ = time_s_;
  recording_error_.clear();
  return response_ok({}, "recording into " + demo_path(kUnsavedName).string());
}

std::optional<std::string> Daemon::cmd_save(const std::vector<std::string>& w, FileJob& job) {
  if (w.size() != 2) return response_error("usage", "save NAME");
  if (!valid_demo_name(w[1])) {
    return response_error(
        "usage", "bad name '" + w[1] +
                     "' (1 to 64 of A-Z a-z 0-9 _ . -, not starting with '.', not 'unsaved')");
  }
  if (writer_) return recording_refusal();
  job.kind = FileJob::Kind::save;
  job.name = w[1];
  job.uses_unsaved = true;
  return std::nullopt;
}

std::optional<std::string> Daemon::cmd_replay(const std::vector<std::string>& w, FileJob& job) {
  if (w.size() < 2)
    return response_error("usage", "replay NAME [--speed F] [--tolerance RAD] [--approach]");
  teach::ReplayOptions options;
  options.start_tolerance_rad = settings_.start_tolerance_rad;
  options.approach_speed_fraction = settings_.approach_speed_fraction;
  double tolerance_rad = settings_.waypoint_tolerance_rad;
  for (std::size_t i = 2; i < w.size(); ++i) {
    if (w[i] == "--approach") {
      options.approach_first = true;
    } else if (w[i] == "--speed" && i + 1 < w.size()) {
      const auto f = parse_number(w[++i]);
      if (!f || !(*f > 0) || *f > 10)
        return response_error("usage", "--speed wants a factor in (0, 10]");
      options.speed_factor = *f;
    } else if (w[i] == "--tolerance" && i + 1 < w.size()) {
      // The waypoints' allowed deviation from the recorded path (the default: the daemon's
      // waypoint_tolerance_rad). A coarser one drops the hand's jitter from the path.
      const auto t = parse_number(w[++i]);
      if (!t || !(*t >= 0) || *t > 0.1)
        return response_error("usage", "--tolerance wants radians in [0, 0.1]");
      tolerance_rad = *t;
    } else {
      return response_error(
          "usage",
          "replay NAME [--speed F] [--tolerance RAD] [--approach]: unexpected '" + w[i] + "'");
    }
  }
  if (w[1] != kUnsavedName && !valid_demo_name(w[1]))
    return response_error("usage", "bad name '" + w[1] + "'");
  if (writer_) return recording_refusal();
  const ArmView& v = arm_.view();
  if (v.safe_stop) return response_error("refused", "the arm is in safe stop; 'ltp rearm' first");
  for (int j = 0; j < v.joint_count; ++j) {
    const auto& jv = v.joints[static_cast<std::size_t>(j)];
    if (!jv.seen || jv.missing)
      return response_error("refused", format("joint %d does not answer", j + 1));
  }
  job.kind = FileJob::Kind::replay;
  job.name = w[1];
  job.uses_unsaved = w[1] == kUnsavedName;
  job.joint_count = arm_.joint_count();
  for (int j = 0; j < v.joint_count; ++j)
    job.q_at_request[static_cast<std::size_t>(j)] = v.joints[static_cast<std::size_t>(j)].q_rad;
  job.limits = arm_.limits();
  job.options = options;
  job.tolerance_rad = tolerance_rad;
  return std::nullopt;
}

std::string Daemon::recording_refusal() const {
  if (identification_.running) {
    return response_error("refused",
                          identification_.subject() + " is being identified; 'ltp stop' ends it");
  }
  return response_error("refused", "a teach session is recording; 'ltp teach stop' first");
}

// ---- identify ------------------------------------------------------------------------------

namespace {
constexpr double kDefaultHandThresholdNm = 1.0;
// The identification range stays this far inside each soft limit (the boards stop a joint at
// its limit; the PD's tracking error must not reach it).
constexpr double kIdentificationLimitMarginRad = 0.02;
constexpr const char* kIdentifyUsage =
    "identify friction JOINT --range MIN_RAD MAX_RAD [--speeds N] [--min-speed RAD_S] "
    "[--max-speed RAD_S] [--hand-threshold NM]";
}  // namespace

// Why an identification may not start now (both experiments): a recording running, a safe
// stop, not holding (confirmed), a joint that does not answer; nullopt when it may.
std::optional<std::string> Daemon::identification_refusal() const {
  if (writer_) return recording_refusal();
  const ArmView& v = arm_.view();
  if (v.safe_stop) return response_error("refused", "the arm is in safe stop; 'ltp rearm' first");
  if (v.mode != HostMode::hold || !v.mode_confirmed) {
    return response_error(
        "refused", std::string("identification starts from hold (mode is ") + to_string(v.mode) +
                       (v.mode_confirmed ? "" : ", not confirmed") + "): 'ltp mode hold' first");
  }
  for (int i = 0; i < v.joint_count; ++i) {
    const auto& jv = v.joints[static_cast<std::size_t>(i)];
    if (!jv.seen || jv.missing)
      return response_error("refused", format("joint %d does not answer", i + 1));
  }
  return std::nullopt;
}

std::string Daemon::cmd_identify(const std::vector<std::string>& w) {
  if (w.size() >= 2 && w[1] == "gravity") return cmd_identify_gravity(w);
  if (w.size() < 3 || w[1] != "friction") return response_error("usage", kIdentifyUsage);
  const int n = arm_.joint_count();
  const auto joint_number = parse_number(w[2]);
  if (!joint_number || *joint_number != static_cast<int>(*joint_number) || *joint_number < 1 ||
      *joint_number > n) {
    return response_error("usage",
                          format("identify: '%s' is not a joint (1..%d)", w[2].c_str(), n));
  }
  const int j = static_cast<int>(*joint_number) - 1;
  identify::PlanRequest request;
  request.joint = j;
  double hand_threshold_nm = kDefaultHandThresholdNm;
  bool have_range = false;
  for (std::size_t i = 3; i < w.size(); ++i) {
    auto value = [&]() -> std::optional<double> {  // the option's number, finite
      if (i + 1 >= w.size()) return std::nullopt;
      const auto x = parse_number(w[++i]);
      return x && std::isfinite(*x) ? x : std::nullopt;
    };
    if (w[i] == "--range") {
      const auto lo = value();
      const auto hi = lo ? value() : std::nullopt;
      if (!lo || !hi || !(*lo < *hi))
        return response_error("usage", "--range wants two positions in radians, MIN < MAX");
      request.settings.range_min_rad = *lo;
      request.settings.range_max_rad = *hi;
      have_range = true;
    } else if (w[i] == "--speeds") {
      const auto k = value();
      if (!k || *k != static_cast<int>(*k) || *k < 2 || *k > 40)
        return response_error("usage", "--speeds wants a whole number in 2..40");
      request.settings.speeds = static_cast<int>(*k);
    } else if (w[i] == "--min-speed") {
      const auto x = value();
      if (!x || !(*x > 0)) return response_error("usage", "--min-speed wants rad/s > 0");
      request.settings.min_speed_rad_s = *x;
    } else if (w[i] == "--max-speed") {
      const auto x = value();
      if (!x || !(*x > 0)) return response_error("usage", "--max-speed wants rad/s > 0");
      request.settings.max_speed_rad_s = *x;
    } else if (w[i] == "--hand-threshold") {
      const auto x = value();
      if (!x || !(*x > 0)) return response_error("usage", "--hand-threshold wants Nm > 0");
      hand_threshold_nm = *x;
    } else {
      return response_error("usage", std::string(kIdentifyUsage) + ": unexpected '" + w[i] + "'");
    }
  }
  // The range is the user's confirmation of where the joint may go: never a default.
  if (!have_range) return response_error("usage", std::string(kIdentifyUsage) + ": no --range");
  if (auto refusal = identification_refusal()) return std::move(*refusal);
  const ArmView& v = arm_.view();
  const teach::JointLimits limits = arm_.limits();
  const auto ju = static_cast<std::size_t>(j);
  if (limits.has_position_limits) {
    const double lo = limits.position_min_rad[ju] + kIdentificationLimitMarginRad;
    const double hi = limits.position_max_rad[ju] - kIdentificationLimitMarginRad;
    if (request.settings.range_min_rad < lo || request.settings.range_max_rad > hi) {
      return response_error(
          "refused",
          format("joint %d: the range [%g, %g] rad leaves its limits [%g, %g] less %g rad", j + 1,
                 request.settings.range_min_rad, request.settings.range_max_rad,
                 limits.position_min_rad[ju], limits.position_max_rad[ju],
                 kIdentificationLimitMarginRad));
    }
  }
  request.start_rad = v.joints[ju].q_rad;
  request.velocity_limit_rad_s = limits.velocity_rad_s[ju];
  request.acceleration_limit_rad_s2 = limits.acceleration_rad_s2[ju];
  identify::JointPlan joint_plan;
  try {
    joint_plan = request.plan();
  } catch (const identify::IdentificationError& e) {
    return response_error("refused", e.what());
  }
  // Every joint held where it is, the identified one along its plan.
  std::vector<teach::Waypoint> waypoints(joint_plan.waypoint_times_s.size());
  for (std::size_t k = 0; k < waypoints.size(); ++k) {
    waypoints[k].time_s = joint_plan.waypoint_times_s[k];
    for (int i = 0; i < v.joint_count; ++i)
      waypoints[k].q_rad[static_cast<std::size_t>(i)] = v.joints[static_cast<std::size_t>(i)].q_rad;
    waypoints[k].q_rad[ju] = joint_plan.waypoint_positions_rad[k];
  }
  teach::ReplayPlan plan;
  try {
    plan.phases.emplace_back(waypoints, limits, 1.0);
  } catch (const teach::ReplayError& e) {
    return response_error("refused", format("joint %d: ", j + 1) + e.what());
  }
  // The replay may slow a segment that would pass the arm's limits; more than 1 % and the
  // plan's speeds are not what the joint runs: refused. Below, the recording maps the replay's
  // time back to the plan's through the knots (what the client reads the samples against).
  const teach::ReplayTrajectory& trajectory = plan.phases.back();
  if (trajectory.limit_stretch() > 1.01) {
    return response_error(
        "refused", format("joint %d: the plan exceeds the joint's limits (stretch %.3f); lower "
                          "--max-speed",
                          j + 1, trajectory.limit_stretch()));
  }
  std::vector<double> replay_knots_s(joint_plan.waypoint_times_s.size());
  for (std::size_t k = 0; k < replay_knots_s.size(); ++k)
    replay_knots_s[k] = trajectory.waypoint_time_s(k);
  const std::string what = format("joint %d: %zu moves", j + 1, joint_plan.moves.size());
  return start_identification(std::move(plan), joint_plan.waypoint_times_s,
                              std::move(replay_knots_s), j, hand_threshold_nm, what,
                              request.to_line());
}

namespace {
constexpr double kDefaultGravityHandThresholdNm = 3.0;
constexpr const char* kIdentifyGravityUsage =
    "identify gravity [--postures N] [--spread RAD] [--amplitude RAD] [--hand-threshold NM]";
}  // namespace

// The payload's experiment (ltp/identify/gravity_plan.hpp): every joint through the postures,
// swept up and down through each; the arm's limits bound the postures, the replay the speeds.
std::string Daemon::cmd_identify_gravity(const std::vector<std::string>& w) {
  identify::GravityPlanRequest request;
  double hand_threshold_nm = kDefaultGravityHandThresholdNm;
  for (std::size_t i = 2; i < w.size(); ++i) {
    auto value = [&]() -> std::optional<double> {
      if (i + 1 >= w.size()) return std::nullopt;
      return parse_number(w[++i]);
    };
    if (w[i] == "--postures") {
      const auto k = value();
      if (!k || *k != static_cast<int>(*k) || *k < 2 || *k > 64)
        return response_error("usage", "--postures wants a whole number in 2..64");
      request.settings.postures = static_cast<int>(*k);
    } else if (w[i] == "--spread") {
      const auto x = value();
      if (!x || !(*x >= 0) || *x > 1.5)
        return response_error("usage", "--spread wants radians in [0, 1.5]");
      request.settings.posture_spread_rad = *x;
    } else if (w[i] == "--amplitude") {
      const auto x = value();
      if (!x || !(*x > 0) || *x > 0.5)
        return response_error("usage", "--amplitude wants radians in (0, 0.5]");
      request.settings.sweep_amplitude_rad = *x;
    } else if (w[i] == "--hand-threshold") {
      const auto x = value();
      if (!x || !(*x > 0)) return response_error("usage", "--hand-threshold wants Nm > 0");
      hand_threshold_nm = *x;
    } else {
      return response_error("usage",
                            std::string(kIdentifyGravityUsage) + ": unexpected '" + w[i] + "'");
    }
  }
  if (auto refusal = identification_refusal()) return std::move(*refusal);
  const ArmView& v = arm_.view();
  const teach::JointLimits limits = arm_.limits();
  const int n = v.joint_count;
  for (int i = 0; i < n; ++i) {
    const auto& jv = v.joints[static_cast<std::size_t>(i)];
    const auto u = static_cast<std::size_t>(i);
    request.start_rad.push_back(jv.q_rad);
    request.min_rad.push_back(limits.has_position_limits
                                  ? limits.position_min_rad[u]
                                  : -std::numeric_limits<double>::infinity());
    request.max_rad.push_back(limits.has_position_limits ? limits.position_max_rad[u]
                                                         : std::numeric_limits<double>::infinity());
  }
  identify::GravityPostures postures;
  try {
    postures = request.plan();
  } catch (const identify::GravityIdentificationError& e) {
    return response_error("refused", e.what());
  }
  std::vector<teach::Waypoint> waypoints(postures.waypoint_times_s.size());
  for (std::size_t k = 0; k < waypoints.size(); ++k) {
    waypoints[k].time_s = postures.waypoint_times_s[k];
    for (int i = 0; i < n; ++i)
      waypoints[k].q_rad[static_cast<std::size_t>(i)] =
          postures.waypoint_positions_rad[k][static_cast<std::size_t>(i)];
  }
  teach::ReplayPlan plan;
  try {
    plan.phases.emplace_back(waypoints, limits, 1.0);
  } catch (const teach::ReplayError& e) {
    return response_error("refused", std::string("the gravity plan: ") + e.what());
  }
  // The legs' means need no constant speed: a plan the limits slow down is run as slowed, the
  // recording's time mapped back to the plan's through the knots.
  std::vector<double> replay_knots_s(postures.waypoint_times_s.size());
  for (std::size_t k = 0; k < replay_knots_s.size(); ++k)
    replay_knots_s[k] = plan.phases.back().waypoint_time_s(k);
  const std::string what = format("the payload: %d postures", request.settings.postures);
  return start_identification(std::move(plan), postures.waypoint_times_s, std::move(replay_knots_s),
                              -1, hand_threshold_nm, what, request.to_line());
}

std::string Daemon::start_identification(teach::ReplayPlan plan, std::vector<double> plan_knots_s,
                                         std::vector<double> replay_knots_s, int joint,
                                         double hand_threshold_nm, const std::string& what,
                                         const std::string& plan_line) {
  const double duration_s = plan.duration_s();
  teach::DemonstrationInfo info;
  info.joint_count = arm_.joint_count();
  info.rate_hz = settings_.rate_hz;
  info.start_unix_ns = std::chrono::duration_cast<std::chrono::nanoseconds>(
                           std::chrono::system_clock::now().time_since_epoch())
                           .count();
  info.robot_name = arm_.robot_name().substr(0, 27);
  teach::RecordingOptions options = settings_.recording;
  options.overwrite = true;  // the scratch file of the last identification
  std::unique_ptr<teach::RecordingWriter> writer;
  try {
    writer =
        std::make_unique<teach::RecordingWriter>(demo_path(kIdentificationName), info, options);
  } catch (const teach::FileError& e) {
    return response_error("failed", std::string("cannot record the identification: ") + e.what());
  }
  const std::string why = arm_.start_replay(std::move(plan));
  if (!why.empty()) return response_error("refused", why);  // the writer closes: an empty file
  writer_ = std::move(writer);
  recording_name_ = kIdentificationName;
  record_start_s_ = time_s_;
  recording_error_.clear();
  replay_name_ = joint >= 0 ? format("identify-joint-%d", joint + 1) : "identify-gravity";
  identification_ = Identification{};
  identification_.joint = joint;
  identification_.gravity = joint < 0;
  identification_.started = true;
  identification_.duration_s = duration_s;
  identification_.hand_threshold_nm = hand_threshold_nm;
  identification_.plan_knots_s = std::move(plan_knots_s);
  identification_.replay_knots_s = std::move(replay_knots_s);
  identification_.running = true;
  log(format("identifying %s, %.1f s, recording into %s", what.c_str(), duration_s,
             demo_path(kIdentificationName).c_str()));
  return response_ok(plan_line + format(" duration_s %.17g\n", duration_s) + "file " +
                         demo_path(kIdentificationName).string() + "\n",
                     format("identifying %s in %.1f s", what.c_str(), duration_s));
}

double Daemon::Identification::plan_time_s(double replay_time_s) const {
  const std::vector<double>& a = replay_knots_s;
  if (a.size() < 2 || replay_time_s <= a.front()) return plan_knots_s.empty() ? 0 : plan_knots_s[0];
  if (replay_time_s >= a.back()) return plan_knots_s.back();
  const auto k = static_cast<std::size_t>(std::upper_bound(a.begin(), a.end(), replay_time_s) -
                                          a.begin());  // a[k - 1] <= t < a[k]
  const double u = (replay_time_s - a[k - 1]) / (a[k] - a[k - 1]);
  return plan_knots_s[k - 1] + u * (plan_knots_s[k] - plan_knots_s[k - 1]);
}

void Daemon::end_identification(const std::string& outcome) {
  if (writer_ && recording_name_ == kIdentificationName) {
    identification_.samples = writer_->samples_written();
    log(stop_recording(outcome.c_str()));
  }
  identification_.running = false;
  identification_.outcome = outcome;
  log("identification of " + identification_.subject() + " " + outcome);
}

void Daemon::watch_identification() {
  const ArmView& v = arm_.view();
  if (!writer_) {  // the recording failed (a full disk): what was written stays
    end_identification("stopped: the recording failed: " + recording_error_);
    (void)arm_.request_mode(HostMode::hold);
    return;
  }
  if (v.mode != HostMode::replay) {
    end_identification(std::string("stopped: the arm left replay (mode ") + to_string(v.mode) +
                       ")");
    return;
  }
  // A hand on the arm: a held joint's estimate beyond the threshold (the identified joint's
  // own estimate holds the friction model's error, which is what is being measured).
  for (int i = 0; i < v.joint_count; ++i) {
    if (!identification_.gravity && i == identification_.joint) continue;
    const double tau = v.joints[static_cast<std::size_t>(i)].tau_ext_nm;
    if (std::abs(tau) > identification_.hand_threshold_nm) {
      const std::string held = arm_.request_mode(HostMode::hold);
      end_identification(
          format("stopped: joint %d's estimate %.3f Nm is beyond %.3f Nm (a hand "
                 "on the arm?); %s",
                 i + 1, tau, identification_.hand_threshold_nm,
                 held.empty() ? "holding" : ("could not hold: " + held).c_str()));
      return;
    }
  }
  if (v.replay_finished) {
    const std::string held = arm_.request_mode(HostMode::hold);
    end_identification(held.empty() ? "finished" : "finished; could not hold: " + held);
  }
}

std::string Daemon::identification_status() const {
  const Identification& id = identification_;
  if (!id.started) return "identify idle\n";
  const std::string kind =
      id.gravity ? std::string("gravity") : format("friction joint %d", id.joint + 1);
  if (id.running) {
    return format("identify %s running t_s %.3f of %.3f samples %lld\n", kind.c_str(),
                  id.plan_time_s(arm_.view().replay_time_s), id.duration_s,
                  static_cast<long long>(writer_ ? writer_->samples_written() : 0));
  }
  return format("identify %s over samples %lld file %s outcome %s\n", kind.c_str(),
                static_cast<long long>(id.samples), demo_path(kIdentificationName).c_str(),
                id.outcome.c_str());
}

std::string Daemon::cmd_stop() {
  std::string text;
  if (identification_.running) {
    end_identification("stopped: ltp stop");
    text = "identification stopped; ";
  }
  if (writer_) text = stop_recording("stop") + "; ";
  const ArmView& v = arm_.view();
  if (v.safe_stop) return response_ok({}, text + "the arm is in safe stop");
  if (v.mode != HostMode::off) {
    const std::string why = arm_.request_mode(HostMode::hold);
    if (!why.empty()) return response_error("failed", text + "could not hold: " + why);
    text += "holding position";
  } else {
    text += "the arm is off";
  }
  return response_ok({}, text);
}

std::optional<std::string> Daemon::cmd_export(const std::vector<std::string>& w, FileJob& job) {
  const bool overwrite = w.size() == 4 && w[3] == "--overwrite";
  if (w.size() != 3 && !overwrite)
    return response_error("usage", "export NAME FILE.csv [--overwrite]");
  if (w[1] != kUnsavedName && !valid_demo_name(w[1]))
    return response_error("usage", "bad name '" + w[1] + "'");
  // A file name, not a path: ltpd writes into its export folder and nowhere else.
  const std::string& file = w[2];
  if (file.size() < 5 || file.compare(file.size() - 4, 4, ".csv") != 0 ||
      !valid_demo_name(file.substr(0, file.size() - 4))) {
    return response_error(
        "usage", "export writes FILE.csv into ltpd's export folder (" + export_dir().string() +
                     "): give a file name of A-Z a-z 0-9 _ . - ending in .csv, not a path ('" +
                     file + "')");
  }
  // A recording in progress: what it has so far (its buffer handed to the kernel now, as the
  // cycle does every flush interval anyway).
  if (w[1] == kUnsavedName && writer_) writer_->flush();
  job.kind = FileJob::Kind::export_csv;
  job.name = w[1];
  job.csv_path = (export_dir() / file).string();
  job.overwrite = overwrite;
  job.uses_unsaved = w[1] == kUnsavedName;
  return std::nullopt;
}

}  // namespace ltp::daemon
