// What a file request costs the cycle (issue 7): ltpd's loop (CycleClock at 250 Hz, Daemon over
// a stand-in 7-joint arm and a null bus) while a client asks for a file request on a 10-minute
// 7-joint recording (150,000 samples, 34.8 MB), two ways:
//
//   InTheCycleThread  the request done between two cycles in the cycle's thread, as ltpd did
//                     before the worker (Daemon::handle(): the cycle thread waits for the file
//                     work, exactly the time the old in-cycle code spent on it)
//   OnTheWorker       as ltpd does now: submit() between cycles, the worker does the file work,
//                     collect() answers it in a later cycle
//
// NoRequest is the same loop for 600 cycles without a request: the machine's own wake-up
// latency and misses, to tell them from the request's.
//
// Reported per run (the worst of the iterations): the cycle's worst work time (wake-up to the
// wait for the next deadline, CycleClock's statistics), the deadline misses, the worst wake-up
// latency, the longest collect() (where a replay's plan is handed over), the cycles that ran
// while the request was pending, and the request's time from asking to answer.
//
//   daemon_bench [--recording-minutes=M] [benchmark flags]   (M = 10 by default)
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <string>

#include <unistd.h>

#include <benchmark/benchmark.h>

#include "ltp/daemon/cycle_clock.hpp"
#include "ltp/daemon/daemon.hpp"
#include "ltp/teach/recording_file.hpp"
#include "stand_in_arm.hpp"

namespace {

double g_recording_minutes = 10;
std::filesystem::path g_dir;

class NullBus final : public ltp::daemon::FrameIo {
 public:
  bool receive(ltp::protocol::CanFrame&) override { return false; }
  bool send(const ltp::protocol::CanFrame&) override { return true; }
  std::string describe() const override { return "null\n"; }
};

constexpr int kJoints = 7;
constexpr double kRateHz = 250;

// The recording, written once: a slow smooth motion on every joint (so replay planning keeps a
// realistic number of waypoints) with the torque estimate's noise-like wiggle.
const std::filesystem::path& recording() {
  static const std::filesystem::path path = [] {
    g_dir =
        std::filesystem::temp_directory_path() / ("ltp_daemon_bench_" + std::to_string(::getpid()));
    std::filesystem::create_directories(g_dir);
    const auto p = g_dir / "big.ltpdemo";
    ltp::teach::DemonstrationInfo info;
    info.joint_count = kJoints;
    info.rate_hz = kRateHz;
    info.robot_name = "stand-in";
    ltp::teach::RecordingWriter w(p, info);
    const auto n = static_cast<long>(g_recording_minutes * 60 * kRateHz);
    for (long i = 0; i < n; ++i) {
      ltp::teach::Sample s;
      s.time_s = static_cast<double>(i) / kRateHz;
      for (int j = 0; j < kJoints; ++j) {
        const auto k = static_cast<std::size_t>(j);
        const double f = 0.02 + 0.005 * j;
        s.q_rad[k] = 0.5 * std::sin(2 * M_PI * f * s.time_s + j);
        s.qd_rad_s[k] = 0.5 * 2 * M_PI * f * std::cos(2 * M_PI * f * s.time_s + j);
        s.tau_ext_nm[k] = 0.1 * std::sin(37.0 * s.time_s + j);
      }
      w.append(s);
    }
    w.close();
    std::printf("recording: %ld samples (%.1f min, %d joints), %.1f MB\n", n, g_recording_minutes,
                kJoints, static_cast<double>(std::filesystem::file_size(p)) / 1e6);
    return p;
  }();
  return path;
}

struct RunFigures {
  double work_max_us = 0, work_mean_us = 0, latency_max_us = 0, collect_max_us = 0;
  uint64_t misses = 0, cycles = 0;
  int cycles_while_pending = 0;
  double request_ms = 0;
  bool ok = false;
  std::string response;
};

// One session: 10 cycles, the request, cycles until it is answered, 25 cycles more.
RunFigures run_session(const std::string& request, bool on_worker) {
  ltp::daemon::testing::StandInArm arm(kJoints);
  // The arm where the recording starts (replay without --approach needs it there).
  const auto first = ltp::teach::read_demonstration(recording());  // outside the timed loop
  for (int j = 0; j < kJoints; ++j) {
    arm.mutable_view().joints[static_cast<std::size_t>(j)].q_rad =
        first.samples.front().q_rad[static_cast<std::size_t>(j)];
  }
  NullBus bus;
  ltp::daemon::DaemonSettings s;
  s.demo_dir = g_dir;
  s.rate_hz = kRateHz;
  ltp::daemon::Daemon daemon(arm, bus, s);
  (void)daemon.handle("mode hold");
  ltp::daemon::CycleClock clock(static_cast<int64_t>(1e9 / kRateHz));
  clock.start();
  RunFigures fig;
  bool asked = false, answered = false;
  int after = 0;
  std::chrono::steady_clock::time_point asked_at{};
  const ltp::daemon::Daemon::Answer answer = [&](uint64_t, std::string r) {
    answered = true;
    fig.response = std::move(r);
    fig.request_ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - asked_at)
            .count();
  };
  // No request (the machine's own latency, the baseline): 600 cycles.
  if (request.empty()) {
    asked = answered = true;
    after = -575;
  }
  for (int cycle = 0; after < 25; ++cycle) {
    const double t = clock.wait_next();
    daemon.cycle(t);
    const auto c0 = std::chrono::steady_clock::now();
    daemon.collect(answer);
    fig.collect_max_us = std::max(
        fig.collect_max_us,
        std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - c0).count());
    if (cycle == 10 && !asked) {
      asked = true;
      asked_at = std::chrono::steady_clock::now();
      if (on_worker) {
        if (auto r = daemon.submit(1, request)) answer(1, std::move(*r));
      } else {
        answer(1, daemon.handle(request));
      }
    } else if (asked && !answered) {
      ++fig.cycles_while_pending;
    }
    if (answered) ++after;
  }
  const auto st = clock.statistics();
  fig.work_max_us = st.work_max_us;
  fig.work_mean_us = st.work_mean_us;
  fig.misses = st.deadline_misses;
  fig.latency_max_us = st.latency_max_us;
  fig.cycles = st.cycles;
  fig.ok = request.empty() || fig.response.rfind("ok", 0) == 0 ||
           fig.response.find("\nok") != std::string::npos;
  return fig;
}

void session(benchmark::State& state, const std::string& request, bool on_worker) {
  (void)recording();
  RunFigures worst;
  double request_ms_max = 0;
  for (auto _ : state) {
    const RunFigures f = run_session(request, on_worker);
    if (!f.ok) {
      state.SkipWithError(("request failed: " + f.response).c_str());
      break;
    }
    worst.work_max_us = std::max(worst.work_max_us, f.work_max_us);
    worst.misses = std::max(worst.misses, f.misses);
    worst.latency_max_us = std::max(worst.latency_max_us, f.latency_max_us);
    worst.collect_max_us = std::max(worst.collect_max_us, f.collect_max_us);
    worst.cycles_while_pending = std::max(worst.cycles_while_pending, f.cycles_while_pending);
    request_ms_max = std::max(request_ms_max, f.request_ms);
  }
  state.counters["cycle_work_max_us"] = worst.work_max_us;
  state.counters["deadline_misses"] = static_cast<double>(worst.misses);
  state.counters["latency_max_us"] = worst.latency_max_us;
  state.counters["collect_max_us"] = worst.collect_max_us;
  state.counters["cycles_while_pending"] = worst.cycles_while_pending;
  state.counters["request_ms"] = request_ms_max;
  std::filesystem::remove(g_dir / "big.csv");
}

void BM_NoRequest(benchmark::State& state) {
  session(state, "", true);
}
void BM_ExportInTheCycleThread(benchmark::State& state) {
  session(state, "export big big.csv --overwrite", false);
}
void BM_ExportOnTheWorker(benchmark::State& state) {
  session(state, "export big big.csv --overwrite", true);
}
void BM_ListInTheCycleThread(benchmark::State& state) {
  session(state, "list", false);
}
void BM_ListOnTheWorker(benchmark::State& state) {
  session(state, "list", true);
}
void BM_ReplayInTheCycleThread(benchmark::State& state) {
  session(state, "replay big", false);
}
void BM_ReplayOnTheWorker(benchmark::State& state) {
  session(state, "replay big", true);
}

BENCHMARK(BM_NoRequest)->Iterations(3)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_ExportInTheCycleThread)->Iterations(3)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_ExportOnTheWorker)->Iterations(3)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_ListInTheCycleThread)->Iterations(3)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_ListOnTheWorker)->Iterations(3)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_ReplayInTheCycleThread)->Iterations(3)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_ReplayOnTheWorker)->Iterations(3)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

int main(int argc, char** argv) {
  // Our own flag first; the rest is Google Benchmark's.
  int kept = 1;
  for (int i = 1; i < argc; ++i) {
    if (std::strncmp(argv[i], "--recording-minutes=", 20) == 0) {
      char* end = nullptr;
      g_recording_minutes = std::strtod(argv[i] + 20, &end);
      if (*end != '\0' || !(g_recording_minutes > 0.01) || g_recording_minutes > 120) {
        std::fprintf(stderr, "daemon_bench: --recording-minutes wants a number in (0.01, 120]\n");
        return 2;
      }
    } else {
      argv[kept++] = argv[i];
    }
  }
  argc = kept;
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 2;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  if (!g_dir.empty()) std::filesystem::remove_all(g_dir);
  return 0;
}
