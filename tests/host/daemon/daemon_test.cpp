// The daemon's own logic (host/daemon daemon.hpp) over a stand-in arm (stand_in_arm.hpp) and an
// in-memory bus: requests and their refusals, teach files at the host rate, save/list/export,
// replay refused far from the start, safe stop until the user re-arms.
#include <gtest/gtest.h>

#include <sys/resource.h>
#include <sys/stat.h>
#include <unistd.h>
#include <csignal>
#include <cstdio>
#include <deque>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>

#include "ltp/daemon/daemon.hpp"
#include "ltp/teach/recording_file.hpp"
#include "memory_bus.hpp"
#include "stand_in_arm.hpp"

namespace {

using ltp::daemon::Daemon;
using ltp::daemon::DaemonSettings;
using ltp::daemon::HostMode;
using ltp::daemon::testing::StandInArm;

using ltp::daemon::testing::MemoryBus;

class DaemonTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir = std::filesystem::temp_directory_path() /
          ("ltp_daemon_test_" + std::to_string(::getpid()) + "_" +
           ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir);
    settings.demo_dir = dir;
    settings.rate_hz = 250;
    daemon = std::make_unique<Daemon>(arm, bus, settings,
                                      [this](const std::string& s) { logs.push_back(s); });
  }
  void TearDown() override {
    daemon.reset();
    std::filesystem::remove_all(dir);
  }
  std::string req(const std::string& line) { return daemon->handle(line); }
  static bool ok(const std::string& r) {
    const auto last = r.rfind('\n', r.size() - 2);
    const std::string final_line = r.substr(last == std::string::npos ? 0 : last + 1);
    return final_line.rfind("ok", 0) == 0;
  }
  static bool error_kind(const std::string& r, const std::string& kind) {
    return r.find("error " + kind + " ") != std::string::npos;
  }
  // Runs cycles at the host rate from time t, moving joint 1 linearly by dq per cycle.
  void run_cycles(int count, double dq_per_cycle = 0) {
    for (int i = 0; i < count; ++i) {
      arm.mutable_view().joints[0].q_rad += dq_per_cycle;
      daemon->cycle(t);
      t += 1.0 / settings.rate_hz;
    }
  }

  StandInArm arm{3};
  MemoryBus bus;
  DaemonSettings settings;
  std::filesystem::path dir;
  std::unique_ptr<Daemon> daemon;
  std::vector<std::string> logs;
  double t = 0;
};

TEST_F(DaemonTest, CycleDrainsTheBusIntoTheArmAndSendsItsFrames) {
  for (uint32_t id = 0x201; id <= 0x203; ++id) {
    ltp::protocol::CanFrame f;
    f.id = id;
    bus.incoming.push_back(f);
  }
  daemon->cycle(0.004);
  EXPECT_EQ(arm.received, (std::vector<uint32_t>{0x201, 0x202, 0x203}));
  EXPECT_DOUBLE_EQ(arm.last_cycle_s, 0.004);
  ASSERT_EQ(bus.sent.size(), 1u);
  bus.refuse_sends = true;
  daemon->cycle(0.008);
  EXPECT_EQ(daemon->frames_dropped(), 1u);
}

TEST_F(DaemonTest, DrainIsBoundedPerCycle) {
  settings.max_frames_drained_per_cycle = 4;
  daemon = std::make_unique<Daemon>(arm, bus, settings);
  for (int i = 0; i < 10; ++i) bus.incoming.push_back(ltp::protocol::CanFrame{});
  daemon->cycle(0);
  EXPECT_EQ(arm.received.size(), 4u);
  EXPECT_EQ(bus.incoming.size(), 6u);
}

TEST_F(DaemonTest, UnknownAndMalformedRequestsAreUsageErrors) {
  EXPECT_TRUE(error_kind(req(""), "usage"));
  EXPECT_TRUE(error_kind(req("fly"), "usage"));
  EXPECT_TRUE(error_kind(req("mode"), "usage"));
  EXPECT_TRUE(error_kind(req("mode fast"), "usage"));
  EXPECT_TRUE(error_kind(req("teach go"), "usage"));
  EXPECT_TRUE(error_kind(req("status now"), "usage"));
  EXPECT_TRUE(error_kind(req("replay"), "usage"));
  EXPECT_TRUE(error_kind(req("export x"), "usage"));
  EXPECT_EQ(arm.view().mode, HostMode::off);
}

TEST_F(DaemonTest, StatusReportsJointsModeAndTiming) {
  arm.mutable_view().joints[1].q_rad = 0.25;
  ltp::daemon::CycleStatistics s;
  s.cycles = 1234;
  s.deadline_misses = 2;
  s.latency_p99_us = 42.5;
  daemon->set_cycle_statistics(s);
  const std::string r = req("status");
  ASSERT_TRUE(ok(r)) << r;
  EXPECT_NE(r.find("joints 3"), std::string::npos);
  EXPECT_NE(r.find("joint 2 node 2 ok q_rad 0.25000"), std::string::npos) << r;
  EXPECT_NE(r.find("cycles 1234 deadline_misses 2"), std::string::npos);
  EXPECT_NE(r.find("p99 42.5"), std::string::npos);
  EXPECT_NE(r.find("teach idle"), std::string::npos);
}

TEST_F(DaemonTest, TeachNeedsLeadThrough) {
  const std::string r = req("teach start");
  EXPECT_TRUE(error_kind(r, "refused")) << r;
  EXPECT_NE(r.find("mode passive"), std::string::npos);
  EXPECT_FALSE(daemon->recording());
  EXPECT_FALSE(std::filesystem::exists(daemon->demo_path("unsaved")));
}

TEST_F(DaemonTest, TeachRecordsOneSampleEveryCycleAndSaveListExportWork) {
  ASSERT_TRUE(ok(req("mode passive")));
  ASSERT_TRUE(ok(req("teach start")));
  EXPECT_TRUE(error_kind(req("teach start"), "refused"));
  EXPECT_TRUE(error_kind(req("mode hold"), "refused"));  // not while recording
  EXPECT_TRUE(error_kind(req("save early"), "refused"));
  run_cycles(250, 0.002);  // one second at 250 Hz, joint 1 moves 0.5 rad
  const std::string stop = req("teach stop");
  ASSERT_TRUE(ok(stop)) << stop;
  EXPECT_NE(stop.find("recorded 250 samples"), std::string::npos) << stop;

  const auto demo = ltp::teach::read_demonstration(daemon->demo_path("unsaved"));
  ASSERT_EQ(demo.samples.size(), 250u);
  EXPECT_EQ(demo.info.joint_count, 3);
  EXPECT_DOUBLE_EQ(demo.info.rate_hz, 250);
  EXPECT_NEAR(demo.samples[1].time_s - demo.samples[0].time_s, 0.004, 1e-12);
  EXPECT_NEAR(demo.samples.back().q_rad[0], 0.5, 1e-9);

  EXPECT_TRUE(error_kind(req("save unsaved"), "usage"));
  EXPECT_TRUE(error_kind(req("save ../escape"), "usage"));
  EXPECT_TRUE(error_kind(req("save .hidden"), "usage"));
  ASSERT_TRUE(ok(req("save pick-1")));
  EXPECT_TRUE(std::filesystem::exists(daemon->demo_path("pick-1")));
  EXPECT_FALSE(std::filesystem::exists(daemon->demo_path("unsaved")));
  EXPECT_TRUE(error_kind(req("save pick-2"), "refused"));  // nothing new recorded

  const std::string list = req("list");
  ASSERT_TRUE(ok(list));
  EXPECT_NE(list.find("pick-1 joints 3 samples 250 seconds 0.996"), std::string::npos) << list;

  const auto csv = dir / "pick.csv";
  ASSERT_TRUE(ok(req("export pick-1 pick.csv")));
  std::ifstream in(csv);
  std::string line;
  int lines = 0;
  while (std::getline(in, line)) ++lines;
  EXPECT_EQ(lines, 251);  // header + samples
  EXPECT_TRUE(error_kind(req("export nothing pick.csv"), "refused"));

  // Files only where they belong: into the export folder, by name, owner rw + group r, never
  // replacing a file unless asked, never through a link.
  struct stat st {};
  ASSERT_EQ(::stat(csv.c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0640u);
  const auto outside = std::filesystem::temp_directory_path() /
                       ("ltp_outside_" + std::to_string(::getpid()) + ".csv");
  for (const std::string& where : {outside.string(), std::string("../escape.csv"),
                                   std::string("sub/x.csv"), std::string("x.txt")}) {
    EXPECT_TRUE(error_kind(req("export pick-1 " + where), "usage")) << where;
  }
  EXPECT_FALSE(std::filesystem::exists(outside));
  EXPECT_FALSE(std::filesystem::exists(dir.parent_path() / "escape.csv"));
  const std::string again = req("export pick-1 pick.csv");
  EXPECT_TRUE(error_kind(again, "refused")) << again;
  EXPECT_NE(again.find("exists"), std::string::npos) << again;
  EXPECT_TRUE(ok(req("export pick-1 pick.csv --overwrite")));
  std::ofstream(outside) << "precious\n";
  std::filesystem::create_symlink(outside, dir / "link.csv");
  const std::string linked = req("export pick-1 link.csv --overwrite");
  EXPECT_TRUE(error_kind(linked, "refused")) << linked;
  EXPECT_NE(linked.find("symbolic link"), std::string::npos) << linked;
  std::ifstream kept(outside);
  std::string first;
  std::getline(kept, first);
  EXPECT_EQ(first, "precious");
  std::filesystem::remove(outside);
}

// A full disk while recording (issue 13's fault table). The process's file-size limit
// (RLIMIT_FSIZE, SIGXFSZ ignored) makes the recording's write() fail past 16 kB, with EFBIG
// where a full disk gives ENOSPC: the same failed write to the daemon.
TEST_F(DaemonTest, AFullDiskEndsTheRecordingKeepsWhatWasWrittenAndLeavesTheArmAlone) {
  ASSERT_TRUE(ok(req("mode active")));
  ASSERT_TRUE(ok(req("teach start")));
  rlimit saved{};
  ASSERT_EQ(::getrlimit(RLIMIT_FSIZE, &saved), 0);
  const auto saved_handler = std::signal(SIGXFSZ, SIG_IGN);
  rlimit small = saved;
  small.rlim_cur = 16 * 1024;
  ASSERT_EQ(::setrlimit(RLIMIT_FSIZE, &small), 0);
  run_cycles(1000, 0.0005);  // 4 s at 250 Hz: about 150 kB, far more than fits
  ASSERT_EQ(::setrlimit(RLIMIT_FSIZE, &saved), 0);
  std::signal(SIGXFSZ, saved_handler);

  // The arm is untouched: same mode, no safe stop, cycles went on.
  EXPECT_EQ(arm.view().mode, HostMode::active);
  EXPECT_FALSE(arm.view().safe_stop);
  const std::string status = req("status");
  EXPECT_NE(status.find("teach stopped_by_error"), std::string::npos) << status;
  EXPECT_NE(status.find("File too large"), std::string::npos) << status;
  EXPECT_NE(status.find("'ltp save NAME'"), std::string::npos) << status;
  bool logged = false;
  for (const std::string& l : logs)
    logged = logged || l.find("recording stopped: ") != std::string::npos;
  EXPECT_TRUE(logged);
  EXPECT_TRUE(error_kind(req("teach stop"), "refused"));  // nothing recording any more

  // What reached the disk is kept and reads back: whole records from the start, in order.
  ASSERT_TRUE(ok(req("save partial")));
  ltp::teach::ReadReport report;
  const ltp::teach::Demonstration demo =
      ltp::teach::read_demonstration(daemon->demo_path("partial"), &report);
  EXPECT_GT(demo.samples.size(), 50u);
  EXPECT_LT(demo.samples.size(), 1000u);
  EXPECT_LE(std::filesystem::file_size(daemon->demo_path("partial")), 16u * 1024u);
  for (std::size_t k = 0; k < demo.samples.size(); ++k) {
    ASSERT_NEAR(demo.samples[k].q_rad[0], 0.0005 * static_cast<double>(k + 1), 1e-9) << k;
  }
  EXPECT_EQ(report.damaged_spans, 0);
  std::printf("full disk at 16 kB: %zu of 1000 samples kept (%.3f s), tail dropped: %s\n",
              demo.samples.size(), demo.samples.back().time_s,
              report.dropped_reason.empty() ? "none" : report.dropped_reason.c_str());
  // And recording works again once there is room.
  ASSERT_TRUE(ok(req("teach start")));
  run_cycles(10);
  EXPECT_TRUE(ok(req("teach stop")));
}

TEST_F(DaemonTest, SavingRefusesToReplaceADemonstration) {
  ASSERT_TRUE(ok(req("mode active")));
  for (int k = 0; k < 2; ++k) {
    ASSERT_TRUE(ok(req("teach start")));
    run_cycles(10);
    ASSERT_TRUE(ok(req("teach stop")));
    const std::string r = req("save same");
    if (k == 0)
      EXPECT_TRUE(ok(r)) << r;
    else
      EXPECT_TRUE(error_kind(r, "refused")) << r;
  }
  EXPECT_TRUE(std::filesystem::exists(daemon->demo_path("unsaved")));  // the second is kept
}

// Recordings that resynchronised around damage, or hold positions no joint can take, are not
// replayed; export and list say the file is damaged (issue 14: replay and export used the part
// before the damage without a word).
TEST_F(DaemonTest, ReplayRefusesADamagedOrImplausibleFileAndExportAndListSaySo) {
  ASSERT_TRUE(ok(req("mode passive")));
  ASSERT_TRUE(ok(req("teach start")));
  run_cycles(100, 0.001);
  ASSERT_TRUE(ok(req("teach stop")));
  ASSERT_TRUE(ok(req("save move")));
  const auto file = daemon->demo_path("move");
  const ltp::teach::Demonstration good = ltp::teach::read_demonstration(file);
  {
    std::fstream f(file, std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(static_cast<std::streamoff>(ltp::teach::kHeaderSizeBytes +
                                        50 * ltp::teach::record_size_bytes(good.info.joint_count) +
                                        30));
    f.put('\x7F');
  }
  const std::string replay = req("replay move --approach");
  EXPECT_TRUE(error_kind(replay, "refused")) << replay;
  EXPECT_NE(replay.find("is damaged: 1 records skipped in 1 place from record 50"),
            std::string::npos)
      << replay;
  EXPECT_NE(arm.view().mode, HostMode::replay);
  const std::string exported = req("export move move.csv");
  EXPECT_TRUE(ok(exported)) << exported;
  EXPECT_NE(exported.find("the file is damaged"), std::string::npos) << exported;
  EXPECT_NE(req("list").find("move joints"), std::string::npos);
  EXPECT_NE(req("list").find("damaged: 1 records skipped"), std::string::npos) << req("list");

  // A whole file whose positions are not numbers.
  {
    ltp::teach::RecordingWriter w(daemon->demo_path("nan"), good.info);
    for (std::size_t k = 0; k < 10; ++k) {
      ltp::teach::Sample s = good.samples[k];
      if (k == 5) s.q_rad[0] = std::numeric_limits<double>::quiet_NaN();
      w.append(s);
    }
  }
  const std::string nan = req("replay nan --approach");
  EXPECT_TRUE(error_kind(nan, "refused")) << nan;
  EXPECT_NE(nan.find("sample 5: joint 1"), std::string::npos) << nan;
}

TEST_F(DaemonTest, ReplayRefusesFarFromTheStartUnlessAskedToApproach) {
  ASSERT_TRUE(ok(req("mode passive")));
  ASSERT_TRUE(ok(req("teach start")));
  run_cycles(250, 0.002);
  ASSERT_TRUE(ok(req("teach stop")));
  ASSERT_TRUE(ok(req("save move")));
  // The arm is at the end (joint 1 at 0.5 rad), the demonstration starts at 0.
  const std::string far = req("replay move");
  EXPECT_TRUE(error_kind(far, "refused")) << far;
  EXPECT_NE(far.find("--approach"), std::string::npos) << far;
  EXPECT_NE(arm.view().mode, HostMode::replay);

  EXPECT_TRUE(error_kind(req("replay move --speed 0"), "usage"));
  EXPECT_TRUE(error_kind(req("replay move --speed x"), "usage"));
  EXPECT_TRUE(error_kind(req("replay move --fast"), "usage"));
  EXPECT_TRUE(error_kind(req("replay missing"), "refused"));
  EXPECT_TRUE(error_kind(req("replay move --tolerance -1"), "usage"));
  EXPECT_TRUE(error_kind(req("replay move --tolerance 0.5"), "usage"));
  EXPECT_TRUE(error_kind(req("replay move --tolerance"), "usage"));
  EXPECT_NE(arm.view().mode, HostMode::replay);

  const std::string r = req("replay move --approach --speed 2");
  ASSERT_TRUE(ok(r)) << r;
  EXPECT_EQ(arm.view().mode, HostMode::replay);
  EXPECT_EQ(arm.replay_phases, 2u);  // approach + replay
  EXPECT_GT(arm.replay_duration_s, 0.5);

  // Back at the start the replay needs no approach.
  arm.mutable_view().joints[0].q_rad = 0.001;
  const std::string fine = req("replay move");
  ASSERT_TRUE(ok(fine)) << fine;
  EXPECT_EQ(arm.replay_phases, 1u);
  // A coarser waypoint tolerance keeps fewer waypoints of the same path.
  const std::string coarse = req("replay move --tolerance 0.05");
  ASSERT_TRUE(ok(coarse)) << coarse;
  const auto waypoints = [](const std::string& reply) {
    return std::stoi(reply.substr(reply.find("': ") + 3));
  };
  EXPECT_LE(waypoints(coarse), waypoints(fine)) << fine << " / " << coarse;
}

TEST_F(DaemonTest, ReplayRefusesWhileAJointIsMissing) {
  ASSERT_TRUE(ok(req("mode passive")));
  ASSERT_TRUE(ok(req("teach start")));
  run_cycles(20);
  ASSERT_TRUE(ok(req("teach stop")));
  arm.mutable_view().joints[2].missing = true;
  const std::string r = req("replay unsaved");
  EXPECT_TRUE(error_kind(r, "refused"));
  EXPECT_NE(r.find("joint 3"), std::string::npos) << r;
}

TEST_F(DaemonTest, SafeStopStopsRecordingRefusesModesUntilRearm) {
  ASSERT_TRUE(ok(req("mode passive")));
  ASSERT_TRUE(ok(req("teach start")));
  run_cycles(5);
  auto& v = arm.mutable_view();
  v.safe_stop = true;
  v.mode = HostMode::safe_stop;
  v.first_missing_joint = 1;
  v.joints[1].missing = true;
  run_cycles(1);
  EXPECT_FALSE(daemon->recording());
  ASSERT_FALSE(logs.empty());
  bool reported = false;
  for (const auto& l : logs)
    reported = reported || l.find("joint 2 (CAN node 2) stopped answering") != std::string::npos;
  EXPECT_TRUE(reported);
  EXPECT_NE(req("status").find("safe_stop yes missing_joint 2"), std::string::npos);
  EXPECT_TRUE(error_kind(req("mode active"), "refused"));
  EXPECT_TRUE(error_kind(req("teach start"), "refused"));
  // The joint answers again: still stopped until the user re-arms.
  v.joints[1].missing = false;
  run_cycles(10);
  EXPECT_TRUE(arm.view().safe_stop);
  const std::string r = req("rearm");
  ASSERT_TRUE(ok(r)) << r;
  EXPECT_EQ(arm.rearms, 1);
  EXPECT_TRUE(ok(req("mode active")));
  EXPECT_TRUE(error_kind(req("rearm"), "refused"));  // not in safe stop any more
}

TEST_F(DaemonTest, RearmRefusedWhileAJointIsStillMissing) {
  auto& v = arm.mutable_view();
  v.safe_stop = true;
  v.joints[0].missing = true;
  const std::string r = req("rearm");
  EXPECT_TRUE(error_kind(r, "refused"));
  EXPECT_NE(r.find("joint 1 still does not answer"), std::string::npos);
  EXPECT_EQ(arm.rearms, 0);
}

TEST_F(DaemonTest, AdmittanceShowsAndSetsAllOrNothing) {
  const std::string shown = req("admittance");
  ASSERT_TRUE(ok(shown));
  EXPECT_NE(shown.find("inertia_scale 1"), std::string::npos);
  EXPECT_TRUE(error_kind(req("admittance damping"), "usage"));
  EXPECT_TRUE(error_kind(req("admittance damping abc"), "usage"));
  EXPECT_TRUE(error_kind(req("admittance inertia_scale 2 nonsense 1"), "refused"));
  EXPECT_NE(req("admittance").find("inertia_scale 1\n"), std::string::npos);  // unchanged
  ASSERT_TRUE(ok(req("admittance inertia_scale 2 damping 3")));
  EXPECT_NE(req("admittance").find("damping 3"), std::string::npos);
}

TEST_F(DaemonTest, StopEndsRecordingAndHolds) {
  ASSERT_TRUE(ok(req("mode active")));
  ASSERT_TRUE(ok(req("teach start")));
  run_cycles(3);
  const std::string r = req("stop");
  ASSERT_TRUE(ok(r)) << r;
  EXPECT_FALSE(daemon->recording());
  EXPECT_EQ(arm.view().mode, HostMode::hold);
}

TEST_F(DaemonTest, ShutdownIsRequested) {
  EXPECT_FALSE(daemon->shutdown_requested());
  EXPECT_TRUE(ok(req("shutdown")));
  EXPECT_TRUE(daemon->shutdown_requested());
}

TEST(DaemonSettingsTest, BadSettingsAreRejected) {
  StandInArm arm(1);
  MemoryBus bus;
  DaemonSettings s;
  s.demo_dir = "/nonexistent/ltp/demos";
  EXPECT_THROW(Daemon(arm, bus, s), std::invalid_argument);
  s.demo_dir = std::filesystem::temp_directory_path();
  s.rate_hz = 0;
  EXPECT_THROW(Daemon(arm, bus, s), std::invalid_argument);
}

TEST(DemoNames, Validation) {
  EXPECT_TRUE(ltp::daemon::valid_demo_name("pick_and_place-2.v1"));
  EXPECT_FALSE(ltp::daemon::valid_demo_name(""));
  EXPECT_FALSE(ltp::daemon::valid_demo_name("a/b"));
  EXPECT_FALSE(ltp::daemon::valid_demo_name(".x"));
  EXPECT_FALSE(ltp::daemon::valid_demo_name("unsaved"));
  EXPECT_FALSE(ltp::daemon::valid_demo_name(std::string(65, 'a')));
  EXPECT_FALSE(ltp::daemon::valid_demo_name("a b"));
}

}  // namespace
