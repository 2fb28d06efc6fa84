// What every scenario shares (internal to sim/app): its CSV, its progress line, its plot, the
// config it loads, and finish(), which writes the CSV, the PNG and the Markdown section and
// adds the timing figures.
#pragma once

#include <chrono>
#include <filesystem>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "ltp/sim/app/scenarios.hpp"
#include "ltp/sim/app/sim_config.hpp"

namespace ltp::sim::app {

using Clock = std::chrono::steady_clock;
inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

class Csv {
 public:
  explicit Csv(std::vector<std::string> columns) : columns_(std::move(columns)) {}
  void row(std::vector<double> values) { rows_.push_back(std::move(values)); }
  // Throws ScenarioError when the file cannot be written.
  void write(const std::filesystem::path& path) const;

 private:
  std::vector<std::string> columns_;
  std::vector<std::vector<double>> rows_;
};

// "[name] t / duration s simulated, N x real time" on stderr, at most 4 times a second.
class Progress {
 public:
  Progress(const std::string& name, double duration_s, bool enabled)
      : name_(name),
        duration_s_(duration_s),
        enabled_(enabled),
        start_(Clock::now()),
        last_(start_) {}
  void update(double t_s);
  ~Progress();
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;

 private:
  std::string name_;
  double duration_s_;
  bool enabled_;
  bool shown_ = false;
  Clock::time_point start_, last_;
};

double rms(const std::vector<double>& v);
double mean(const std::vector<double>& v);    // 0 for an empty vector
double max_of(const std::vector<double>& v);  // 0 for an empty vector
double cpu_s();                               // the process's CPU time

// sim/plots/plot.py on the CSV (one panel per comma-separated column list); a missing
// matplotlib is reported, not fatal: the CSV is there.
void plot(const RunOptions& o, const std::filesystem::path& csv, const std::filesystem::path& png,
          const std::string& title, const std::vector<std::string>& panels,
          const std::string& x = "t_s");

// The run's config: --config, or sim/config/<default_config>; its plant seeded with --seed.
SimConfig load(const RunOptions& o, const char* default_config);

void finish(ScenarioResult& r, const RunOptions& o, const Csv& csv, const std::string& plot_title,
            const std::vector<std::string>& panels, Clock::time_point start, double simulated_s,
            const std::string& x = "t_s");

// Text files of the identified configs (the identify scenarios). Throw ScenarioError naming
// the file when it cannot be read or written.
std::string read_text(const std::filesystem::path& path);
void write_text(const std::filesystem::path& path, const std::string& text);

// The value of a top-level `key: value` line replaced by replace(value) (comments after it
// kept); the text unchanged when there is no such line.
std::string with_top_level_value(const std::string& text, const std::string& key,
                                 const std::function<std::string(const std::string&)>& replace);

// `key: relative/path` made absolute against dir (so that a config written elsewhere still
// finds its URDF, plant and robot).
std::string absolute_path_line(const std::string& text, const std::string& key,
                               const std::filesystem::path& dir);

}  // namespace ltp::sim::app
