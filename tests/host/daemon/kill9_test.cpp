// kill -9 of a process running the daemon's teach path (Daemon + CycleClock + RecordingWriter,
// a stand-in arm and an in-memory bus, since this machine has no CAN): the demonstration file
// opens and lost at most 100 ms. (The same against the ltpd program on vcan0 is in
// tests/vm/daemon_vcan.sh.)
#include <gtest/gtest.h>

#include <csignal>
#include <deque>
#include <filesystem>
#include <string>

#include <sys/mman.h>
#include <sys/wait.h>
#include <unistd.h>

#include "ltp/daemon/cycle_clock.hpp"
#include "ltp/daemon/daemon.hpp"
#include "ltp/teach/recording_file.hpp"
#include "stand_in_arm.hpp"

namespace {

class NullBus final : public ltp::daemon::FrameIo {
 public:
  bool receive(ltp::protocol::CanFrame&) override { return false; }
  bool send(const ltp::protocol::CanFrame&) override { return true; }
  std::string describe() const override { return "null\n"; }
};

TEST(DaemonKill9, RecordingSurvivesAndLosesAtMost100ms) {
  const auto dir =
      std::filesystem::temp_directory_path() / ("ltp_kill9_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  int ready[2];
  ASSERT_EQ(::pipe(ready), 0);
  // The child publishes the time of the newest sample it handed to the daemon, so the loss is
  // measured against what it had produced (not against wall time, which a loaded machine
  // stretches by not scheduling the child).
  auto* produced_s = static_cast<volatile double*>(
      ::mmap(nullptr, sizeof(double), PROT_READ | PROT_WRITE, MAP_SHARED | MAP_ANONYMOUS, -1, 0));
  ASSERT_NE(static_cast<const volatile void*>(produced_s), MAP_FAILED);
  *produced_s = -1;
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    ::close(ready[0]);
    ltp::daemon::testing::StandInArm arm(7);
    NullBus bus;
    ltp::daemon::DaemonSettings s;
    s.demo_dir = dir;
    s.rate_hz = 250;
    ltp::daemon::Daemon daemon(arm, bus, s);
    ltp::daemon::CycleClock clock(4'000'000);
    clock.start();
    daemon.handle("mode passive");
    // The recording starts at this cycle's time: tell the parent the monotonic time of it.
    double t = clock.wait_next();
    daemon.cycle(t);
    const double start_s = t;
    const int64_t started_ns = ltp::daemon::monotonic_ns();
    if (daemon.handle("teach start").rfind("ok", 0) != 0) ::_exit(3);
    if (::write(ready[1], &started_ns, sizeof started_ns) != sizeof started_ns) ::_exit(4);
    for (;;) {
      t = clock.wait_next();
      arm.mutable_view().joints[0].q_rad = t;
      daemon.cycle(t);
      *produced_s = t - start_s;  // the sample's time_s in the file
    }
  }
  ::close(ready[1]);
  int64_t started_ns = 0;
  ASSERT_EQ(::read(ready[0], &started_ns, sizeof started_ns),
            static_cast<ssize_t>(sizeof started_ns));
  ::close(ready[0]);
  ::usleep(730'000);
  ASSERT_EQ(::kill(child, SIGKILL), 0);
  const int64_t killed_ns = ltp::daemon::monotonic_ns();  // after the signal: an upper bound
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFSIGNALED(status));

  ltp::teach::ReadReport report;
  const auto demo = ltp::teach::read_demonstration(dir / "unsaved.ltpdemo", &report);
  ASSERT_FALSE(demo.samples.empty());
  const double recorded_s = demo.samples.back().time_s;
  const double alive_s = static_cast<double>(killed_ns - started_ns) * 1e-9;
  const double lost_s = *produced_s - recorded_s;
  std::printf(
      "kill -9 after %.3f s of recording: %lld samples up to %.3f s kept of %.3f s produced, %.1f "
      "ms lost, "
      "%lld torn bytes dropped\n",
      alive_s, static_cast<long long>(report.records), recorded_s, *produced_s, lost_s * 1e3,
      static_cast<long long>(report.dropped_bytes));
  EXPECT_GE(lost_s, 0.0);
  EXPECT_LE(lost_s, 0.100);
  ::munmap(const_cast<double*>(produced_s), sizeof(double));
  EXPECT_GT(recorded_s, 0.5);
  std::filesystem::remove_all(dir);
}

}  // namespace
