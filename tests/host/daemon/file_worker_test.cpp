// The file requests off the cycle thread (issue 7): the worker itself (file_worker.hpp), and the
// daemon's requests through it (daemon.hpp submit/collect): a slow file request does not hold
// the cycles, answers come complete and in order per client, and the orderings of a save, an
// export or a replay with a new teach session, a moving arm or a shutdown.
//
// The worker's file work is held at a gate (DaemonSettings::file_work_hook) where an ordering
// needs it, so the tests do not depend on how fast the machine reads files.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <deque>
#include <filesystem>
#include <fstream>
#include <future>
#include <mutex>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include <sys/resource.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include "ltp/daemon/control_socket.hpp"
#include "ltp/daemon/cycle_clock.hpp"
#include "ltp/daemon/daemon.hpp"
#include "ltp/daemon/file_worker.hpp"
#include "ltp/teach/recording_file.hpp"
#include "stand_in_arm.hpp"

namespace {

using namespace std::chrono_literals;
using ltp::daemon::Daemon;
using ltp::daemon::DaemonSettings;
using ltp::daemon::FileWorker;
using ltp::daemon::HostMode;
using ltp::daemon::WorkerJob;
using ltp::daemon::testing::StandInArm;

// Where the worker waits until the test lets it go on. Open unless closed.
class Gate {
 public:
  void hold() {
    std::unique_lock<std::mutex> lock(m_);
    ++entered_;
    cv_.notify_all();
    if (!cv_.wait_for(lock, 20s, [&] { return open_; })) timed_out_ = true;
  }
  void close() {
    std::lock_guard<std::mutex> lock(m_);
    open_ = false;
  }
  void open() {
    std::lock_guard<std::mutex> lock(m_);
    open_ = true;
    cv_.notify_all();
  }
  bool wait_entered(int n) {
    std::unique_lock<std::mutex> lock(m_);
    return cv_.wait_for(lock, 20s, [&] { return entered_ >= n; });
  }
  int entered() {
    std::lock_guard<std::mutex> lock(m_);
    return entered_;
  }
  bool timed_out() {
    std::lock_guard<std::mutex> lock(m_);
    return timed_out_;
  }

 private:
  std::mutex m_;
  std::condition_variable cv_;
  bool open_ = true;
  int entered_ = 0;
  bool timed_out_ = false;
};

// ---------------------------------------------------------------------------------------------
// The worker alone.

struct NoteJob final : WorkerJob {
  NoteJob(int n, Gate* g) : number(n), gate(g) {}
  void run() override {
    if (gate) gate->hold();
    ran_on = std::this_thread::get_id();
    ran = true;
  }
  int number;
  Gate* gate;
  bool ran = false;
  std::thread::id ran_on{};
};

std::vector<std::unique_ptr<WorkerJob>> take(FileWorker& w, std::size_t n) {
  std::vector<std::unique_ptr<WorkerJob>> got;
  const auto give_up = std::chrono::steady_clock::now() + 20s;
  while (got.size() < n && std::chrono::steady_clock::now() < give_up) {
    if (auto j = w.take_done()) {
      got.push_back(std::move(j));
    } else {
      (void)w.wait_done(50);
    }
  }
  return got;
}

TEST(FileWorker, RunsJobsInOrderInItsOwnThread) {
  FileWorker w;
  for (int i = 0; i < 10; ++i) ASSERT_EQ(w.submit(std::make_unique<NoteJob>(i, nullptr)), nullptr);
  EXPECT_EQ(w.in_flight(), 10u);
  const auto got = take(w, 10);
  ASSERT_EQ(got.size(), 10u);
  for (int i = 0; i < 10; ++i) {
    const auto& j = static_cast<const NoteJob&>(*got[static_cast<std::size_t>(i)]);
    EXPECT_EQ(j.number, i);
    EXPECT_TRUE(j.ran);
    EXPECT_FALSE(j.cancelled);
    EXPECT_NE(j.ran_on, std::this_thread::get_id());
  }
  EXPECT_EQ(w.in_flight(), 0u);
  EXPECT_EQ(w.take_done(), nullptr);
}

struct NiceJob final : WorkerJob {
  void run() override { nice = ::getpriority(PRIO_PROCESS, static_cast<id_t>(::gettid())); }
  int nice = -100;
};

// The worker runs below the cycle thread under the normal scheduler: nice + 10.
TEST(FileWorker, RunsAtALowerPriorityThanItsCreator) {
  const int mine = ::getpriority(PRIO_PROCESS, static_cast<id_t>(::gettid()));
  FileWorker w;
  ASSERT_EQ(w.submit(std::make_unique<NiceJob>()), nullptr);
  const auto got = take(w, 1);
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(static_cast<const NiceJob&>(*got[0]).nice, std::min(mine + 10, 19));
  EXPECT_EQ(::getpriority(PRIO_PROCESS, static_cast<id_t>(::gettid())),
            mine);  // the caller's unchanged
}

TEST(FileWorker, AFullQueueGivesTheJobBack) {
  Gate gate;
  gate.close();
  FileWorker w;
  for (std::size_t i = 0; i < FileWorker::kMaxJobs; ++i) {
    ASSERT_EQ(w.submit(std::make_unique<NoteJob>(static_cast<int>(i), i == 0 ? &gate : nullptr)),
              nullptr);
  }
  auto back = w.submit(std::make_unique<NoteJob>(99, nullptr));
  ASSERT_NE(back, nullptr);
  EXPECT_FALSE(static_cast<NoteJob&>(*back).ran);
  gate.open();
  EXPECT_EQ(take(w, FileWorker::kMaxJobs).size(), FileWorker::kMaxJobs);
  EXPECT_EQ(w.submit(std::move(back)), nullptr);  // room again
  EXPECT_EQ(take(w, 1).size(), 1u);
}

TEST(FileWorker, StopLetsTheRunningJobFinishAndCancelsTheQueued) {
  Gate gate;
  gate.close();
  FileWorker w;
  ASSERT_EQ(w.submit(std::make_unique<NoteJob>(0, &gate)), nullptr);
  for (int i = 1; i < 4; ++i) ASSERT_EQ(w.submit(std::make_unique<NoteJob>(i, nullptr)), nullptr);
  ASSERT_TRUE(gate.wait_entered(1));
  // Opens the gate once stop() has begun (it sets the stop flag first, then joins).
  std::thread opener([&] {
    while (!w.stopping()) std::this_thread::sleep_for(1ms);
    gate.open();
  });
  w.stop();
  opener.join();
  EXPECT_TRUE(w.stopped());
  const auto got = take(w, 4);
  ASSERT_EQ(got.size(), 4u);
  EXPECT_TRUE(static_cast<const NoteJob&>(*got[0]).ran);
  EXPECT_FALSE(got[0]->cancelled);
  for (std::size_t i = 1; i < 4; ++i) {
    EXPECT_TRUE(got[i]->cancelled) << i;
    EXPECT_FALSE(static_cast<const NoteJob&>(*got[i]).ran) << i;
  }
  EXPECT_NE(w.submit(std::make_unique<NoteJob>(5, nullptr)), nullptr);  // refused after stop
  w.stop();                                                             // again: nothing
}

// ---------------------------------------------------------------------------------------------
// The daemon's file requests through the worker.

class NullBus final : public ltp::daemon::FrameIo {
 public:
  bool receive(ltp::protocol::CanFrame&) override { return false; }
  bool send(const ltp::protocol::CanFrame&) override { return true; }
  std::string describe() const override { return "null\n"; }
};

bool is_ok(const std::string& r) {
  const auto last = r.rfind('\n', r.size() - 2);
  return r.compare(last == std::string::npos ? 0 : last + 1, 2, "ok") == 0;
}
bool is_error(const std::string& r, const std::string& kind) {
  return r.find("error " + kind + " ") != std::string::npos;
}

class DaemonWorkerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir = std::filesystem::temp_directory_path() /
          ("ltp_worker_test_" + std::to_string(::getpid()) + "_" +
           ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir);
    settings.demo_dir = dir;
    settings.rate_hz = 250;
    settings.file_work_hook = [this](std::string_view line) {
      {
        std::lock_guard<std::mutex> lock(hook_m);
        hook_lines.emplace_back(line);
      }
      gate.hold();
    };
    daemon = std::make_unique<Daemon>(arm, bus, settings);
  }
  void TearDown() override {
    gate.open();
    daemon.reset();
    std::filesystem::remove_all(dir);
  }
  void run_cycles(int count, double dq_per_cycle = 0) {
    for (int i = 0; i < count; ++i) {
      arm.mutable_view().joints[0].q_rad += dq_per_cycle;
      daemon->cycle(t);
      t += 1.0 / settings.rate_hz;
      collect();
    }
  }
  void collect() {
    daemon->collect(
        [this](Daemon::RequestId id, std::string r) { answers.emplace_back(id, std::move(r)); });
  }
  // Cycles (collecting) until `n` answers are in; false after 20 s.
  bool cycle_until_answers(std::size_t n) {
    const auto give_up = std::chrono::steady_clock::now() + 20s;
    while (answers.size() < n) {
      if (std::chrono::steady_clock::now() > give_up) return false;
      run_cycles(1);
      std::this_thread::sleep_for(1ms);
    }
    return true;
  }
  std::string quick(const std::string& line) {
    auto r = daemon->submit(++next_id, line);
    EXPECT_TRUE(r.has_value()) << line << " was not answered at once";
    return r ? *r : std::string();
  }
  Daemon::RequestId deferred(const std::string& line) {
    const Daemon::RequestId id = ++next_id;
    const auto r = daemon->submit(id, line);
    EXPECT_FALSE(r.has_value()) << line << " was answered at once: " << (r ? *r : "");
    return id;
  }
  // A file request run to its answer (the cycles go on meanwhile).
  std::string file(const std::string& line) {
    const auto id = deferred(line);
    const std::size_t before = answers.size();
    EXPECT_TRUE(cycle_until_answers(before + 1)) << line;
    if (answers.size() <= before) return {};
    EXPECT_EQ(answers[before].first, id);
    std::string r = answers[before].second;
    answers.erase(answers.begin() + static_cast<std::ptrdiff_t>(before));
    return r;
  }
  void record(int cycles, double dq_per_cycle = 0) {
    ASSERT_TRUE(is_ok(quick("mode passive")));
    ASSERT_TRUE(is_ok(quick("teach start")));
    run_cycles(cycles, dq_per_cycle);
    ASSERT_TRUE(is_ok(quick("teach stop")));
  }
  static std::size_t samples_in(const std::filesystem::path& p) {
    return ltp::teach::read_demonstration(p).samples.size();
  }

  Gate gate;
  StandInArm arm{3};
  NullBus bus;
  DaemonSettings settings;
  std::filesystem::path dir;
  std::unique_ptr<Daemon> daemon;
  std::mutex hook_m;
  std::vector<std::string> hook_lines;
  std::vector<std::pair<Daemon::RequestId, std::string>> answers;
  Daemon::RequestId next_id = 0;
  double t = 0;
};

TEST_F(DaemonWorkerTest, FileRequestsGoToTheWorkerQuickOnesDoNot) {
  record(20);
  for (const char* q : {"status", "mode hold", "admittance", "stop", "rearm", "teach stop"}) {
    EXPECT_TRUE(daemon->submit(++next_id, q).has_value()) << q;
  }
  // Usage errors and refusals of the daemon's state come at once, without the worker.
  EXPECT_TRUE(is_error(quick("save"), "usage"));
  EXPECT_TRUE(is_error(quick("save ../x"), "usage"));
  EXPECT_TRUE(is_error(quick("list all"), "usage"));
  EXPECT_TRUE(is_error(quick("export x"), "usage"));
  EXPECT_TRUE(is_error(quick("replay x --speed 0"), "usage"));
  EXPECT_TRUE(hook_lines.empty());
  const auto save = deferred("save a");
  const auto list = deferred("list");
  const auto exp = deferred("export a a.csv");
  ASSERT_TRUE(cycle_until_answers(3));
  EXPECT_EQ(answers[0].first, save);
  EXPECT_EQ(answers[1].first, list);
  EXPECT_EQ(answers[2].first, exp);
  EXPECT_NE(answers[0].second.find("ok saved 'a': 20 samples"), std::string::npos)
      << answers[0].second;
  EXPECT_NE(answers[1].second.find("a joints 3 samples 20"), std::string::npos)
      << answers[1].second;
  EXPECT_NE(answers[2].second.find("ok 20 samples written to"), std::string::npos)
      << answers[2].second;
  std::lock_guard<std::mutex> lock(hook_m);
  EXPECT_EQ(hook_lines.size(), 3u);
}

TEST_F(DaemonWorkerTest, CyclesRunWhileAFileRequestIsHeld) {
  record(50);
  gate.close();
  const int cycles_before = arm.cycles;
  const auto id = deferred("list");
  ASSERT_TRUE(gate.wait_entered(1));
  run_cycles(200);  // 0.8 s of cycles at 250 Hz while the list waits in the worker
  EXPECT_EQ(arm.cycles - cycles_before, 200);
  EXPECT_TRUE(answers.empty());
  EXPECT_NE(quick("status").find("file_requests pending 1 done 0"), std::string::npos);
  gate.open();
  ASSERT_TRUE(cycle_until_answers(1));
  EXPECT_EQ(answers[0].first, id);
  EXPECT_TRUE(is_ok(answers[0].second)) << answers[0].second;
  EXPECT_NE(quick("status").find("file_requests pending 0 done 1"), std::string::npos);
}

// A save of the stopped recording, then a new session before the save has run: the session
// waits, the save keeps the first recording whole, the second goes to a new "unsaved".
TEST_F(DaemonWorkerTest, TeachStartWaitsForTheSaveOfTheLastRecording) {
  record(20);
  gate.close();
  const auto save = deferred("save first");
  ASSERT_TRUE(gate.wait_entered(1));
  const auto start = deferred("teach start");  // held: it would truncate "unsaved"
  run_cycles(10);
  EXPECT_FALSE(daemon->recording());
  EXPECT_TRUE(answers.empty());
  EXPECT_EQ(daemon->requests_pending(), 2u);
  EXPECT_TRUE(is_ok(quick("status")));  // others are answered meanwhile
  gate.open();
  ASSERT_TRUE(cycle_until_answers(2));
  EXPECT_EQ(answers[0].first, save);
  EXPECT_NE(answers[0].second.find("saved 'first': 20 samples"), std::string::npos)
      << answers[0].second;
  EXPECT_EQ(answers[1].first, start);
  EXPECT_TRUE(is_ok(answers[1].second)) << answers[1].second;
  EXPECT_TRUE(daemon->recording());
  run_cycles(30);
  ASSERT_TRUE(is_ok(quick("teach stop")));
  EXPECT_EQ(samples_in(daemon->demo_path("first")), 20u);
  EXPECT_EQ(samples_in(daemon->demo_path("unsaved")), 30u);
}

TEST_F(DaemonWorkerTest, SaveIsRefusedWhileANewSessionRecords) {
  record(20);
  ASSERT_TRUE(is_ok(quick("teach start")));
  EXPECT_TRUE(is_error(quick("save first"), "refused"));
  EXPECT_TRUE(hook_lines.empty());
}

// Two saves queued before either ran: the first takes the recording, the second finds none.
TEST_F(DaemonWorkerTest, TwoQueuedSavesOfOneRecording) {
  record(15);
  gate.close();
  const auto a = deferred("save a");
  const auto b = deferred("save b");
  gate.open();
  ASSERT_TRUE(cycle_until_answers(2));
  EXPECT_EQ(answers[0].first, a);
  EXPECT_TRUE(is_ok(answers[0].second)) << answers[0].second;
  EXPECT_EQ(answers[1].first, b);
  EXPECT_TRUE(is_error(answers[1].second, "refused")) << answers[1].second;
  EXPECT_NE(answers[1].second.find("nothing to save"), std::string::npos);
  EXPECT_TRUE(std::filesystem::exists(daemon->demo_path("a")));
  EXPECT_FALSE(std::filesystem::exists(daemon->demo_path("b")));
}

TEST_F(DaemonWorkerTest, SaveNeverReplacesAFileThatAppearedMeanwhile) {
  record(15);
  gate.close();
  const auto id = deferred("save pick");
  ASSERT_TRUE(gate.wait_entered(1));
  { std::ofstream(daemon->demo_path("pick")) << "someone else's"; }
  gate.open();
  ASSERT_TRUE(cycle_until_answers(1));
  EXPECT_EQ(answers[0].first, id);
  EXPECT_TRUE(is_error(answers[0].second, "refused")) << answers[0].second;
  std::ifstream in(daemon->demo_path("pick"));
  std::string content;
  std::getline(in, content);
  EXPECT_EQ(content, "someone else's");
  EXPECT_EQ(samples_in(daemon->demo_path("unsaved")), 15u);  // still there to save
}

// Export of the recording in progress, the session stopped and a new one asked for before the
// export ran: the export gets the first session's samples, then the new session starts.
TEST_F(DaemonWorkerTest, ExportOfTheRecordingInProgressThenANewSession) {
  ASSERT_TRUE(is_ok(quick("mode passive")));
  ASSERT_TRUE(is_ok(quick("teach start")));
  run_cycles(50);
  gate.close();
  const auto csv = dir / "live.csv";
  const auto exp = deferred("export unsaved live.csv");
  ASSERT_TRUE(is_ok(quick("teach stop")));
  const auto start = deferred("teach start");
  run_cycles(5);
  EXPECT_FALSE(daemon->recording());
  gate.open();
  ASSERT_TRUE(cycle_until_answers(2));
  EXPECT_EQ(answers[0].first, exp);
  EXPECT_NE(answers[0].second.find("ok 50 samples written"), std::string::npos)
      << answers[0].second;
  EXPECT_EQ(answers[1].first, start);
  EXPECT_TRUE(is_ok(answers[1].second)) << answers[1].second;
  std::ifstream in(csv);
  std::string line;
  int lines = 0;
  while (std::getline(in, line)) ++lines;
  EXPECT_EQ(lines, 51);
}

// A list while recording reads the file being written: it shows what was flushed so far, and
// the recording goes on undisturbed.
TEST_F(DaemonWorkerTest, ListWhileRecordingShowsTheSessionSoFar) {
  ASSERT_TRUE(is_ok(quick("mode passive")));
  ASSERT_TRUE(is_ok(quick("teach start")));
  run_cycles(100);  // 0.4 s: the writer has flushed at least every 50 ms of samples
  const std::string list = file("list");
  ASSERT_TRUE(is_ok(list)) << list;
  const auto at = list.find("unsaved joints 3 samples ");
  ASSERT_NE(at, std::string::npos) << list;
  const int listed = std::stoi(list.substr(at + 25));
  EXPECT_GE(listed, 85) << list;  // at most one flush interval (12.5 samples) behind
  EXPECT_NE(list.find("(not saved)"), std::string::npos);
  EXPECT_TRUE(daemon->recording());
  ASSERT_TRUE(is_ok(quick("teach stop")));
  // Every cycle (all since the session started) recorded one sample, also those that ran
  // while the list was pending.
  EXPECT_EQ(samples_in(daemon->demo_path("unsaved")), static_cast<std::size_t>(arm.cycles));
  EXPECT_LE(static_cast<std::size_t>(listed), samples_in(daemon->demo_path("unsaved")));
}

// Replay: the plan is made in the worker from the arm's state at the request; when it comes back
// the cycle thread checks again and refuses what changed meanwhile.
class DaemonReplayTest : public DaemonWorkerTest {
 protected:
  void SetUp() override {
    DaemonWorkerTest::SetUp();
    record(100, 0.002);  // joint 1 from 0.002 to 0.2 rad
    ASSERT_TRUE(is_ok(file("save move")));
    arm.mutable_view().joints[0].q_rad = 0.002;  // back at the start
    ASSERT_TRUE(is_ok(quick("mode hold")));
  }
};

TEST_F(DaemonReplayTest, APlanComesBackAndStarts) {
  gate.close();
  deferred("replay move");
  run_cycles(20);
  EXPECT_NE(arm.view().mode, HostMode::replay);  // not before the plan is there
  gate.open();
  ASSERT_TRUE(cycle_until_answers(1));
  EXPECT_NE(answers[0].second.find("ok replaying 'move'"), std::string::npos) << answers[0].second;
  EXPECT_EQ(arm.view().mode, HostMode::replay);
  EXPECT_EQ(arm.replay_phases, 1u);
  EXPECT_NE(quick("status").find("replay move"), std::string::npos);
}

TEST_F(DaemonReplayTest, RefusedWhenATeachSessionStartedMeanwhile) {
  gate.close();
  deferred("replay move");
  ASSERT_TRUE(gate.wait_entered(1));
  ASSERT_TRUE(is_ok(quick("mode passive")));
  ASSERT_TRUE(is_ok(quick("teach start")));  // another file than the replay's: not held
  gate.open();
  ASSERT_TRUE(cycle_until_answers(1));
  EXPECT_TRUE(is_error(answers[0].second, "refused")) << answers[0].second;
  EXPECT_NE(answers[0].second.find("teach session started"), std::string::npos)
      << answers[0].second;
  EXPECT_EQ(arm.view().mode, HostMode::passive);
  EXPECT_TRUE(daemon->recording());
}

TEST_F(DaemonReplayTest, RefusedWhenTheArmMovedMeanwhile) {
  gate.close();
  deferred("replay move");
  ASSERT_TRUE(gate.wait_entered(1));
  arm.mutable_view().joints[0].q_rad += 0.05;  // pushed by hand while the worker planned
  gate.open();
  ASSERT_TRUE(cycle_until_answers(1));
  EXPECT_TRUE(is_error(answers[0].second, "refused")) << answers[0].second;
  EXPECT_NE(answers[0].second.find("joint 1 moved while the replay was planned"), std::string::npos)
      << answers[0].second;
  EXPECT_NE(arm.view().mode, HostMode::replay);
  // With --approach the plan starts where the arm was at the request: the same check.
  gate.close();
  deferred("replay move --approach");
  ASSERT_TRUE(gate.wait_entered(2));
  arm.mutable_view().joints[1].q_rad -= 0.03;
  gate.open();
  ASSERT_TRUE(cycle_until_answers(2));
  EXPECT_NE(answers[1].second.find("joint 2 moved"), std::string::npos) << answers[1].second;
  arm.mutable_view().joints[1].q_rad += 0.03;
  EXPECT_TRUE(is_ok(file("replay move --approach")));
  EXPECT_EQ(arm.replay_phases, 2u);
}

TEST_F(DaemonReplayTest, RefusedWhenSafeStopCameMeanwhile) {
  gate.close();
  deferred("replay move");
  ASSERT_TRUE(gate.wait_entered(1));
  auto& v = arm.mutable_view();
  v.safe_stop = true;
  v.mode = HostMode::safe_stop;
  v.first_missing_joint = 2;
  v.joints[2].missing = true;
  gate.open();
  ASSERT_TRUE(cycle_until_answers(1));
  EXPECT_TRUE(is_error(answers[0].second, "refused")) << answers[0].second;
  EXPECT_NE(answers[0].second.find("safe stop"), std::string::npos) << answers[0].second;
  EXPECT_EQ(arm.view().mode, HostMode::safe_stop);
}

TEST_F(DaemonReplayTest, ReplayOfUnsavedHoldsATeachStart) {
  record(40);
  arm.mutable_view().joints[0].q_rad = 0.002;
  ASSERT_TRUE(is_ok(quick("mode hold")));
  gate.close();
  const auto replay = deferred("replay unsaved");
  ASSERT_TRUE(gate.wait_entered(1));
  ASSERT_TRUE(is_ok(quick("mode passive")));
  const auto start = deferred("teach start");
  gate.open();
  ASSERT_TRUE(cycle_until_answers(2));
  EXPECT_EQ(answers[0].first, replay);
  EXPECT_EQ(answers[1].first, start);
  // The replay was planned (the arm had not moved), then the held teach start ran in the mode
  // the replay left: refused, since teaching needs lead-through.
  EXPECT_TRUE(is_ok(answers[0].second)) << answers[0].second;
  EXPECT_TRUE(is_error(answers[1].second, "refused")) << answers[1].second;
  EXPECT_FALSE(daemon->recording());
}

// Shutdown: the request running finishes, the queued one is answered, later ones refused.
TEST_F(DaemonWorkerTest, StopWorkerFinishesTheRunningRequestAndAnswersTheQueued) {
  record(10);
  gate.close();
  const auto running = deferred("list");
  const auto queued = deferred("export unsaved x.csv");
  ASSERT_TRUE(gate.wait_entered(1));
  std::atomic<bool> stopping{false};
  std::thread opener([&] {
    while (!stopping.load()) std::this_thread::sleep_for(1ms);
    std::this_thread::sleep_for(300ms);  // stop() sets its flag long before
    gate.open();
  });
  stopping.store(true);
  daemon->stop_worker();
  opener.join();
  collect();
  ASSERT_EQ(answers.size(), 2u);
  EXPECT_EQ(answers[0].first, running);
  EXPECT_TRUE(is_ok(answers[0].second)) << answers[0].second;
  EXPECT_EQ(answers[1].first, queued);
  EXPECT_NE(answers[1].second.find("error failed ltpd is shutting down"), std::string::npos)
      << answers[1].second;
  EXPECT_FALSE(std::filesystem::exists(dir / "x.csv"));
  const std::string later = quick("list");
  EXPECT_NE(later.find("error failed ltpd is shutting down"), std::string::npos) << later;
  EXPECT_TRUE(is_ok(quick("status")));  // quick requests still work
}

// Shutdown while a save is queued and a teach start waits for it: neither runs, the recording
// stays in "unsaved" to be saved after a restart.
TEST_F(DaemonWorkerTest, ShutdownDoesNotStartAHeldTeachSession) {
  record(12);
  gate.close();
  const auto list = deferred("list");
  ASSERT_TRUE(gate.wait_entered(1));
  const auto save = deferred("save kept");
  const auto start = deferred("teach start");
  std::atomic<bool> stopping{false};
  std::thread opener([&] {
    while (!stopping.load()) std::this_thread::sleep_for(1ms);
    std::this_thread::sleep_for(300ms);  // stop() sets its flag long before
    gate.open();
  });
  stopping.store(true);
  daemon->stop_worker();
  opener.join();
  collect();
  ASSERT_EQ(answers.size(), 3u);
  EXPECT_EQ(answers[0].first, list);
  EXPECT_EQ(answers[1].first, save);
  EXPECT_EQ(answers[2].first, start);
  EXPECT_TRUE(is_ok(answers[0].second));
  EXPECT_NE(answers[1].second.find("shutting down"), std::string::npos) << answers[1].second;
  EXPECT_NE(answers[2].second.find("shutting down"), std::string::npos) << answers[2].second;
  EXPECT_FALSE(daemon->recording());
  EXPECT_FALSE(std::filesystem::exists(daemon->demo_path("kept")));
  EXPECT_EQ(samples_in(daemon->demo_path("unsaved")), 12u);
}

// handle() (synchronous) beside requests of a control server: each gets its own answer.
TEST_F(DaemonWorkerTest, HandleKeepsOtherRequestsAnswers) {
  record(10);
  gate.close();
  const auto theirs = deferred("list");
  std::thread opener([&] {
    std::this_thread::sleep_for(50ms);
    gate.open();
  });
  const std::string mine = daemon->handle("export unsaved y.csv");
  opener.join();
  EXPECT_NE(mine.find("ok 10 samples written"), std::string::npos) << mine;
  EXPECT_TRUE(answers.empty());
  collect();
  ASSERT_EQ(answers.size(), 1u);
  EXPECT_EQ(answers[0].first, theirs);
  EXPECT_NE(answers[0].second.find("unsaved joints 3 samples 10"), std::string::npos)
      << answers[0].second;
}

// ---------------------------------------------------------------------------------------------
// Over a real control socket, with the deadline clock: what ltpd's loop does.

std::string socket_path(const char* tag) {
  return (std::filesystem::temp_directory_path() /
          ("ltp_wrk_" + std::to_string(::getpid()) + "_" + tag + ".sock"))
      .string();
}

// ltpd's loop (host/apps/ltpd/main.cpp) in the test thread: wait for the deadline, cycle,
// collect, poll; until `done` says so (or 20 s).
template <typename Done>
void serve(Daemon& daemon, ltp::daemon::ControlServer& server, ltp::daemon::CycleClock& clock,
           Done done) {
  const ltp::daemon::ControlServer::DeferringHandler handler = [&](uint64_t id,
                                                                   std::string_view line) {
    daemon.set_cycle_statistics(clock.statistics());
    return daemon.submit(id, line);
  };
  const Daemon::Answer answer = [&](uint64_t id, std::string r) { server.answer(id, r); };
  const auto give_up = std::chrono::steady_clock::now() + 20s;
  while (!done() && std::chrono::steady_clock::now() < give_up) {
    const double t = clock.wait_next();
    daemon.cycle(t);
    daemon.collect(answer);
    server.poll(handler);
  }
}

// The file work is held until 50 cycles have run since the request was handed to the worker and
// another client's status has been answered: with the work in the cycle thread neither could
// happen, the hold would time out and the test fail. Prints the cycle's worst work time.
TEST_F(DaemonWorkerTest, CyclesKeepTheirDeadlinesWhileAnExportIsPending) {
  record(250, 0.001);
  ASSERT_TRUE(is_ok(file("save pick")));
  std::atomic<int> cycles_since_request{-1};
  std::atomic<bool> hold_timed_out{false}, status_answered{false};
  settings.file_work_hook = [&](std::string_view) {
    const auto give_up = std::chrono::steady_clock::now() + 10s;
    while (cycles_since_request.load() < 50 || !status_answered.load()) {
      if (std::chrono::steady_clock::now() > give_up) {
        hold_timed_out = true;
        return;
      }
      std::this_thread::sleep_for(1ms);
    }
  };
  daemon = std::make_unique<Daemon>(arm, bus, settings);
  ltp::daemon::ControlServer server(socket_path("dl"));
  ltp::daemon::CycleClock clock(4'000'000);
  clock.start();
  const auto csv = dir / "pick.csv";
  auto exported = std::async(std::launch::async, [&] {
    return ltp::daemon::control_request(server.path(), "export pick pick.csv", 15000);
  });
  std::future<ltp::daemon::ControlReply> status;
  int cycles_at_request = -1;
  serve(*daemon, server, clock, [&] {
    if (cycles_at_request < 0 && daemon->requests_pending() > 0) {
      cycles_at_request = arm.cycles;
      status = std::async(std::launch::async, [&] {
        auto r = ltp::daemon::control_request(server.path(), "status");
        status_answered = true;
        return r;
      });
    }
    if (cycles_at_request >= 0) cycles_since_request = arm.cycles - cycles_at_request;
    return exported.wait_for(0s) == std::future_status::ready;
  });
  ASSERT_EQ(exported.wait_for(0s), std::future_status::ready);
  const auto reply = exported.get();
  EXPECT_FALSE(hold_timed_out.load());
  EXPECT_TRUE(reply.ok) << reply.kind << " " << reply.text;
  EXPECT_NE(reply.text.find("250 samples written"), std::string::npos) << reply.text;
  EXPECT_GE(cycles_since_request.load(), 50);
  ASSERT_TRUE(status.valid());
  const auto st = status.get();  // answered while the export was pending
  ASSERT_TRUE(st.ok);
  bool pending_seen = false;
  for (const auto& l : st.data_lines)
    pending_seen = pending_seen || l.rfind("file_requests pending 1", 0) == 0;
  EXPECT_TRUE(pending_seen);
  const auto stats = clock.statistics();
  std::printf(
      "[ figure ] %llu cycles at 250 Hz, %d of them while the export was held in the worker; "
      "cycle work max %.1f us, mean %.1f us; deadline misses %llu\n",
      static_cast<unsigned long long>(stats.cycles), cycles_since_request.load(), stats.work_max_us,
      stats.work_mean_us, static_cast<unsigned long long>(stats.deadline_misses));
}

// One client sends four requests in one write: the answers come in that order, each complete,
// the quick ones after the slow export although they were ready first.
TEST_F(DaemonWorkerTest, OneClientsAnswersComeInTheOrderOfItsRequests) {
  record(25);
  ASSERT_TRUE(is_ok(file("save a")));
  settings.file_work_hook = [](std::string_view line) {
    if (line.rfind("export", 0) == 0) std::this_thread::sleep_for(100ms);
  };
  daemon = std::make_unique<Daemon>(arm, bus, settings);
  ltp::daemon::ControlServer server(socket_path("ord"));
  ltp::daemon::CycleClock clock(4'000'000);
  clock.start();
  const int fd = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
  ASSERT_GE(fd, 0);
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  std::snprintf(addr.sun_path, sizeof addr.sun_path, "%s", server.path().c_str());
  ASSERT_EQ(::connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr), 0);
  const std::string requests = "export a a.csv\nstatus\nlist\nmode passive\n";
  ASSERT_EQ(::send(fd, requests.data(), requests.size(), 0), static_cast<ssize_t>(requests.size()));
  ::shutdown(fd, SHUT_WR);  // all sent: the server must still answer everything, then close
  std::string in;
  auto reader = std::async(std::launch::async, [&] {
    char buf[4096];
    for (;;) {
      const ssize_t n = ::recv(fd, buf, sizeof buf, 0);
      if (n <= 0) return;
      in.append(buf, static_cast<std::size_t>(n));
    }
  });
  serve(*daemon, server, clock, [&] { return reader.wait_for(0s) == std::future_status::ready; });
  ASSERT_EQ(reader.wait_for(0s),
            std::future_status::ready);  // the server closed after the last answer
  ::close(fd);
  std::vector<std::string> finals;
  std::size_t status_line = std::string::npos, first_final = std::string::npos;
  std::size_t pos = 0;
  while (pos < in.size()) {
    const std::size_t nl = in.find('\n', pos);
    ASSERT_NE(nl, std::string::npos) << "a response line without its end: " << in.substr(pos);
    const std::string line = in.substr(pos, nl - pos);
    if (line.rfind("ok", 0) == 0 || line.rfind("error ", 0) == 0) {
      if (first_final == std::string::npos) first_final = pos;
      finals.push_back(line);
    }
    if (line.rfind("robot stand-in", 0) == 0) status_line = pos;
    pos = nl + 1;
  }
  ASSERT_EQ(finals.size(), 4u) << in;
  EXPECT_NE(finals[0].find("ok 25 samples written"), std::string::npos) << finals[0];
  EXPECT_EQ(finals[1], "ok");  // status
  EXPECT_EQ(finals[2], "ok 1 demonstrations");
  EXPECT_EQ(finals[3], "ok mode passive");
  EXPECT_GT(status_line, first_final);  // status's data lines after the export's answer
}

}  // namespace
