// ltp identify friction | gravity: a joint's friction, or the payload at the flange, measured on
// the arm through a running ltpd (docs/identification.md), fitted here, written into a report
// folder and, with --write, into the robot config.
//
//   ltp identify friction --robot CONFIG --joint J --range-deg MIN,MAX [--speeds N]
//       [--min-speed-deg S] [--max-speed-deg S] [--hand-threshold NM] [--out DIR] [--write]
//       [--socket PATH]
//
// ltpd plans the joint's constant-velocity moves from where it holds it and runs them with the
// boards on their designed block (`identify friction` request); this client shows the progress,
// sends `stop` on Ctrl-C (the arm holds; what was measured is kept and fitted), then reads the
// recording ltpd wrote, rebuilds the same plan from ltpd's answer and fits it with the library
// the simulation scores (host/identify). The report folder gets points.csv, samples.csv,
// curves.csv, friction.png (seed 000 Fig. 2), summary.md, identified_robot.yaml and its diff;
// the config itself changes only with --write.
//
// Exit statuses: 0 identified, 1 refused, stopped before a fit or not identified (the report
// says why), 2 bad usage, 3 ltpd not running or not answering.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <optional>
#include <sstream>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

#include "ltp/command.hpp"
#include "ltp/daemon/control_socket.hpp"
#include "ltp/host/model_loader.hpp"
#include "ltp/identify/config_update.hpp"
#include "ltp/identify/friction_analysis.hpp"
#include "ltp/identify/friction_plan.hpp"
#include "ltp/identify/gravity_identification.hpp"
#include "ltp/source_tree.hpp"
#include "ltp/teach/recording_file.hpp"

namespace {

constexpr int kExitNoDaemon = 3;
constexpr double kPi = 3.14159265358979323846;
constexpr double kRadPerDeg = kPi / 180.0;

std::atomic<bool> g_interrupted{false};
extern "C" void on_sigint(int) {
  g_interrupted = true;
}

const char* kUsage =
    "usage: ltp identify friction --robot CONFIG --joint J --range-deg MIN,MAX [--speeds N]\n"
    "           [--min-speed-deg S] [--max-speed-deg S] [--hand-threshold NM] [--out DIR]\n"
    "           [--write] [--socket PATH]\n"
    "       ltp identify friction --robot CONFIG --joints J1,J2,... --around-deg D [...]\n"
    "       ltp identify friction --robot CONFIG --refit REPORT_DIR [--out DIR] [--write]\n"
    "  Measures joint J's friction through the running ltpd: constant-velocity moves in both\n"
    "  directions at N speeds (10) from MIN-SPEED (0.29 deg/s) to MAX-SPEED (28.6 deg/s, at\n"
    "  most half the joint's limit), inside MIN..MAX degrees, the joint's position in hold\n"
    "  among them. The arm must hold (ltp mode hold). Ctrl-C stops the joint in hold and fits\n"
    "  what was measured. The report goes to DIR (identify-joint-J); the config changes only\n"
    "  with --write (its comments kept, the diff printed). --joints runs several, one after the\n"
    "  other, each +- D degrees from where it holds (inside its limits), reports in\n"
    "  DIR/joint-J (DIR: identify). --refit fits a report's recording\n"
    "  (identification.ltpdemo, plan.txt) again, without ltpd.\n";

int usage_error(const std::string& why) {
  std::fprintf(stderr, "ltp identify: %s\n%s", why.c_str(), kUsage);
  return ltp::cli::kExitUsage;
}

std::optional<double> number(std::string_view text) {
  const std::string s(text);
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (s.empty() || end != s.c_str() + s.size() || !std::isfinite(v)) return std::nullopt;
  return v;
}

struct Options {
  std::string robot;
  int joint = 0;            // 1-based
  std::vector<int> joints;  // --joints: several, each +- around_deg from where it holds
  double around_deg = 0;
  double range_min_deg = 0, range_max_deg = 0;
  bool have_range = false;
  std::optional<int> speeds;
  std::optional<double> min_speed_deg_s, max_speed_deg_s, hand_threshold_nm;
  std::string out;
  bool write = false;
  std::string refit;  // a report folder: fit its recording again, without ltpd
  std::string socket = ltp::daemon::default_socket_path();
};

// "" when parsed, else why not.
std::string parse(ltp::cli::Args args, Options& o) {
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string_view a = args[i];
    auto value = [&]() -> std::optional<std::string_view> {
      if (i + 1 >= args.size()) return std::nullopt;
      return args[++i];
    };
    if (a == "--write") {
      o.write = true;
      continue;
    }
    const auto v = value();
    if (!v) return std::string(a) + " needs a value";
    if (a == "--robot") {
      o.robot = std::string(*v);
    } else if (a == "--refit") {
      o.refit = std::string(*v);
    } else if (a == "--socket") {
      o.socket = std::string(*v);
    } else if (a == "--out") {
      o.out = std::string(*v);
    } else if (a == "--joint") {
      const auto j = number(*v);
      if (!j || *j != std::floor(*j) || *j < 1 || *j > 64)
        return "--joint wants a joint number (1, 2, ...)";
      o.joint = static_cast<int>(*j);
    } else if (a == "--joints") {
      std::istringstream list{std::string(*v)};
      for (std::string item; std::getline(list, item, ',');) {
        const auto j = number(item);
        if (!j || *j != std::floor(*j) || *j < 1 || *j > 64)
          return "--joints wants joint numbers separated by commas (1,3)";
        o.joints.push_back(static_cast<int>(*j));
      }
      if (o.joints.empty()) return "--joints wants joint numbers separated by commas (1,3)";
    } else if (a == "--around-deg") {
      const auto d = number(*v);
      if (!d || !(*d > 0) || *d > 180) return "--around-deg wants degrees in (0, 180]";
      o.around_deg = *d;
    } else if (a == "--range-deg") {
      const std::string s(*v);
      const auto comma = s.find(',');
      const auto lo = comma == std::string::npos ? std::nullopt : number(s.substr(0, comma));
      const auto hi = comma == std::string::npos ? std::nullopt : number(s.substr(comma + 1));
      if (!lo || !hi || !(*lo < *hi)) return "--range-deg wants MIN,MAX in degrees, MIN < MAX";
      o.range_min_deg = *lo;
      o.range_max_deg = *hi;
      o.have_range = true;
    } else if (a == "--speeds") {
      const auto k = number(*v);
      if (!k || *k != std::floor(*k) || *k < 2 || *k > 40) return "--speeds wants 2..40";
      o.speeds = static_cast<int>(*k);
    } else if (a == "--min-speed-deg" || a == "--max-speed-deg") {
      const auto x = number(*v);
      if (!x || !(*x > 0)) return std::string(a) + " wants deg/s > 0";
      (a == "--min-speed-deg" ? o.min_speed_deg_s : o.max_speed_deg_s) = *x;
    } else if (a == "--hand-threshold") {
      const auto x = number(*v);
      if (!x || !(*x > 0)) return "--hand-threshold wants Nm > 0";
      o.hand_threshold_nm = *x;
    } else {
      return "unknown option '" + std::string(a) + "'";
    }
  }
  if (o.robot.empty()) return "--robot CONFIG is required (the config ltpd runs)";
  if (!o.refit.empty()) {
    if (o.joint != 0 || !o.joints.empty() || o.have_range || o.speeds || o.min_speed_deg_s ||
        o.max_speed_deg_s)
      return "--refit takes the joint and the plan from the report's plan.txt";
    if (o.out.empty()) o.out = o.refit;
    return "";
  }
  if (!o.joints.empty()) {
    if (o.joint != 0 || o.have_range)
      return "--joints takes --around-deg D (each joint +- D from where it holds), not --joint "
             "or --range-deg";
    if (o.around_deg == 0) return "--joints needs --around-deg D: where the joints may move";
    for (std::size_t k = 0; k < o.joints.size(); ++k)
      for (std::size_t m = 0; m < k; ++m)
        if (o.joints[k] == o.joints[m])
          return "--joints names joint " + std::to_string(o.joints[k]) + " twice";
    if (o.out.empty()) o.out = "identify";
    return "";
  }
  if (o.around_deg != 0) return "--around-deg goes with --joints (one joint: --range-deg)";
  if (o.joint == 0) return "--joint J (or --joints J1,J2 --around-deg D) is required";
  if (!o.have_range) return "--range-deg MIN,MAX is required: where the joint may move";
  if (o.out.empty()) o.out = "identify-joint-" + std::to_string(o.joint);
  return "";
}

// The daemon's answer, or nullopt after printing why (status in `exit_status`).
std::optional<ltp::daemon::ControlReply> ask(const Options& o, const std::string& line,
                                             int& exit_status) {
  try {
    ltp::daemon::ControlReply r = ltp::daemon::control_request(o.socket, line, 5000);
    if (!r.ok) {
      std::fprintf(stderr, "ltp identify: %s\n", r.text.c_str());
      exit_status = r.kind == "usage" ? ltp::cli::kExitUsage : ltp::cli::kExitFailure;
      return std::nullopt;
    }
    return r;
  } catch (const ltp::daemon::ControlError& e) {
    std::fprintf(stderr, "ltp identify: %s\n", e.what());
    exit_status = kExitNoDaemon;
    return std::nullopt;
  }
}

// The data line of a reply that starts with `key` (then a space), or "".
std::string line_with(const std::vector<std::string>& lines, const std::string& key) {
  for (const std::string& l : lines) {
    if (l.rfind(key + " ", 0) == 0) return l;
  }
  return "";
}

// The word after `key` in a line of "key value" words, or "".
std::string value_after(const std::string& line, const std::string& key) {
  std::istringstream in(line);
  std::string w;
  while (in >> w) {
    if (w == key) {
      std::string v;
      in >> v;
      return v;
    }
  }
  return "";
}

void progress(const std::string& label, double t_s, double duration_s) {
  constexpr int kWidth = 30;
  const double f = duration_s > 0 ? std::min(1.0, std::max(0.0, t_s / duration_s)) : 0.0;
  const int done = static_cast<int>(std::lround(f * kWidth));
  std::fprintf(stderr, "\r%s [%.*s%.*s] %5.1f / %.1f s, %5.1f s left ", label.c_str(), done,
               "##############################", kWidth - done, "..............................",
               t_s, duration_s, std::max(0.0, duration_s - t_s));
  std::fflush(stderr);
}

bool write_file(const std::filesystem::path& path, const std::string& text) {
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  f << text;
  f.close();
  return static_cast<bool>(f);
}

std::string read_file(const std::filesystem::path& path) {
  std::ifstream f(path, std::ios::binary);
  std::ostringstream s;
  s << f.rdbuf();
  return s.str();
}

// The config written in place: a temporary file beside it, renamed over it (never a torn file).
bool replace_file(const std::filesystem::path& path, const std::string& text, std::string& why) {
  const std::filesystem::path tmp = path.string() + ".ltp-identify.tmp";
  if (!write_file(tmp, text)) {
    why = "cannot write " + tmp.string();
    return false;
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::filesystem::remove(tmp, ec);
    why = "cannot replace " + path.string() + ": " + ec.message();
    return false;
  }
  return true;
}

// The report's end, both experiments alike: the config's diff into summary.md (then written),
// identified_robot.yaml and .diff when something changed, the diff printed, and with --write
// (and no failure so far) the config replaced. exit_status, or kExitFailure when the
// replacement failed (the config is then unchanged).
int write_changes(const Options& o, const std::filesystem::path& out, std::ostringstream& md,
                  const std::string& config_text,
                  const std::vector<ltp::identify::ChangedLine>& changes, int exit_status) {
  const std::string diff = ltp::identify::describe_changes(o.robot, changes);
  md << "## Config changes\n\n```\n" << diff << "```\n";
  write_file(out / "summary.md", md.str());
  if (!changes.empty()) {
    write_file(out / "identified_robot.yaml", config_text);
    write_file(out / "identified_robot.diff", diff);
  }
  std::printf("%s", diff.c_str());
  if (o.write && !changes.empty() && exit_status == ltp::cli::kExitOk) {
    std::string why;
    if (!replace_file(o.robot, config_text, why)) {
      std::fprintf(stderr, "ltp identify: %s; the config is unchanged\n", why.c_str());
      return ltp::cli::kExitFailure;
    }
    std::printf("written into %s (restart ltpd to run it)\n", o.robot.c_str());
  } else if (!changes.empty()) {
    std::printf("not written: --write writes it into %s\n", o.robot.c_str());
  }
  return exit_status;
}

// Progress until ltpd says the identification is over (its plan's end, a stop, a safe stop, a
// hand; Ctrl-C sends stop), then the report folder with ltpd's recording (which ltpd replaces
// by the next identification) and plan.txt, for the fit and for --refit. kExitOk or why not.
int wait_and_keep(const Options& o, const std::string& label, double duration_s,
                  const std::string& file, const std::string& plan_line, double rate_hz,
                  std::string& outcome) {
  int status = ltp::cli::kExitOk;
  bool stop_sent = false;
  for (;;) {
    if (g_interrupted && !stop_sent) {
      std::fprintf(stderr, "\nltp identify: stopping (the arm holds; what was measured is kept)\n");
      int ignored = 0;
      (void)ask(o, "stop", ignored);
      stop_sent = true;
    }
    const auto s = ask(o, "status", status);
    if (!s) return status;  // ltpd went away: it stopped the arm itself (safe stop on restart)
    const std::string id = line_with(s->data_lines, "identify");
    if (id.find(" running ") != std::string::npos) {
      const auto t = number(value_after(id, "t_s"));
      progress(label, t.value_or(0.0), duration_s);
    } else if (id.find(" over ") != std::string::npos) {
      outcome = id.substr(id.find("outcome ") + 8);
      break;
    } else {
      std::fprintf(stderr, "\nltp identify: ltpd's status has no identification: '%s'\n",
                   id.c_str());
      return ltp::cli::kExitFailure;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
  }
  std::fprintf(stderr, "\n");
  std::printf("%s: %s\n", label.c_str(), outcome.c_str());
  const std::filesystem::path out = o.out;
  std::error_code ec;
  std::filesystem::create_directories(out, ec);
  if (ec) {
    std::fprintf(stderr, "ltp identify: cannot create %s: %s\n", out.c_str(), ec.message().c_str());
    return ltp::cli::kExitFailure;
  }
  std::filesystem::copy_file(file, out / "identification.ltpdemo",
                             std::filesystem::copy_options::overwrite_existing, ec);
  if (ec) {
    std::fprintf(stderr, "ltp identify: cannot copy %s into %s: %s\n", file.c_str(), out.c_str(),
                 ec.message().c_str());
    return ltp::cli::kExitFailure;
  }
  char rate_line[64];
  std::snprintf(rate_line, sizeof rate_line, "rate_hz %.17g\n", rate_hz);
  if (!write_file(out / "plan.txt", plan_line + "\n" + rate_line + "outcome " + outcome + "\n")) {
    std::fprintf(stderr, "ltp identify: cannot write %s\n", (out / "plan.txt").c_str());
    return ltp::cli::kExitFailure;
  }
  return ltp::cli::kExitOk;
}

// Fits the recording against the plan and writes the report into o.out (and, with --write, the
// config): run_friction's second half, and all of --refit.
int fit_and_report(const Options& o, const ltp::host::Model& model,
                   const ltp::identify::PlanRequest& plan_request, double rate_hz,
                   const std::filesystem::path& file, const std::string& outcome) {
  const ltp::identify::JointPlan plan = plan_request.plan();
  ltp::teach::ReadReport report;
  ltp::teach::Demonstration recording;
  try {
    recording = ltp::teach::read_demonstration(file, &report);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "ltp identify: reading %s: %s\n", file.c_str(), e.what());
    return ltp::cli::kExitFailure;
  }
  if (report.damaged_spans > 0) {
    std::fprintf(stderr, "ltp identify: %s: %s; fitting the intact records\n", file.c_str(),
                 ltp::teach::describe_damage(report).c_str());
  }
  const int j = o.joint - 1;
  const ltp::host::ActuatorConfig& actuator = model.actuated(j).actuator;
  const double cycle_s = 1.0 / rate_hz;
  ltp::identify::FrictionAnalysis a;
  std::vector<ltp::identify::Sample> samples;
  try {
    samples = ltp::identify::friction_samples(plan, recording, actuator, &model, 1.5 * cycle_s);
    a = ltp::identify::analyse_friction(plan, samples, plan_request.settings, actuator, cycle_s);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "ltp identify: joint %d: %s\n", o.joint, e.what());
    return ltp::cli::kExitFailure;
  }

  const std::filesystem::path out = o.out;
  {
    std::ostringstream csv;
    csv << "velocity_rad_s,measured_velocity_rad_s,friction_nm,spread_nm,samples,fit_nm,"
           "model_nm\n";
    for (const auto& p : a.points) {
      char row[256];
      std::snprintf(row, sizeof row, "%.6g,%.6g,%.6g,%.6g,%d,%.6g,%.6g\n", p.velocity_rad_s,
                    p.measured_velocity_rad_s, p.friction_nm, p.spread_nm, p.samples,
                    a.fit ? ltp::identify::stribeck_torque_nm(*a.fit, p.velocity_rad_s)
                          : std::numeric_limits<double>::quiet_NaN(),
                    actuator.friction.steady_torque_nm(p.velocity_rad_s));
      csv << row;
    }
    write_file(out / "points.csv", csv.str());
    std::ostringstream sc;
    sc << "time_s,velocity_rad_s,friction_nm\n";
    for (const auto& s : samples) {
      char row[128];
      std::snprintf(row, sizeof row, "%.4f,%.6g,%.6g\n", s.time_s, s.velocity_rad_s, s.friction_nm);
      sc << row;
    }
    write_file(out / "samples.csv", sc.str());
    // Seed 000 Fig. 2's curves on a symmetric log grid: the fit, the config's model and the
    // fit +- the uncertainty level's sigma (still below the switch velocity, moving above).
    std::ostringstream cc;
    cc << "velocity_rad_s,fit_nm,fit_minus_sigma_nm,fit_plus_sigma_nm,model_nm\n";
    const double top = plan.moves.empty() ? 1.0 : [&] {
      double m = 0.0;
      for (const auto& mv : plan.moves) m = std::max(m, std::abs(mv.velocity_rad_s));
      return m;
    }();
    const double bottom = std::max(1e-4, 0.5 * plan_request.settings.min_speed_rad_s);
    constexpr int kSteps = 60;
    for (int side = -1; side <= 1; side += 2) {
      for (int k = 0; k <= kSteps; ++k) {
        const int kk = side < 0 ? kSteps - k : k;
        const double v = side * bottom * std::pow(top / bottom, static_cast<double>(kk) / kSteps);
        const double fit = a.fit ? ltp::identify::stribeck_torque_nm(*a.fit, v)
                                 : std::numeric_limits<double>::quiet_NaN();
        const double sigma = std::abs(v) < actuator.observer.moving_threshold_rad_s
                                 ? a.levels.still.sigma_nm
                                 : a.levels.moving.sigma_nm;
        char row[160];
        std::snprintf(row, sizeof row, "%.6g,%.6g,%.6g,%.6g,%.6g\n", v, fit, fit - sigma,
                      fit + sigma, actuator.friction.steady_torque_nm(v));
        cc << row;
      }
    }
    write_file(out / "curves.csv", cc.str());
  }
  std::ostringstream md;
  md << "# Friction of joint " << o.joint << " (" << model.actuated(j).name << ")\n\n";
  md << "Measured through ltpd, " << outcome << "; " << recording.samples.size() << " samples from "
     << file.string() << "; " << a.points.size() << " points, " << a.stick_slip_moves
     << " moves stuck and slipped (no point).\n\n";
  int exit_status = ltp::cli::kExitOk;
  std::string config_text = read_file(o.robot);
  std::vector<ltp::identify::ChangedLine> changes;
  if (!a.fit) {
    md << "**Not identified**: " << a.not_identified << "\n";
    std::fprintf(stderr, "ltp identify: joint %d not identified: %s\n", o.joint,
                 a.not_identified.c_str());
    exit_status = ltp::cli::kExitFailure;
  } else {
    const auto& f = *a.fit;
    char b[1024];
    std::snprintf(b, sizeof b,
                  "| figure | value |\n| --- | ---: |\n"
                  "| Coulomb (sliding), both directions | %.4f Nm |\n"
                  "| viscous | %.4f Nm s/rad |\n"
                  "| breakaway from rest | %.4f Nm (+%.4f / -%.4f) |\n"
                  "| breakaway / sliding | %.3f |\n"
                  "| Stribeck velocity | %.4f rad/s |\n"
                  "| two-sigmoid coulomb_min / coulomb_max | %.4f / %.4f Nm |\n"
                  "| Stribeck residual RMS (+ / -) | %.4f / %.4f Nm |\n"
                  "| seed 001 Coulomb-viscous (+): Coulomb, viscous | %.4f Nm, %.4f Nm s/rad |\n"
                  "| Q_p still (2 sigma^2 tau_c) | %.3g Nm^2 s |\n"
                  "| Q_p moving | %.3g Nm^2 s |\n\n",
                  f.coulomb_nm, f.viscous_nms_rad, a.breakaway_nm, a.breakaway.positive_nm,
                  a.breakaway.negative_nm, a.breakaway_nm / f.coulomb_nm, f.stribeck_velocity_rad_s,
                  f.coulomb_min_nm, f.coulomb_max_nm, f.positive.stribeck.residual_rms_nm,
                  f.negative.stribeck.residual_rms_nm, f.positive.coulomb_viscous.coulomb_nm,
                  f.positive.coulomb_viscous.viscous_nms_rad, a.levels.still.process_noise_nm2_s,
                  a.levels.moving.process_noise_nm2_s);
    md << b;
    std::printf("%s", b);
    try {
      config_text =
          ltp::identify::update_friction(config_text, model.actuated(j).name, a.update, &changes);
    } catch (const ltp::identify::ConfigUpdateError& e) {
      md << "Not written into the config: " << e.what() << "\n";
      std::fprintf(stderr, "ltp identify: not written into the config: %s\n", e.what());
      exit_status = ltp::cli::kExitFailure;
    }
  }
  // A failed replacement ends here (as before the plot); otherwise the status is unchanged.
  if (const int w = write_changes(o, out, md, config_text, changes, exit_status); w != exit_status)
    return w;
  // friction.png (seed 000 Fig. 2) by the project's plot script, with Debian's python3 and its
  // matplotlib (scripts/setup-deps.sh); without them the CSV files are the report.
  {
    const std::string python =
        std::filesystem::exists("/usr/bin/python3") ? "/usr/bin/python3" : "python3";
    const std::string script =
        std::string(ltp::source_tree::root()) + "/tools/identify/plot_friction.py";
    const std::string title = "joint " + std::to_string(o.joint) + " friction against velocity";
    const std::string cmd =
        python + " '" + script + "' '" + out.string() + "' '" + title + "' > /dev/null 2>&1";
    if (out.string().find('\'') != std::string::npos || std::system(cmd.c_str()) != 0) {
      std::fprintf(stderr,
                   "ltp identify: no friction.png (python3 with matplotlib missing?); "
                   "the CSV files are there\n");
    }
  }
  std::printf("report: %s\n", out.c_str());
  return exit_status;
}

// ltpd's host rate, after checking that it runs the config given (name, joints): the fits
// subtract that config's models. nullopt after printing why (status set).
std::optional<double> daemon_rate_hz(const Options& o, const ltp::host::Model& model, int& status) {
  const auto st = ask(o, "status", status);
  if (!st) return std::nullopt;
  const std::string robot_line = line_with(st->data_lines, "robot");
  if (value_after(robot_line, "robot") != model.name ||
      value_after(robot_line, "joints") != std::to_string(model.actuated_joints())) {
    std::fprintf(stderr,
                 "ltp identify: ltpd runs '%s', %s describes '%s' with %d joints: give the "
                 "config ltpd was started with\n",
                 robot_line.c_str(), o.robot.c_str(), model.name.c_str(), model.actuated_joints());
    status = ltp::cli::kExitFailure;
    return std::nullopt;
  }
  const auto rate_hz = number(value_after(robot_line, "rate_hz"));
  if (!rate_hz || !(*rate_hz > 0)) {
    std::fprintf(stderr, "ltp identify: ltpd's status has no rate: '%s'\n", robot_line.c_str());
    status = ltp::cli::kExitFailure;
    return std::nullopt;
  }
  return rate_hz;
}

// ---- gravity ---------------------------------------------------------------------------------

const char* kGravityUsage =
    "usage: ltp identify gravity --robot CONFIG [--postures N] [--spread-deg D]\n"
    "           [--amplitude-deg A] [--hand-threshold NM] [--out DIR] [--write] [--socket PATH]\n"
    "       ltp identify gravity --robot CONFIG --refit REPORT_DIR [--out DIR] [--write]\n"
    "  Fits a payload at the flange (mass, centre of mass) through the running ltpd: every\n"
    "  joint moves to N postures (8) within +-D degrees (45.8) of where the arm holds, inside\n"
    "  its limits, and is swept +-A degrees (5.7) up and down through each. The arm must\n"
    "  hold (ltp mode hold); it moves as a whole: clear its workspace. Ctrl-C stops it in\n"
    "  hold. The report goes to DIR (identify-gravity); the config's payload: line changes\n"
    "  only with --write, and only when the fit finds a payload (3 sigma and 10 g).\n";

// Fits the gravity recording and writes the report (and, with --write, the payload line).
int fit_payload_and_report(const Options& o, const ltp::host::Model& model,
                           const ltp::identify::GravityPlanRequest& request,
                           const std::filesystem::path& file, const std::string& outcome) {
  const int frame = model.end_effector_frame;
  if (frame < 0) {
    std::fprintf(stderr, "ltp identify: %s has no end-effector frame for a payload\n",
                 model.name.c_str());
    return ltp::cli::kExitFailure;
  }
  ltp::identify::PayloadFit fit;
  std::size_t samples = 0;
  try {
    const ltp::identify::GravityPlan plan = ltp::identify::to_gravity_plan(request.plan());
    const ltp::teach::Demonstration recording = ltp::teach::read_demonstration(file);
    samples = recording.samples.size();
    fit = ltp::identify::fit_payload(
        model, frame, plan, ltp::identify::gravity_samples(recording, model.actuated_joints()));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "ltp identify: the payload: %s\n", e.what());
    return ltp::cli::kExitFailure;
  }
  const std::string where = model.frames[static_cast<std::size_t>(frame)].name;
  std::ostringstream md;
  char b[1024];
  std::snprintf(b, sizeof b,
                "# Payload at %s\n\nMeasured through ltpd, %s; %zu samples, %d postures.\n\n"
                "| figure | value |\n| --- | ---: |\n"
                "| mass | %.4f kg (one sigma %.4f kg) |\n"
                "| centre of mass in %s | %.2f, %.2f, %.2f cm |\n"
                "| payload found (3 sigma and 10 g) | %s |\n"
                "| tau_hat residual before / after the fit | %.4f / %.4f Nm |\n\n",
                where.c_str(), outcome.c_str(), samples, fit.postures_used, fit.mass_kg,
                fit.mass_std_kg, where.c_str(), 100 * fit.com_m.x(), 100 * fit.com_m.y(),
                100 * fit.com_m.z(), fit.payload_found ? "yes" : "no", fit.residual_before_rms_nm,
                fit.residual_after_rms_nm);
  md << b;
  std::printf("%s", b);
  std::vector<ltp::identify::ChangedLine> changes;
  std::string text = read_file(o.robot);
  int exit_status = ltp::cli::kExitOk;
  if (fit.payload_found) {
    const double com[3] = {fit.com_m.x(), fit.com_m.y(), fit.com_m.z()};
    try {
      text = ltp::identify::update_payload(text, fit.mass_kg, com, where, &changes);
    } catch (const ltp::identify::ConfigUpdateError& e) {
      md << "Not written into the config: " << e.what() << "\n";
      std::fprintf(stderr, "ltp identify: not written into the config: %s\n", e.what());
      exit_status = ltp::cli::kExitFailure;
    }
  } else {
    md << "No payload found: the config is left as it is.\n";
  }
  const std::filesystem::path out = o.out;
  const int written = write_changes(o, out, md, text, changes, exit_status);
  std::printf("report: %s\n", out.c_str());
  return written;
}

int run_gravity(ltp::cli::Args args) {
  Options o;
  std::optional<int> postures;
  std::optional<double> spread_deg, amplitude_deg;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string_view a = args[i];
    if (a == "--help" || a == "-h") {
      std::fputs(kGravityUsage, stdout);
      return ltp::cli::kExitOk;
    }
    if (a == "--write") {
      o.write = true;
      continue;
    }
    if (i + 1 >= args.size()) {
      std::fprintf(stderr, "ltp identify gravity: %.*s needs a value\n%s",
                   static_cast<int>(a.size()), a.data(), kGravityUsage);
      return ltp::cli::kExitUsage;
    }
    const std::string_view v = args[++i];
    const auto x = number(v);
    auto bad = [&](const char* why) {
      std::fprintf(stderr, "ltp identify gravity: %s\n%s", why, kGravityUsage);
      return ltp::cli::kExitUsage;
    };
    if (a == "--robot") {
      o.robot = std::string(v);
    } else if (a == "--out") {
      o.out = std::string(v);
    } else if (a == "--socket") {
      o.socket = std::string(v);
    } else if (a == "--refit") {
      o.refit = std::string(v);
    } else if (a == "--postures") {
      if (!x || *x != std::floor(*x) || *x < 2 || *x > 64) return bad("--postures wants 2..64");
      postures = static_cast<int>(*x);
    } else if (a == "--spread-deg") {
      if (!x || !(*x >= 0) || *x > 85) return bad("--spread-deg wants degrees in [0, 85]");
      spread_deg = *x;
    } else if (a == "--amplitude-deg") {
      if (!x || !(*x > 0) || *x > 28) return bad("--amplitude-deg wants degrees in (0, 28]");
      amplitude_deg = *x;
    } else if (a == "--hand-threshold") {
      if (!x || !(*x > 0)) return bad("--hand-threshold wants Nm > 0");
      o.hand_threshold_nm = *x;
    } else {
      const std::string why = "unknown option '" + std::string(a) + "'";
      return bad(why.c_str());
    }
  }
  if (o.robot.empty()) {
    std::fprintf(stderr, "ltp identify gravity: --robot CONFIG is required\n%s", kGravityUsage);
    return ltp::cli::kExitUsage;
  }
  if (o.out.empty()) o.out = o.refit.empty() ? "identify-gravity" : o.refit;
  ltp::host::LoadedRobot robot;
  try {
    robot = ltp::host::load_robot(o.robot);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "ltp identify: %s\n", e.what());
    return ltp::cli::kExitFailure;
  }
  const ltp::host::Model& model = robot.model;
  if (!o.refit.empty()) {
    std::istringstream plan_txt(read_file(std::filesystem::path(o.refit) / "plan.txt"));
    std::string plan_line, rate_line, outcome_line;
    std::getline(plan_txt, plan_line);
    std::getline(plan_txt, rate_line);
    std::getline(plan_txt, outcome_line);
    ltp::identify::GravityPlanRequest request;
    try {
      request = ltp::identify::GravityPlanRequest::from_line(plan_line);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "ltp identify: %s/plan.txt: %s\n", o.refit.c_str(), e.what());
      return ltp::cli::kExitFailure;
    }
    std::error_code ec;
    std::filesystem::create_directories(o.out, ec);
    return fit_payload_and_report(
        o, model, request, std::filesystem::path(o.refit) / "identification.ltpdemo",
        outcome_line.rfind("outcome ", 0) == 0 ? outcome_line.substr(8) : "unknown");
  }
  int status = ltp::cli::kExitOk;
  const std::optional<double> rate_hz = daemon_rate_hz(o, model, status);
  if (!rate_hz) return status;
  std::string line = "identify gravity";
  char extra[96];
  if (postures) line += " --postures " + std::to_string(*postures);
  if (spread_deg) {
    std::snprintf(extra, sizeof extra, " --spread %.17g", *spread_deg * kRadPerDeg);
    line += extra;
  }
  if (amplitude_deg) {
    std::snprintf(extra, sizeof extra, " --amplitude %.17g", *amplitude_deg * kRadPerDeg);
    line += extra;
  }
  if (o.hand_threshold_nm) {
    std::snprintf(extra, sizeof extra, " --hand-threshold %.17g", *o.hand_threshold_nm);
    line += extra;
  }
  std::signal(SIGINT, on_sigint);
  const auto started = ask(o, line, status);
  if (!started) return status;
  const std::string plan_line = line_with(started->data_lines, "gravity_plan");
  const std::string file = value_after(line_with(started->data_lines, "file"), "file");
  ltp::identify::GravityPlanRequest request;
  double duration_s = 0;
  try {
    request = ltp::identify::GravityPlanRequest::from_line(plan_line);
    duration_s = request.plan().duration_s;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "ltp identify: ltpd's plan: %s; stopping\n", e.what());
    int ignored = 0;
    (void)ask(o, "stop", ignored);
    return ltp::cli::kExitFailure;
  }
  std::printf("%s\n", started->text.c_str());
  std::string outcome;
  if (const int r = wait_and_keep(o, "payload", duration_s, file, plan_line, *rate_hz, outcome);
      r != ltp::cli::kExitOk)
    return r;
  return fit_payload_and_report(o, model, request,
                                std::filesystem::path(o.out) / "identification.ltpdemo", outcome);
}

// One joint's identification through ltpd (o.joint, o.range_*, o.out set), then its fit.
int identify_one(const Options& o, const ltp::host::Model& model, double rate_hz) {
  int status = ltp::cli::kExitOk;
  char request[512];
  std::snprintf(request, sizeof request, "identify friction %d --range %.17g %.17g", o.joint,
                o.range_min_deg * kRadPerDeg, o.range_max_deg * kRadPerDeg);
  std::string line = request;
  char extra[96];
  if (o.speeds) line += " --speeds " + std::to_string(*o.speeds);
  if (o.min_speed_deg_s) {
    std::snprintf(extra, sizeof extra, " --min-speed %.17g", *o.min_speed_deg_s * kRadPerDeg);
    line += extra;
  }
  if (o.max_speed_deg_s) {
    std::snprintf(extra, sizeof extra, " --max-speed %.17g", *o.max_speed_deg_s * kRadPerDeg);
    line += extra;
  }
  if (o.hand_threshold_nm) {
    std::snprintf(extra, sizeof extra, " --hand-threshold %.17g", *o.hand_threshold_nm);
    line += extra;
  }
  // Ctrl-C from here on stops the joint (ltp stop) instead of leaving it running.
  std::signal(SIGINT, on_sigint);
  const auto started = ask(o, line, status);
  if (!started) return status;
  const std::string plan_line = line_with(started->data_lines, "plan");
  const std::string file = value_after(line_with(started->data_lines, "file"), "file");
  ltp::identify::PlanRequest plan_request;
  ltp::identify::JointPlan plan;
  try {
    plan_request = ltp::identify::PlanRequest::from_line(plan_line);
    plan = plan_request.plan();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "ltp identify: ltpd's plan: %s ('%s'); stopping\n", e.what(),
                 plan_line.c_str());
    int ignored = 0;
    (void)ask(o, "stop", ignored);
    return ltp::cli::kExitFailure;
  }
  std::printf("%s\n", started->text.c_str());

  std::string outcome;
  if (const int r = wait_and_keep(o, "joint " + std::to_string(o.joint), plan.duration_s, file,
                                  plan_line, rate_hz, outcome);
      r != ltp::cli::kExitOk)
    return r;
  const std::filesystem::path out = o.out;
  return fit_and_report(o, model, plan_request, rate_hz, out / "identification.ltpdemo", outcome);
}

int run_friction(ltp::cli::Args args) {
  for (auto a : args) {
    if (a == "--help" || a == "-h") {
      std::fputs(kUsage, stdout);
      return ltp::cli::kExitOk;
    }
  }
  Options o;
  if (const std::string why = parse(args, o); !why.empty()) return usage_error(why);
  ltp::host::LoadedRobot robot;
  try {
    robot = ltp::host::load_robot(o.robot);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "ltp identify: %s\n", e.what());
    return ltp::cli::kExitFailure;
  }
  const ltp::host::Model& model = robot.model;
  for (const int joint : o.joints.empty() ? std::vector<int>{o.joint} : o.joints) {
    if (joint > model.actuated_joints()) {
      return usage_error("joint " + std::to_string(joint) + ": " + model.name + " has " +
                         std::to_string(model.actuated_joints()) + " joints");
    }
  }
  if (!o.refit.empty()) {
    const std::filesystem::path dir = o.refit;
    std::istringstream plan_txt(read_file(dir / "plan.txt"));
    std::string plan_line, rate_line, outcome_line;
    std::getline(plan_txt, plan_line);
    std::getline(plan_txt, rate_line);
    std::getline(plan_txt, outcome_line);
    const auto rate_hz = number(value_after(rate_line, "rate_hz"));
    ltp::identify::PlanRequest request;
    try {
      request = ltp::identify::PlanRequest::from_line(plan_line);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "ltp identify: %s: %s\n", (dir / "plan.txt").c_str(), e.what());
      return ltp::cli::kExitFailure;
    }
    if (!rate_hz || !(*rate_hz > 0)) {
      std::fprintf(stderr, "ltp identify: %s: no rate_hz line\n", (dir / "plan.txt").c_str());
      return ltp::cli::kExitFailure;
    }
    if (request.joint >= model.actuated_joints()) {
      std::fprintf(stderr, "ltp identify: %s is for joint %d, %s has %d joints\n",
                   (dir / "plan.txt").c_str(), request.joint + 1, model.name.c_str(),
                   model.actuated_joints());
      return ltp::cli::kExitFailure;
    }
    o.joint = request.joint + 1;
    const std::string outcome =
        outcome_line.rfind("outcome ", 0) == 0 ? outcome_line.substr(8) : "unknown";
    std::error_code ec;
    std::filesystem::create_directories(o.out, ec);
    return fit_and_report(o, model, request, *rate_hz, dir / "identification.ltpdemo", outcome);
  }
  int status = ltp::cli::kExitOk;
  const std::optional<double> rate_hz = daemon_rate_hz(o, model, status);
  if (!rate_hz) return status;
  if (o.joints.empty()) return identify_one(o, model, *rate_hz);
  // Several joints, one after the other, each from where it holds, +- --around-deg inside its
  // limits; reports in OUT/joint-J; --write accumulates each joint's line in the config.
  const std::string base = o.out;
  int worst = ltp::cli::kExitOk;
  for (const int joint : o.joints) {
    if (g_interrupted) break;
    const auto now = ask(o, "status", status);
    if (!now) return status;
    const std::string jl = line_with(now->data_lines, "joint " + std::to_string(joint));
    const auto q = number(value_after(jl, "q_rad"));
    if (!q) {
      std::fprintf(stderr, "ltp identify: joint %d: no position in ltpd's status\n", joint);
      return ltp::cli::kExitFailure;
    }
    const ltp::host::JointLimits& lim = model.actuated(joint - 1).limits;
    constexpr double kInsideLimitsRad = 0.025;  // ltpd keeps 0.02 rad
    const double lo =
        std::max(*q - o.around_deg * kRadPerDeg, lim.position_min_rad + kInsideLimitsRad);
    const double hi =
        std::min(*q + o.around_deg * kRadPerDeg, lim.position_max_rad - kInsideLimitsRad);
    Options one = o;
    one.joint = joint;
    one.range_min_deg = lo / kRadPerDeg;
    one.range_max_deg = hi / kRadPerDeg;
    one.out = base + "/joint-" + std::to_string(joint);
    std::printf("joint %d: from %.2f deg, range %.2f .. %.2f deg\n", joint, *q / kRadPerDeg,
                one.range_min_deg, one.range_max_deg);
    const int r = identify_one(one, model, *rate_hz);
    if (r == kExitNoDaemon || r == ltp::cli::kExitUsage) return r;
    worst = std::max(worst, r);
  }
  if (g_interrupted) {
    std::fprintf(stderr, "ltp identify: interrupted; the joints not reached were not run\n");
    return ltp::cli::kExitFailure;
  }
  return worst;
}

int run_identify(ltp::cli::Args args) {
  if (args.empty()) return usage_error("friction or gravity?");
  if (args[0] == "--help" || args[0] == "-h") {
    std::fputs(kUsage, stdout);
    return ltp::cli::kExitOk;
  }
  if (args[0] == "friction") return run_friction(args.subspan(1));
  if (args[0] == "gravity") return run_gravity(args.subspan(1));
  return usage_error("unknown experiment '" + std::string(args[0]) + "' (friction, gravity)");
}

}  // namespace

static const ltp::cli::Registration kIdentify{
    "identify", "ltpd: measure friction or the payload on the arm, fit it, update the config",
    run_identify};
