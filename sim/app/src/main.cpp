// ltp-sim: the firmware-in-the-loop simulator's command line.
//   ltp-sim list
//   ltp-sim run SCENARIO [--config FILE] [--duration S] [--out DIR] [--seed N] [--results FILE]
//                        [--no-plot] [--progress | --no-progress]
// Exit codes: 0 done, 1 the run failed (config error, file error), 2 bad command line.
#include <unistd.h>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iomanip>
#include <iostream>
#include <string>

#include "ltp/program_options.hpp"
#include "ltp/sim/app/scenarios.hpp"
#include "ltp/sim/app/sim_config.hpp"

namespace {

using namespace ltp::sim::app;

void print_usage(std::FILE* out) {
  std::fprintf(
      out,
      "usage: ltp-sim list\n"
      "       ltp-sim run SCENARIO [--config FILE] [--duration S] [--out DIR] [--seed N]\n"
      "                            [--results FILE] [--no-plot] [--progress|--no-progress]\n"
      "       ltp-sim --help | --version\n");
}

int usage(const std::string& error) {
  if (!error.empty()) std::cerr << "ltp-sim: " << error << "\n";
  std::cerr.flush();
  print_usage(stderr);
  return 2;
}

double parse_number(const std::string& flag, const std::string& text) {
  std::size_t used = 0;
  double v = 0.0;
  try {
    v = std::stod(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != text.size())
    throw std::invalid_argument(flag + " expects a number, got '" + text + "'");
  return v;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) return usage("no command");
  const std::string command = argv[1];
  if (const auto status = ltp::cli::standard_option(command, "ltp-sim", print_usage))
    return *status;
  if (command == "list") {
    for (const Scenario& s : scenarios()) {
      std::cout << std::left << std::setw(6) << s.name << "  " << std::setw(5)
                << s.default_duration_s << " s  " << s.summary << "\n";
    }
    return 0;
  }
  if (command != "run") return usage("unknown command '" + command + "'");
  if (argc < 3) return usage("run: which scenario? (ltp-sim list)");
  RunOptions options;
  options.progress = isatty(STDERR_FILENO) != 0;
  std::optional<std::filesystem::path> results_file;
  bool out_given = false;
  try {
    for (int i = 3; i < argc; ++i) {
      const std::string flag = argv[i];
      auto value = [&]() -> std::string {
        if (i + 1 >= argc) throw std::invalid_argument(flag + " needs a value");
        return argv[++i];
      };
      if (flag == "--config")
        options.config = value();
      else if (flag == "--duration") {
        const double d = parse_number(flag, value());
        if (!(d > 0.0 && d <= 3600.0))
          throw std::invalid_argument("--duration must be in (0, 3600] s");
        options.duration_s = d;
      } else if (flag == "--out") {
        options.out_dir = value();
        out_given = true;
      } else if (flag == "--seed") {
        const double s = parse_number(flag, value());
        if (!(s >= 0.0 && s < 1.8e19 && s == static_cast<double>(static_cast<uint64_t>(s)))) {
          throw std::invalid_argument("--seed must be a non-negative integer");
        }
        options.seed = static_cast<uint64_t>(s);
      } else if (flag == "--results")
        results_file = value();
      else if (flag == "--no-plot")
        options.plot = false;
      else if (flag == "--progress")
        options.progress = true;
      else if (flag == "--no-progress")
        options.progress = false;
      else
        throw std::invalid_argument("unknown option '" + flag + "'");
    }
  } catch (const std::invalid_argument& e) {
    return usage(e.what());
  }
  try {
    const Scenario& scenario = find_scenario(argv[2]);
    if (!out_given) options.out_dir = options.out_dir / scenario.name;
    std::filesystem::create_directories(options.out_dir);
    const ScenarioResult r = scenario.run(options);
    std::cout << r.name << ": " << r.title << "\n";
    for (const Metric& m : r.metrics) {
      std::cout << "  " << std::left << std::setw(52) << m.name << " " << std::right
                << std::setw(12) << std::setprecision(4) << m.value << " " << std::left
                << std::setw(4) << m.unit << (m.note.empty() ? "" : "  (" + m.note + ")") << "\n";
    }
    for (const std::string& n : r.notes) std::cout << "  note: " << n << "\n";
    std::cout << "  files: " << r.csv_path.string() << ", " << r.png_path.string() << ", "
              << r.markdown_path.string() << "\n";
    // A figure the run could not measure (too short a run, an arm that never moved) is not a
    // result: the run fails, naming them, and no results section is written from it.
    std::string unmeasured;
    for (const Metric& m : r.metrics) {
      if (!std::isfinite(m.value)) unmeasured += (unmeasured.empty() ? "" : "; ") + m.name;
    }
    if (!unmeasured.empty()) {
      std::cerr << "ltp-sim: " << r.name
                << ": figures this run could not measure (not finite): " << unmeasured
                << " (a longer --duration, or a config whose arm moves?)\n";
      return 1;
    }
    if (results_file) {
      update_results_file(*results_file, r);
      std::cout << "  results section updated in " << results_file->string() << "\n";
    }
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "ltp-sim: " << e.what() << "\n";
    return 1;
  }
}
