// The `ltp` commands that talk to a running ltpd over its control socket (docs/daemon.md):
//   status, mode, rearm, admittance, teach, save, list, replay, stop, export, params, shutdown.
// Each takes `--socket PATH` (default: $LTPD_SOCKET, $XDG_RUNTIME_DIR/ltpd.sock or
// /tmp/ltpd-<uid>.sock) and `--timeout S`, how long to wait for the answer: 5 s by default,
// 60 s for the file requests (save, list, export, replay), which ltpd's file worker answers
// once the file work is done (an export of a long demonstration takes seconds). Arguments are
// checked here first (exit 2 with the usage), then the daemon decides. Exit statuses: 0 done,
// 1 refused or failed (the daemon says why), 2 bad usage, 3 ltpd not running or not answering.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "ltp/command.hpp"
#include "ltp/daemon/control_socket.hpp"

namespace {

constexpr int kExitNoDaemon = 3;
constexpr int kControlTimeoutMs = 5000;
constexpr int kFileTimeoutMs = 60000;
constexpr double kMaxTimeoutS = 3600.0;

struct Parsed {
  std::string socket;
  std::optional<int> timeout_ms;  // --timeout, when given
  std::vector<std::string> words;
};

// Seconds in (0, kMaxTimeoutS] as whole milliseconds (at least 1), or nothing.
std::optional<int> parse_timeout_ms(std::string_view text) {
  const std::string s(text);
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (s.empty() || end != s.c_str() + s.size() || !std::isfinite(v) || v <= 0.0 || v > kMaxTimeoutS)
    return std::nullopt;
  return std::max(1, static_cast<int>(std::lround(v * 1000.0)));
}

// Takes --socket and --timeout out of the arguments; false on either without a (valid) value.
bool take_socket(ltp::cli::Args args, Parsed& p) {
  p.socket = ltp::daemon::default_socket_path();
  for (std::size_t i = 0; i < args.size(); ++i) {
    if (args[i] == "--socket") {
      if (i + 1 >= args.size()) return false;
      p.socket = std::string(args[++i]);
    } else if (args[i] == "--timeout") {
      if (i + 1 >= args.size()) return false;
      p.timeout_ms = parse_timeout_ms(args[++i]);
      if (!p.timeout_ms) return false;
    } else {
      p.words.emplace_back(args[i]);
    }
  }
  return true;
}

bool wants_help(ltp::cli::Args args) {
  for (auto a : args) {
    if (a == "--help" || a == "-h") return true;
  }
  return false;
}

int usage(const char* text) {
  std::fprintf(stderr, "usage: ltp %s [--socket PATH] [--timeout S]\n", text);
  std::fprintf(
      stderr,
      "  --timeout S: wait up to S seconds (0 < S <= %g) for ltpd's answer (5; 60 for save, list, "
      "export, replay)\n",
      kMaxTimeoutS);
  return ltp::cli::kExitUsage;
}

// control: answered in ltpd's cycle; file: answered by ltpd's file worker once the file work
// is done, which may be after we stop waiting.
enum class Kind { control, file };

int send_request(const Parsed& p, const std::string& line, Kind kind) {
  const int timeout_ms =
      p.timeout_ms.value_or(kind == Kind::file ? kFileTimeoutMs : kControlTimeoutMs);
  try {
    const ltp::daemon::ControlReply r = ltp::daemon::control_request(p.socket, line, timeout_ms);
    for (const auto& d : r.data_lines) std::printf("%s\n", d.c_str());
    if (r.ok) {
      if (!r.text.empty()) std::printf("%s\n", r.text.c_str());
      return ltp::cli::kExitOk;
    }
    std::fprintf(stderr, "ltp: %s\n", r.text.c_str());
    return r.kind == "usage" ? ltp::cli::kExitUsage : ltp::cli::kExitFailure;
  } catch (const ltp::daemon::ControlError& e) {
    std::fprintf(stderr, "ltp: %s\n", e.what());
    if (kind == Kind::file && e.timed_out()) {
      std::fprintf(
          stderr,
          "ltp: the request may still finish in ltpd ('ltp status' shows its file_requests); "
          "--timeout S waits longer\n");
    }
    return kExitNoDaemon;
  }
}

std::string join(const std::string& head, const std::vector<std::string>& words) {
  std::string line = head;
  for (const auto& w : words) line += " " + w;
  return line;
}

// A command whose words are checked by `ok(words)` and sent as "<name> words...".
template <typename Check>
int simple(ltp::cli::Args args, const char* name, const char* usage_text, Check ok,
           Kind kind = Kind::control) {
  Parsed p;
  if (wants_help(args) || !take_socket(args, p) || !ok(p.words)) return usage(usage_text);
  for (const auto& w : p.words) {
    if (w.find_first_of(" \t\n") != std::string::npos) return usage(usage_text);
  }
  return send_request(p, join(name, p.words), kind);
}

int run_status(ltp::cli::Args a) {
  return simple(a, "status", "status", [](const auto& w) { return w.empty(); });
}
int run_mode(ltp::cli::Args a) {
  return simple(a, "mode", "mode passive|active|hold|off", [](const auto& w) {
    return w.size() == 1 &&
           (w[0] == "passive" || w[0] == "active" || w[0] == "hold" || w[0] == "off");
  });
}
int run_rearm(ltp::cli::Args a) {
  return simple(a, "rearm", "rearm", [](const auto& w) { return w.empty(); });
}
int run_admittance(ltp::cli::Args a) {
  return simple(a, "admittance", "admittance [NAME VALUE]...",
                [](const auto& w) { return w.size() % 2 == 0; });
}
int run_teach(ltp::cli::Args a) {
  return simple(a, "teach", "teach start|stop",
                [](const auto& w) { return w.size() == 1 && (w[0] == "start" || w[0] == "stop"); });
}
int run_save(ltp::cli::Args a) {
  return simple(
      a, "save", "save NAME", [](const auto& w) { return w.size() == 1; }, Kind::file);
}
int run_list(ltp::cli::Args a) {
  return simple(
      a, "list", "list", [](const auto& w) { return w.empty(); }, Kind::file);
}
int run_replay(ltp::cli::Args a) {
  return simple(
      a, "replay", "replay NAME [--speed F] [--tolerance RAD] [--approach]",
      [](const auto& w) { return !w.empty(); }, Kind::file);
}
int run_stop(ltp::cli::Args a) {
  return simple(a, "stop", "stop", [](const auto& w) { return w.empty(); });
}
int run_params(ltp::cli::Args a) {
  return simple(a, "params", "params [show | diff | push [JOINT]]", [](const auto& w) {
    return w.empty() || (w.size() == 1 && (w[0] == "show" || w[0] == "diff" || w[0] == "push")) ||
           (w.size() == 2 && w[0] == "push");
  });
}
int run_shutdown(ltp::cli::Args a) {
  return simple(a, "shutdown", "shutdown", [](const auto& w) { return w.empty(); });
}

int run_export(ltp::cli::Args args) {
  Parsed p;
  const char* text = "export NAME FILE.csv [--overwrite]";
  if (wants_help(args) || !take_socket(args, p)) return usage(text);
  const bool overwrite = p.words.size() == 3 && p.words[2] == "--overwrite";
  if (p.words.size() != 2 && !overwrite) return usage(text);
  // ltpd writes the file into its export folder (its demonstration folder unless started with
  // --exports), by name: it writes nowhere a client names.
  if (p.words[1].find_first_of("/ \t\n") != std::string::npos) {
    std::fprintf(stderr,
                 "ltp: export: give a file name (FILE.csv), not a path: ltpd writes it into its "
                 "export folder\n");
    return ltp::cli::kExitUsage;
  }
  return send_request(
      p, "export " + p.words[0] + " " + p.words[1] + (overwrite ? " --overwrite" : ""), Kind::file);
}

}  // namespace

static const ltp::cli::Registration kStatus{"status", "ltpd: arm, joints, teach, cycle timing",
                                            run_status};
static const ltp::cli::Registration kMode{"mode", "ltpd: passive | active | hold | off", run_mode};
static const ltp::cli::Registration kRearm{
    "rearm", "ltpd: leave safe stop once every joint answers", run_rearm};
static const ltp::cli::Registration kAdmittance{
    "admittance", "ltpd: show or set admittance parameters", run_admittance};
static const ltp::cli::Registration kTeach{"teach", "ltpd: start | stop recording a demonstration",
                                           run_teach};
static const ltp::cli::Registration kSave{"save", "ltpd: keep the last recording as NAME",
                                          run_save};
static const ltp::cli::Registration kList{"list", "ltpd: the saved demonstrations", run_list};
static const ltp::cli::Registration kReplay{
    "replay", "ltpd: replay NAME [--speed F] [--tolerance RAD] [--approach]", run_replay};
static const ltp::cli::Registration kStop{"stop", "ltpd: stop recording or replay, hold position",
                                          run_stop};
static const ltp::cli::Registration kExport{
    "export", "ltpd: export NAME FILE.csv [--overwrite] (into ltpd's export folder)", run_export};
static const ltp::cli::Registration kParams{
    "params", "ltpd: the boards' parameters against the config's design; push re-sends them",
    run_params};
static const ltp::cli::Registration kShutdown{"shutdown", "ltpd: stop the daemon", run_shutdown};
