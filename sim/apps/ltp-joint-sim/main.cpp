// ltp-joint-sim: the simulated arm (sim/loop SimulatedArm: the plant and the real firmware,
// one JointNode per joint) as a separate process on a SocketCAN interface, so that ltpd talks
// to it over the kernel's CAN stack exactly as to boards (docs/daemon.md).
//
//   ltp-joint-sim --robot FILE --plant FILE --interface IF [--classic] [--initial Q1,..,Qn]
//                 [--hand-delay S] [--silence JOINT:FROM_S:UNTIL_S] [--duration S]
//                 [--silence-on-signal JOINT:SECONDS] [--tick-rate HZ] [--watchdog-ms MS]
//                 [--pd-bandwidth RAD_S] [--corrupt-block-on-signal JOINT]
//   ltp-joint-sim --robot FILE --plant FILE --bench SECONDS     (speed without a bus)
//
// Time: once per board tick of CLOCK_MONOTONIC the process hands each frame received since the
// last pass to the joints at the arm time it arrived (the kernel's receive stamp), advances the
// arm to the wall clock and sends the frames the joints queued. A pass that comes late (a late
// wake-up) is made up, so the arm's time follows the wall clock as a real arm's does; a stall
// longer than 50 ms is not: the arm's time slips by it (reported at exit with the worst lag).
//
// The operator's hand is the plant config's `hand:`; --hand-delay shifts its script later (so
// a test can start the daemon first). --silence makes one joint stop sending in a time window
// (a joint that stops answering, then comes back); --silence-on-signal does the same for
// SECONDS from the moment the process gets SIGUSR1 (a test's trigger). SIGUSR2 prints the
// plant's true joint positions now, "q_rad t_s q1 ... qn" on stdout (the test's independent
// check of where the arm really is). Board tick rate: the robot config's board_tick_s unless
// --tick-rate is given. --pd-bandwidth sets the boards' position loop (Kp = J w^2, Kd = 2 J w
// with J the joint's inertia; default the simulator's 30 rad/s). --corrupt-block-on-signal
// makes one joint's board, from the moment the process gets SIGHUP, store every block it is
// given with one bit of kp_nm_rad flipped (a board whose flash corrupts what it keeps): the
// test of ltpd's read-back, which must name the joint and the field and refuse to arm.
//
// Exit: 0 after --duration or SIGTERM/SIGINT, printing the final true joint positions as
// "final_q_rad q1 ... qn"; 1 when it cannot start (the message says why); 2 bad usage.
#include <algorithm>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <exception>
#include <optional>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "ltp/can/socketcan_port.hpp"
#include "ltp/host/model_loader.hpp"
#include "ltp/program_options.hpp"
#include "ltp/protocol/messages.hpp"
#include "ltp/sim/loop/simulated_arm.hpp"
#include "ltp/sim/plant/plant_config.hpp"

namespace {

volatile std::sig_atomic_t g_stop = 0;
volatile std::sig_atomic_t g_silence_requested = 0;
volatile std::sig_atomic_t g_print_requested = 0;
volatile std::sig_atomic_t g_corrupt_requested = 0;
void on_signal(int) {
  g_stop = 1;
}
void on_usr1(int) {
  g_silence_requested = 1;
}
void on_hup(int) {
  g_corrupt_requested = 1;
}
void on_usr2(int) {
  g_print_requested = 1;
}

int64_t now_ns() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<int64_t>(ts.tv_sec) * 1000000000 + ts.tv_nsec;
}

int64_t realtime_ns() {
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<int64_t>(ts.tv_sec) * 1000000000 + ts.tv_nsec;
}

void sleep_until_ns(int64_t t) {
  timespec ts{static_cast<time_t>(t / 1000000000), static_cast<long>(t % 1000000000)};
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) != 0) {
  }
}

void print_usage(std::FILE* out) {
  std::fprintf(
      out,
      "usage: ltp-joint-sim --robot FILE --plant FILE --interface IF [--classic] [--initial "
      "Q1,..,Qn]\n"
      "                     [--hand-delay S] [--silence JOINT:FROM_S:UNTIL_S] [--duration S] "
      "[--tick-rate HZ]\n"
      "                     [--silence-on-signal JOINT:SECONDS] [--watchdog-ms MS] [--pd-bandwidth "
      "RAD_S]\n"
      "                     [--corrupt-block-on-signal JOINT]   (SIGHUP: that board flips a bit of "
      "its stored kp)\n"
      "       ltp-joint-sim --robot FILE --plant FILE --bench SECONDS   (speed without a bus)\n"
      "       ltp-joint-sim --help | --version\n");
}

[[noreturn]] void bad_usage(const std::string& why) {
  std::fprintf(stderr, "ltp-joint-sim: %s\n", why.c_str());
  print_usage(stderr);
  std::exit(2);
}

double to_number(const std::string& s, const char* what) {
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (s.empty() || *end != '\0') bad_usage(std::string(what) + ": '" + s + "' is not a number");
  return v;
}

std::vector<double> split_numbers(const std::string& s, char sep, const char* what) {
  std::vector<double> out;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, sep)) out.push_back(to_number(item, what));
  return out;
}

struct Silence {
  int joint = -1;  // model index
  double from_s = 0, until_s = 0;
};

}  // namespace

int main(int argc, char** argv) {
  std::string robot_path, plant_path, interface, initial;
  bool classic = false;
  double hand_delay_s = 0, duration_s = 0, tick_rate_hz = 0;
  std::vector<Silence> silences;
  Silence on_signal_silence;  // joint -1: none; until_s - from_s: its length
  double bench_s = 0;
  double watchdog_ms = 0;  // 0: the boards' default
  int corrupt_joint = -1;  // --corrupt-block-on-signal, from 0
  bool corrupting = false;
  int32_t corrupted_kp_raw = INT32_MIN;
  double pd_bandwidth_rad_s = 0;  // 0: the simulator's default
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) bad_usage(a + " wants a value");
      return argv[++i];
    };
    if (a == "--robot")
      robot_path = value();
    else if (a == "--plant")
      plant_path = value();
    else if (a == "--interface")
      interface = value();
    else if (a == "--classic")
      classic = true;
    else if (a == "--initial")
      initial = value();
    else if (a == "--hand-delay")
      hand_delay_s = to_number(value(), "--hand-delay");
    else if (a == "--duration")
      duration_s = to_number(value(), "--duration");
    else if (a == "--tick-rate")
      tick_rate_hz = to_number(value(), "--tick-rate");
    else if (a == "--silence") {
      const auto v = split_numbers(value(), ':', "--silence");
      if (v.size() != 3 || v[0] < 1 || v[2] <= v[1])
        bad_usage("--silence wants JOINT:FROM_S:UNTIL_S (joint from 1)");
      silences.push_back({static_cast<int>(v[0]) - 1, v[1], v[2]});
    } else if (a == "--silence-on-signal") {
      const auto v = split_numbers(value(), ':', "--silence-on-signal");
      if (v.size() != 2 || v[0] < 1 || v[1] <= 0)
        bad_usage("--silence-on-signal wants JOINT:SECONDS (joint from 1)");
      on_signal_silence = {static_cast<int>(v[0]) - 1, 0, v[1]};
    } else if (a == "--pd-bandwidth") {
      pd_bandwidth_rad_s = to_number(value(), "--pd-bandwidth");
      if (!(pd_bandwidth_rad_s > 0 && pd_bandwidth_rad_s <= 200))
        bad_usage("--pd-bandwidth wants rad/s in (0, 200]");
    } else if (a == "--corrupt-block-on-signal") {
      corrupt_joint = static_cast<int>(to_number(value(), "--corrupt-block-on-signal")) - 1;
      if (corrupt_joint < 0) bad_usage("--corrupt-block-on-signal wants a joint number from 1");
    } else if (a == "--watchdog-ms") {
      watchdog_ms = to_number(value(), "--watchdog-ms");
      if (watchdog_ms < 1 || watchdog_ms > 1000)
        bad_usage("--watchdog-ms wants 1..1000 (what the firmware takes)");
    } else if (a == "--bench") {
      bench_s = to_number(value(), "--bench");
      if (bench_s <= 0) bad_usage("--bench wants seconds > 0");
    } else if (const auto status = ltp::cli::standard_option(a, "ltp-joint-sim", print_usage)) {
      return *status;
    } else {
      bad_usage("unknown option '" + a + "'");
    }
  }
  if (robot_path.empty() || plant_path.empty() || (interface.empty() && bench_s == 0)) {
    bad_usage("--robot, --plant and --interface are required");
  }
  if (hand_delay_s < 0 || duration_s < 0 ||
      (tick_rate_hz != 0 && (tick_rate_hz < 100 || tick_rate_hz > 40000))) {
    bad_usage("a time or rate is out of range");
  }

  try {
    const ltp::host::LoadedRobot robot = ltp::host::load_robot(robot_path);
    ltp::sim::PlantParameters plant = ltp::sim::load_plant_config(plant_path);
    if (plant.hand) {
      for (auto& w : plant.hand->waypoints) w.time_s += hand_delay_s;
    }
    const int n = robot.model.coordinates();
    Eigen::VectorXd q0 = Eigen::VectorXd::Zero(n);
    if (!initial.empty()) {
      const auto v = split_numbers(initial, ',', "--initial");
      if (static_cast<int>(v.size()) != robot.model.actuated_joints()) {
        bad_usage("--initial has " + std::to_string(v.size()) + " values, the robot " +
                  std::to_string(robot.model.actuated_joints()) + " joints");
      }
      for (std::size_t j = 0; j < v.size(); ++j)
        q0[robot.model.base_coordinates + static_cast<int>(j)] = v[j];
    }
    for (const auto& s : silences) {
      if (s.joint >= robot.model.actuated_joints())
        bad_usage("--silence: no joint " + std::to_string(s.joint + 1));
    }
    if (on_signal_silence.joint >= robot.model.actuated_joints())
      bad_usage("--silence-on-signal: no such joint");
    if (corrupt_joint >= robot.model.actuated_joints())
      bad_usage("--corrupt-block-on-signal: no such joint");
    if (tick_rate_hz == 0) tick_rate_hz = 1.0 / robot.model.board_tick_s;
    ltp::sim::SimulatedArmSettings settings;
    settings.profile = classic ? ltp::protocol::Profile::classic : ltp::protocol::Profile::fd;
    // The boards start with the blocks the robot config designs (as boards whose flash holds
    // the config's last download); ltpd checks them over the bus and re-sends what differs.
    settings.board = robot.model.board;
    settings.board.tick_rate_hz = static_cast<uint32_t>(tick_rate_hz);
    if (pd_bandwidth_rad_s > 0) settings.board.pd_bandwidth_rad_s = pd_bandwidth_rad_s;
    if (watchdog_ms > 0) settings.board.watchdog_timeout_ms = watchdog_ms;
    ltp::sim::SimulatedArm arm(robot.model, plant, q0, settings);

    if (bench_s > 0) {
      // No bus: how fast the arm runs here (the joints get no host data: they stay off).
      const int64_t b0 = now_ns();
      arm.advance_to(static_cast<uint64_t>(bench_s * 1e9));
      const double wall = static_cast<double>(now_ns() - b0) * 1e-9;
      std::printf("bench: %.3f s of arm time in %.3f s: %.2fx real time\n", bench_s, wall,
                  bench_s / wall);
      return 0;
    }
    ltp::can::PortOptions po;
    po.fd = !classic;
    po.timestamps = true;  // each frame reaches the joints at its arrival time (the loop)
    ltp::can::SocketCanPort port(interface, po);
    // What a joint decodes: emergency stop, mode commands, sync, references, parameter requests.
    const ltp::can::IdFilter filters[] = {
        {ltp::protocol::kIdEmergencyStop, 0x7FF},
        {ltp::protocol::kIdModeCommand, 0x7FF},
        {ltp::protocol::kIdSync, 0x7FF},
        {ltp::protocol::kIdReferenceFdBase, 0x7C0},
        {ltp::protocol::kIdParameterRequestBase, 0x7F0},
    };
    port.set_filters(filters);

    std::signal(SIGTERM, on_signal);
    std::signal(SIGINT, on_signal);
    std::signal(SIGUSR1, on_usr1);
    std::signal(SIGHUP, on_hup);
    std::signal(SIGUSR2, on_usr2);
    std::fprintf(stderr,
                 "ltp-joint-sim: %s, %d joints on %s (%s), boards at %.0f Hz, plant step %.0f us\n",
                 robot.model.name.c_str(), robot.model.actuated_joints(), interface.c_str(),
                 classic ? "classic" : "fd", tick_rate_hz, plant.step_s * 1e6);
    std::fflush(stderr);

    // One pass per board tick (the joints act on frames at their ticks: passing them more
    // often changes nothing, and in the emulated VM every wake-up costs).
    const int64_t pass_ns =
        std::max<int64_t>(250000, static_cast<int64_t>(std::llround(1e9 / tick_rate_hz)));
    const int64_t began = now_ns();
    int64_t start = began;  // the wall time of arm time 0 (moved on by a slip)
    int64_t slipped_ns = 0;
    uint64_t slips = 0;
    int64_t max_lag_ns = 0;
    double max_lag_at_s = 0;  // arm time of the worst lag
    uint64_t rx = 0, tx = 0, tx_full = 0, silenced = 0, superseded_states = 0,
             stamps_in_the_future = 0;
    ltp::protocol::CanFrame frame;
    ltp::sim::TimedFrame out;
    // What the joints queued in this pass (their states, parameter answers), sent at its end
    // but for a silenced joint's. A pass that caught up over several host cycles has a state of
    // a joint for each of their Syncs: only the newest goes out, as the older ones are late
    // already, and a burst of them is what the host rightly takes for a second transmitter on
    // the joint's identifier.
    std::vector<ltp::sim::TimedFrame> pending;
    const auto collect = [&] {
      const double now_s = static_cast<double>(arm.now_ns()) * 1e-9;
      while (arm.next_transmit(out)) {
        bool quiet = false;
        for (const auto& s : silences)
          quiet = quiet || (out.joint == s.joint && now_s >= s.from_s && now_s < s.until_s);
        if (quiet) {
          ++silenced;
          continue;
        }
        pending.push_back(out);
      }
    };
    const auto is_state = [](const ltp::protocol::CanFrame& f) {
      return f.id > ltp::protocol::kIdStateBase &&
             f.id <= ltp::protocol::kIdStateBase + ltp::protocol::kMaxJoints;
    };
    const auto send_pending = [&] {
      for (std::size_t k = 0; k < pending.size(); ++k) {
        bool superseded = false;
        if (is_state(pending[k].frame)) {
          for (std::size_t later = k + 1; later < pending.size() && !superseded; ++later) {
            superseded = pending[later].frame.id == pending[k].frame.id;
          }
        }
        if (superseded) {
          ++superseded_states;
          continue;
        }
        if (port.send(pending[k].frame))
          ++tx;
        else
          ++tx_full;
      }
      pending.clear();
    };
    while (!g_stop) {
      const int64_t wall = now_ns() - began;
      if (duration_s > 0 && static_cast<double>(wall) * 1e-9 >= duration_s) break;
      // The arm's time follows the wall clock, and each frame reaches the joints at the arm time
      // of its arrival (the kernel's stamp), however late this pass runs. In the emulated VM
      // wake-ups come late all the time: an arm that let them slip ran at 0.6 to 0.16 of the wall
      // clock (19 Dec), so the host's admittance, integrated on the wall clock, moved it up to 6
      // times too fast (the released arm hunted by 0.6 rad). A stall longer than kSlipAfterNs
      // is not made up: the arm's time is re-anchored (counted as slipped), because a catch-up
      // that long would send the states of several Syncs at once, which the host rightly takes
      // for a second transmitter on the joints' identifiers.
      constexpr int64_t kSlipAfterNs = 50000000;
      const int64_t late_ns = (now_ns() - start) - static_cast<int64_t>(arm.now_ns());
      if (late_ns > kSlipAfterNs) {
        start += late_ns - pass_ns;
        slipped_ns += late_ns - pass_ns;
        ++slips;
        if (slips <=
            20) {  // each one named (a test's failure is then explained), then only counted
          std::fprintf(
              stderr,
              "ltp-joint-sim: stalled %.1f ms at arm time %.3f s: the arm's time slipped by it\n",
              static_cast<double>(late_ns) * 1e-6, static_cast<double>(arm.now_ns()) * 1e-9);
          std::fflush(stderr);
        }
      }
      // Only the frames that had arrived when the pass began: on a busy machine new ones keep
      // coming while the arm catches up to each, and a pass that drained them all could run on
      // for longer than the host's missing-joint limit without sending a state (the likely cause
      // of two VM runs that stopped at the replay's start on 19 Dec, every joint "stopped
      // answering" while ltpd planned the replay on its worker and no stall was logged).
      const int64_t pass_began_ns = now_ns() - start;
      const int64_t realtime_minus_monotonic_ns = realtime_ns() - now_ns();
      int64_t arrival_realtime_ns = 0;
      while (port.receive(frame, &arrival_realtime_ns)) {
        int64_t arrival_ns = arrival_realtime_ns - realtime_minus_monotonic_ns - start;
        // No frame arrives in the future: a stamp beyond now (the realtime clock stepped, as the
        // emulated VM's may) would make the arm run ahead alone, answering no Sync meanwhile.
        const int64_t received_ns = now_ns() - start;
        if (arrival_ns > received_ns) {
          arrival_ns = received_ns;
          ++stamps_in_the_future;
        }
        if (arrival_realtime_ns > 0 && arrival_ns > static_cast<int64_t>(arm.now_ns())) {
          arm.advance_to(static_cast<uint64_t>(arrival_ns));
          collect();
        }
        arm.deliver(frame);
        ++rx;
        if (arrival_realtime_ns > 0 && arrival_ns >= pass_began_ns)
          break;  // the next pass takes the rest
      }
      const int64_t behind_ns = (now_ns() - start) - static_cast<int64_t>(arm.now_ns());
      arm.advance_to(arm.now_ns() +
                     static_cast<uint64_t>(std::max(behind_ns / pass_ns * pass_ns, pass_ns)));
      const double t_s = static_cast<double>(arm.now_ns()) * 1e-9;
      if (g_silence_requested && on_signal_silence.joint >= 0) {
        g_silence_requested = 0;
        silences.push_back({on_signal_silence.joint, t_s, t_s + on_signal_silence.until_s});
        std::fprintf(stderr, "ltp-joint-sim: joint %d silent from %.3f s for %.3f s\n",
                     on_signal_silence.joint + 1, t_s, on_signal_silence.until_s);
        std::fflush(stderr);
      }
      if (g_print_requested) {
        g_print_requested = 0;
        std::printf("q_rad %.4f", t_s);
        const Eigen::VectorXd& qt = arm.plant().position();
        for (int j = robot.model.base_coordinates; j < n; ++j) std::printf(" %.6f", qt[j]);
        std::printf("\n");
        std::fflush(stdout);
      }
      if (g_corrupt_requested && corrupt_joint >= 0 && !corrupting) {
        g_corrupt_requested = 0;
        corrupting = true;
        std::fprintf(
            stderr,
            "ltp-joint-sim: joint %d's board now stores kp_nm_rad with its lowest bit flipped\n",
            corrupt_joint + 1);
        std::fflush(stderr);
      }
      if (corrupting) {
        // Whatever block the board was last given, what it keeps has kp's lowest bit flipped
        // (applied once per block: a block equal to the last corrupted one is left alone).
        ltp::node::JointNode& board = arm.node(static_cast<std::size_t>(corrupt_joint));
        ltp::joint::JointParameters p = board.module().parameters();
        if (p.kp_nm_rad.raw() != corrupted_kp_raw) {
          p.kp_nm_rad = ltp::fx::Q16::from_raw(p.kp_nm_rad.raw() ^ 1);
          if (board.module().load_parameters(p) == ltp::joint::ParameterError::kOk)
            corrupted_kp_raw = p.kp_nm_rad.raw();
        }
      }
      collect();
      send_pending();
      if (late_ns > max_lag_ns) {
        max_lag_ns = late_ns;
        max_lag_at_s = t_s;
      }
      sleep_until_ns(start + static_cast<int64_t>(arm.now_ns()));  // behind: at once
    }
    const double wall_s = static_cast<double>(now_ns() - began) * 1e-9;
    std::fprintf(
        stderr,
        "ltp-joint-sim: ran %.3f s of arm time in %.3f s; max lag %.3f ms (at %.3f s); slipped "
        "%.3f s in %llu stalls; frames rx %llu tx %llu "
        "tx_queue_full %llu silenced %llu superseded_states %llu stamps_in_the_future %llu\n",
        static_cast<double>(arm.now_ns()) * 1e-9, wall_s, static_cast<double>(max_lag_ns) * 1e-6,
        max_lag_at_s, static_cast<double>(slipped_ns) * 1e-9,
        static_cast<unsigned long long>(slips), static_cast<unsigned long long>(rx),
        static_cast<unsigned long long>(tx), static_cast<unsigned long long>(tx_full),
        static_cast<unsigned long long>(silenced),
        static_cast<unsigned long long>(superseded_states),
        static_cast<unsigned long long>(stamps_in_the_future));
    std::printf("final_q_rad");
    const Eigen::VectorXd& q = arm.plant().position();
    for (int j = robot.model.base_coordinates; j < n; ++j) std::printf(" %.6f", q[j]);
    std::printf("\n");
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "ltp-joint-sim: %s\n", e.what());
    return 1;
  }
}
