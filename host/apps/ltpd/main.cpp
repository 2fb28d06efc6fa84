// ltpd: the lead-through programming daemon. Loads a robot, opens a SocketCAN interface and
// runs the host coordinator on absolute deadlines; controlled through a Unix domain socket by
// the `ltp` tool (docs/daemon.md).
//
//   ltpd --robot FILE --interface IF [--classic] [--rate HZ] [--socket PATH] [--demos DIR]
// [--exports DIR]
//        [--fifo PRIORITY] [--mlock] [--missing-after CYCLES] [--stats-every S] [--duration S]
//        [--keep-board-parameters]
//
// Before it arms anything, ltpd proves that every board runs the parameter block the robot
// config designs for it (checks it over CAN, writes it where it differs, reads it back), and
// again after every safe stop (daemon/board_configuration.hpp); --keep-board-parameters leaves
// the boards as they are (boards configured by other means), and says so in the log.
//
// Exit statuses: 0 stopped by SIGTERM/SIGINT, `ltp shutdown` or --duration; 1 it could not
// start (robot, interface, socket: the message says which); 2 bad usage.
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "ltp/can/socketcan_port.hpp"
#include "ltp/daemon/control_socket.hpp"
#include "ltp/daemon/coordinator_arm.hpp"
#include "ltp/daemon/cycle_clock.hpp"
#include "ltp/daemon/daemon.hpp"
#include "ltp/daemon/realtime.hpp"
#include "ltp/host/model_loader.hpp"
#include "ltp/program_options.hpp"
#include "ltp/protocol/messages.hpp"

namespace {

volatile std::sig_atomic_t g_stop = 0;
void on_signal(int) {
  g_stop = 1;
}

void usage(std::FILE* out) {
  std::fprintf(
      out,
      "usage: ltpd --robot FILE --interface IF [options]\n"
      "  --robot FILE          robot config (models/*/*.yaml) or URDF\n"
      "  --interface IF        SocketCAN interface (can0, vcan0)\n"
      "  --classic             classic CAN frames (default: CAN FD)\n"
      "  --rate HZ             host cycle rate (default: the robot config's host cycle)\n"
      "  --socket PATH         control socket (default %s)\n"
      "  --demos DIR           demonstration folder (default: the working folder)\n"
      "  --exports DIR         where `ltp export` writes its CSV files (default: the demonstration "
      "folder)\n"
      "  --fifo PRIORITY       SCHED_FIFO at PRIORITY (1..99; needs CAP_SYS_NICE)\n"
      "  --mlock               lock memory (needs CAP_IPC_LOCK)\n"
      "  --missing-after N     cycles without a joint's state before safe stop (default 20)\n"
      "  --stats-every S       print cycle statistics every S seconds (default 0: at exit)\n"
      "  --duration S          stop after S seconds (tests)\n"
      "  --keep-board-parameters  do not check or download the boards' parameter blocks\n",
      ltp::daemon::default_socket_path().c_str());
}

void log_line(const std::string& s) {
  std::fprintf(stderr, "ltpd: %s\n", s.c_str());
  std::fflush(stderr);
}

std::optional<double> number(std::string_view s) {
  char* end = nullptr;
  const std::string str(s);
  const double v = std::strtod(str.c_str(), &end);
  if (str.empty() || *end != '\0') return std::nullopt;
  return v;
}

// The SocketCAN port as the daemon's bus. A socket error (the interface went down) is reported
// once per change and the cycle goes on: the joints then go missing and the arm stops safely.
class PortIo final : public ltp::daemon::FrameIo {
 public:
  explicit PortIo(ltp::can::SocketCanPort& port) : port_(port) {}
  bool receive(ltp::protocol::CanFrame& f) override {
    try {
      const bool got = port_.receive(f);
      error_reported_ = false;
      return got;
    } catch (const ltp::can::CanError& e) {
      report(e.what());
      return false;
    }
  }
  bool send(const ltp::protocol::CanFrame& f) override {
    try {
      return port_.send(f);
    } catch (const ltp::can::CanError& e) {
      report(e.what());
      return false;
    }
  }
  std::string describe() const override {
    const auto& c = port_.counters();
    std::string s = port_.interface() + (port_.fd() ? " fd" : " classic") + " rx " +
                    std::to_string(c.frames_received) + " tx " + std::to_string(c.frames_sent) +
                    " tx_queue_full " + std::to_string(c.send_queue_full) + " error_frames " +
                    std::to_string(c.error_frames) + " rejected " +
                    std::to_string(c.rejected_frames) + " rx_queue_drops " +
                    std::to_string(c.receive_queue_drops);
    if (!port_.last_error_frame().empty()) s += " last_error " + port_.last_error_frame();
    return s;
  }

 private:
  void report(const std::string& what) {
    if (!error_reported_) log_line("bus: " + what);
    error_reported_ = true;
  }
  ltp::can::SocketCanPort& port_;
  bool error_reported_ = false;
};

void print_statistics(const ltp::daemon::CycleStatistics& s, uint64_t dropped) {
  std::fprintf(stderr,
               "ltpd: cycles %llu period_us %.1f deadline_misses %llu latency_us min %.1f mean "
               "%.1f max %.1f p99 %.1f "
               "work_us mean %.1f max %.1f p99 %.1f frames_dropped %llu\n",
               static_cast<unsigned long long>(s.cycles), s.period_s * 1e6,
               static_cast<unsigned long long>(s.deadline_misses), s.latency_min_us,
               s.latency_mean_us, s.latency_max_us, s.latency_p99_us, s.work_mean_us, s.work_max_us,
               s.work_p99_us, static_cast<unsigned long long>(dropped));
  std::fflush(stderr);
}

}  // namespace

int main(int argc, char** argv) {
  std::string robot_path, interface, socket_path = ltp::daemon::default_socket_path(), demos = ".",
                                     exports;
  bool classic = false, mlock = false, keep_board_parameters = false;
  double rate_hz = 0, stats_every_s = 0, duration_s = 0;
  int fifo = 0, missing_after = 20;
  const std::vector<std::string_view> args(argv + 1, argv + argc);
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string_view a = args[i];
    auto value = [&]() -> std::optional<std::string_view> {
      if (i + 1 >= args.size()) return std::nullopt;
      return args[++i];
    };
    auto num = [&](double& out, double lo, double hi) {
      const auto v = value();
      const auto n = v ? number(*v) : std::nullopt;
      if (!n || *n < lo || *n > hi) {
        std::fprintf(stderr, "ltpd: %.*s wants a number in [%g, %g]\n", static_cast<int>(a.size()),
                     a.data(), lo, hi);
        std::exit(2);
      }
      out = *n;
    };
    auto text = [&](std::string& out) {
      const auto v = value();
      if (!v) {
        std::fprintf(stderr, "ltpd: %.*s wants a value\n", static_cast<int>(a.size()), a.data());
        std::exit(2);
      }
      out = std::string(*v);
    };
    double d = 0;
    if (const auto status = ltp::cli::standard_option(a, "ltpd", usage)) {
      return *status;
    } else if (a == "--robot")
      text(robot_path);
    else if (a == "--interface")
      text(interface);
    else if (a == "--socket")
      text(socket_path);
    else if (a == "--demos")
      text(demos);
    else if (a == "--exports")
      text(exports);
    else if (a == "--classic")
      classic = true;
    else if (a == "--mlock")
      mlock = true;
    else if (a == "--keep-board-parameters")
      keep_board_parameters = true;
    else if (a == "--rate")
      num(rate_hz, 10, 10000);
    else if (a == "--stats-every")
      num(stats_every_s, 0, 86400);
    else if (a == "--duration")
      num(duration_s, 0, 1e9);
    else if (a == "--fifo") {
      num(d, 1, 99);
      fifo = static_cast<int>(d);
    } else if (a == "--missing-after") {
      num(d, 2, 10000);
      missing_after = static_cast<int>(d);
    } else {
      std::fprintf(stderr, "ltpd: unknown option '%.*s'\n", static_cast<int>(a.size()), a.data());
      usage(stderr);
      return 2;
    }
  }
  if (robot_path.empty() || interface.empty()) {
    usage(stderr);
    return 2;
  }

  try {
    const ltp::host::LoadedRobot robot = ltp::host::load_robot(robot_path);
    for (const auto& w : robot.warnings) log_line("robot: " + w);
    if (rate_hz == 0) rate_hz = 1.0 / robot.model.host_cycle_s;

    ltp::coordinator::CoordinatorSettings cs;
    cs.profile = classic ? ltp::protocol::Profile::classic : ltp::protocol::Profile::fd;
    cs.cycle_s = 1.0 / rate_hz;
    cs.missing_after_cycles = missing_after;
    if (keep_board_parameters)
      log_line(
          "--keep-board-parameters: the boards' parameter blocks are neither checked nor sent");
    ltp::daemon::CoordinatorArm arm(robot, cs, !keep_board_parameters);

    ltp::can::PortOptions po;
    po.fd = !classic;
    ltp::can::SocketCanPort port(interface, po);
    // Only what the host decodes: states, fault reports, emergency stops, parameter responses.
    const ltp::can::IdFilter filters[] = {
        {ltp::protocol::kIdEmergencyStop, 0x7FF},
        {ltp::protocol::kIdFaultReportBase, 0x7F0},
        {ltp::protocol::kIdStateBase, 0x7F0},
        {ltp::protocol::kIdParameterResponseBase, 0x7F0},
    };
    port.set_filters(filters);
    PortIo io(port);

    ltp::daemon::DaemonSettings ds;
    ds.demo_dir = demos;
    ds.export_dir = exports;
    ds.rate_hz = rate_hz;
    ltp::daemon::Daemon daemon(arm, io, ds, log_line);
    ltp::daemon::ControlServer server(socket_path);

    // After the daemon (and its file worker thread) exists: SCHED_FIFO applies to this, the
    // cycle thread, alone; the worker keeps the normal scheduler (file_worker.hpp).
    if (mlock) {
      if (const std::string w = ltp::daemon::lock_memory(); !w.empty()) log_line("warning: " + w);
    }
    if (fifo > 0) {
      if (const std::string w = ltp::daemon::apply_fifo_priority(fifo); !w.empty())
        log_line("warning: " + w);
    }
    std::signal(SIGTERM, on_signal);
    std::signal(SIGINT, on_signal);
    std::signal(SIGPIPE, SIG_IGN);

    log_line("robot " + robot.model.name + " (" + std::to_string(arm.joint_count()) +
             " joints) on " + interface + (classic ? " classic" : " fd") + " at " +
             std::to_string(rate_hz) + " Hz; control socket " + socket_path);
    ltp::daemon::CycleClock clock(static_cast<int64_t>(1e9 / rate_hz + 0.5));
    clock.start();
    // Requests start in this thread between cycles; the file requests' work (save, list,
    // export, replay's read and planning) runs in the daemon's worker thread and is answered
    // by collect() in a later cycle, so no file sits in a cycle.
    // Made once: the loop converts no lambda (and allocates no std::function) per cycle.
    const ltp::daemon::ControlServer::DeferringHandler handler =
        [&](ltp::daemon::ControlServer::RequestId id, std::string_view line) {
          daemon.set_cycle_statistics(clock.statistics());
          return daemon.submit(id, line);
        };
    const ltp::daemon::Daemon::Answer answer = [&](ltp::daemon::Daemon::RequestId id,
                                                   std::string response) {
      (void)server.answer(id, response);  // false: that client has gone
    };
    double next_stats_s = stats_every_s;
    double t = 0;
    while (!g_stop && !daemon.shutdown_requested() && (duration_s == 0 || t < duration_s)) {
      t = clock.wait_next();
      daemon.cycle(t);
      daemon.collect(answer);
      server.poll(handler);
      if (stats_every_s > 0 && t >= next_stats_s) {
        print_statistics(clock.statistics(), daemon.frames_dropped());
        next_stats_s += stats_every_s;
      }
    }
    // The file request running finishes (the cycles have ended), queued ones are answered
    // "shutting down"; what the sockets take of the answers is written before they close.
    daemon.stop_worker();
    daemon.collect(answer);
    server.flush_all();
    print_statistics(clock.statistics(), daemon.frames_dropped());
    log_line("stopped");
    return 0;
  } catch (const std::exception& e) {
    log_line(e.what());
    return 1;
  }
}
