// ltp-sim's scenarios: the default teach demo and the papers' figures, each a complete
// firmware-in-the-loop run that writes a CSV, a PNG plot (sim/plots/plot.py, when python3 with
// matplotlib is there) and a Markdown section of its figures, and returns its metrics so that
// tests can assert on them.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>
#include "ltp/source_tree.hpp"

namespace ltp::sim::app {

class ScenarioError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct Metric {
  std::string name;
  double value = 0.0;
  std::string unit;
  std::string note;  // e.g. the paper's value
};

struct ScenarioResult {
  std::string name;
  std::string title;
  std::vector<Metric> metrics;
  std::vector<std::string> notes;  // findings, disagreements with the paper and their causes
  std::filesystem::path csv_path, png_path, markdown_path;
  double simulated_s = 0.0;
  double wall_s = 0.0;
  double cpu_start_s = 0.0;  // process CPU time when the run started
  double real_time_factor() const { return wall_s > 0.0 ? simulated_s / wall_s : 0.0; }
  // The metric called name; throws ScenarioError if there is none.
  double metric(const std::string& name) const;
};

struct RunOptions {
  std::filesystem::path out_dir = "ltp-sim-out";
  std::optional<std::filesystem::path> config;  // ltp-sim config (YAML); default per scenario
  std::optional<double> duration_s;             // default per scenario
  uint64_t seed = 1;
  bool progress = false;                                        // progress line on stderr
  bool plot = true;                                             // run sim/plots/plot.py
  std::filesystem::path source_dir = ltp::source_tree::root();  // configs, models, plot script
  // The variant runs to make, by group. demo: "friction" (the presliding model's variants),
  // "grip" (the firmer hands with and without grip damping), "encoder" (17-bit encoders);
  // fig6: "rotors", "damping" (Dtilde, Mtilde, eq. (5)), "encoder", "true torque" (the
  // admittance on the plant's hand torque). Empty: all; names that match no group (e.g.
  // {"none"}): the main runs only. A test that checks one claim runs only the variants it
  // reads (each variant is a whole run: under the sanitizers they are most of the suite's time).
  std::vector<std::string> variant_groups;
  bool wants_variants(const std::string& group) const {
    if (variant_groups.empty()) return true;
    for (const std::string& g : variant_groups) {
      if (g == group) return true;
    }
    return false;
  }
};

struct Scenario {
  std::string name;
  std::string summary;
  double default_duration_s;
  std::function<ScenarioResult(const RunOptions&)> run;
};

const std::vector<Scenario>& scenarios();
// Throws ScenarioError listing the known names.
const Scenario& find_scenario(const std::string& name);

// The Markdown section of a result, between markers that update_results_file() replaces.
std::string markdown_section(const ScenarioResult& result);
// Replaces (or appends) the scenario's section in a results file such as docs/results.md.
void update_results_file(const std::filesystem::path& file, const ScenarioResult& result);

}  // namespace ltp::sim::app
