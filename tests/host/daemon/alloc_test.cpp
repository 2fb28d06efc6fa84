// ltpd's per-cycle path allocates nothing, also while a file request is pending in the worker
// (issue 7: "no allocation added to the cycle path"): cycle(), collect() and the control
// server's poll() with nothing to answer, counted by a replaced global operator new on the
// cycle's thread only (the worker allocates as it likes).
//
// Own executable: the operator new replacement applies to the whole program.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdlib>
#include <filesystem>
#include <mutex>
#include <new>
#include <string>
#include <thread>

#include <unistd.h>

#include "ltp/daemon/control_socket.hpp"
#include "ltp/daemon/daemon.hpp"
#include "stand_in_arm.hpp"

namespace {
thread_local bool t_counting = false;
std::atomic<long> g_allocations{0};
}  // namespace

// Not inlined: inlined into callers, GCC pairs the malloc and free it sees and warns of a
// new/free mismatch that is none (both sides are these replacements).
__attribute__((noinline)) void* operator new(std::size_t n) {
  if (t_counting) g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
__attribute__((noinline)) void* operator new[](std::size_t n) {
  return operator new(n);
}
__attribute__((noinline)) void operator delete(void* p) noexcept {
  std::free(p);
}
__attribute__((noinline)) void operator delete[](void* p) noexcept {
  std::free(p);
}
__attribute__((noinline)) void operator delete(void* p, std::size_t) noexcept {
  std::free(p);
}
__attribute__((noinline)) void operator delete[](void* p, std::size_t) noexcept {
  std::free(p);
}

namespace {

using namespace std::chrono_literals;

class NullBus final : public ltp::daemon::FrameIo {
 public:
  bool receive(ltp::protocol::CanFrame&) override { return false; }
  bool send(const ltp::protocol::CanFrame&) override { return true; }
  std::string describe() const override { return "null\n"; }
};

TEST(DaemonAllocation, TheCyclePathAllocatesNothingAlsoWithAFileRequestPending) {
  const auto dir =
      std::filesystem::temp_directory_path() / ("ltp_alloc_test_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  std::mutex m;
  std::condition_variable cv;
  bool open = true, entered = false;
  ltp::daemon::testing::StandInArm arm(7);
  NullBus bus;
  ltp::daemon::DaemonSettings s;
  s.demo_dir = dir;
  s.rate_hz = 250;
  s.file_work_hook = [&](std::string_view) {
    std::unique_lock<std::mutex> lock(m);
    entered = true;
    cv.notify_all();
    cv.wait_for(lock, 20s, [&] { return open; });
  };
  {
    ltp::daemon::Daemon daemon(arm, bus, s);
    ltp::daemon::ControlServer server((dir / "ctl.sock").string());
    const ltp::daemon::ControlServer::DeferringHandler handler =
        [&](uint64_t id, std::string_view line) { return daemon.submit(id, line); };
    int answers = 0;
    const ltp::daemon::Daemon::Answer answer = [&](uint64_t, std::string) { ++answers; };
    double t = 0;
    // `cycles` of ltpd's loop body; returns the allocations the cycle thread made in them.
    auto run = [&](int cycles) {
      g_allocations = 0;
      t_counting = true;
      for (int i = 0; i < cycles; ++i) {
        daemon.cycle(t);
        daemon.collect(answer);
        server.poll(handler);
        t += 0.004;
      }
      t_counting = false;
      return g_allocations.load();
    };
    // The counter counts (the replacement is live in this build).
    g_allocations = 0;
    t_counting = true;
    std::string* probe = new std::string("not empty, longer than the small-string buffer");
    t_counting = false;
    delete probe;
    ASSERT_GE(g_allocations.load(), 1);

    run(10);
    EXPECT_EQ(run(250), 0) << "idle";

    ASSERT_NE(daemon.handle("mode passive").rfind("ok", 0), std::string::npos);
    ASSERT_NE(daemon.handle("teach start").rfind("ok", 0), std::string::npos);
    run(10);
    EXPECT_EQ(run(250), 0) << "recording (one sample a cycle, a flush every 50 ms)";

    {
      std::lock_guard<std::mutex> lock(m);
      open = false;
    }
    ASSERT_FALSE(daemon.submit(1, "export unsaved x.csv").has_value());
    {
      std::unique_lock<std::mutex> lock(m);
      ASSERT_TRUE(cv.wait_for(lock, 20s, [&] { return entered; }));
    }
    EXPECT_EQ(run(250), 0) << "recording, an export held in the worker";
    EXPECT_EQ(answers, 0);
    {
      std::lock_guard<std::mutex> lock(m);
      open = true;
    }
    cv.notify_all();
    const auto give_up = std::chrono::steady_clock::now() + 20s;
    while (answers == 0 && std::chrono::steady_clock::now() < give_up) {
      run(1);  // answering allocates (the response): not counted against the idle path
      std::this_thread::sleep_for(1ms);
    }
    EXPECT_EQ(answers, 1);
  }
  std::filesystem::remove_all(dir);
}

}  // namespace
