#include "scenario_output.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <iterator>

namespace ltp::sim::app {

void Csv::write(const std::filesystem::path& path) const {
  std::ofstream out(path);
  if (!out) throw ScenarioError("cannot write " + path.string());
  for (std::size_t c = 0; c < columns_.size(); ++c) out << (c ? "," : "") << columns_[c];
  out << "\n" << std::setprecision(9);
  for (const auto& r : rows_) {
    for (std::size_t c = 0; c < r.size(); ++c) out << (c ? "," : "") << r[c];
    out << "\n";
  }
}

void Progress::update(double t_s) {
  if (!enabled_) return;
  const auto now = Clock::now();
  if (now - last_ < std::chrono::milliseconds(250)) return;
  last_ = now;
  const double wall = std::chrono::duration<double>(now - start_).count();
  std::fprintf(stderr, "\r[%s] %6.2f / %.2f s simulated, %5.1fx real time ", name_.c_str(), t_s,
               duration_s_, wall > 0 ? t_s / wall : 0.0);
  std::fflush(stderr);
  shown_ = true;
}

Progress::~Progress() {
  if (shown_) std::fprintf(stderr, "\n");
}

double rms(const std::vector<double>& v) {
  if (v.empty()) return 0.0;
  double s = 0.0;
  for (double x : v) s += x * x;
  return std::sqrt(s / static_cast<double>(v.size()));
}

double mean(const std::vector<double>& v) {
  if (v.empty()) return 0.0;
  double s = 0.0;
  for (double x : v) s += x;
  return s / static_cast<double>(v.size());
}

double max_of(const std::vector<double>& v) {
  double m = v.empty() ? 0.0 : v.front();
  for (double x : v) m = std::max(m, x);
  return m;
}

void plot(const RunOptions& o, const std::filesystem::path& csv, const std::filesystem::path& png,
          const std::string& title, const std::vector<std::string>& panels, const std::string& x) {
  if (!o.plot) return;
  const std::filesystem::path script = o.source_dir / "sim/plots/plot.py";
  // Debian's interpreter, which has python3-matplotlib (scripts/setup-deps.sh), before any other.
  const std::string python =
      std::filesystem::exists("/usr/bin/python3") ? "/usr/bin/python3" : "python3";
  std::string cmd = python + " '" + script.string() + "' '" + csv.string() + "' '" + png.string() +
                    "' --x " + x + " --title '" + title + "'";
  for (const auto& p : panels) cmd += " --panel '" + p + "'";
  cmd += " > /dev/null 2>&1";
  if (std::system(cmd.c_str()) != 0) {
    std::cerr << "ltp-sim: plotting " << png.string()
              << " failed (python3 with matplotlib missing?); the CSV is there\n";
  }
}

SimConfig load(const RunOptions& o, const char* default_config) {
  SimConfig c = load_sim_config(o.config.value_or(o.source_dir / "sim/config" / default_config));
  c.plant.seed = o.seed;
  return c;
}

double cpu_s() {
  return static_cast<double>(std::clock()) / CLOCKS_PER_SEC;
}

void finish(ScenarioResult& r, const RunOptions& o, const Csv& csv, const std::string& plot_title,
            const std::vector<std::string>& panels, Clock::time_point start, double simulated_s,
            const std::string& x) {
  r.wall_s = std::chrono::duration<double>(Clock::now() - start).count();
  const double cpu = cpu_s() - r.cpu_start_s;
  r.simulated_s = simulated_s;
  r.csv_path = o.out_dir / (r.name + ".csv");
  r.png_path = o.out_dir / (r.name + ".png");
  csv.write(r.csv_path);
  plot(o, r.csv_path, r.png_path, plot_title, panels, x);
  r.metrics.push_back({"simulated time", r.simulated_s, "s", ""});
  r.metrics.push_back({"real-time factor (wall clock)", r.real_time_factor(), "x",
                       "wall " + std::to_string(r.wall_s) + " s, logging and recording included"});
  r.metrics.push_back(
      {"real-time factor (CPU time)", cpu > 0.0 ? r.simulated_s / cpu : 0.0, "x",
       "CPU " + std::to_string(cpu) + " s; differs from wall when other jobs share the cores"});
  r.markdown_path = o.out_dir / (r.name + ".md");
  std::ofstream(r.markdown_path) << markdown_section(r);
}

std::string read_text(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw ScenarioError("cannot read " + path.string());
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

void write_text(const std::filesystem::path& path, const std::string& text) {
  std::ofstream out(path);
  if (!out || !(out << text)) throw ScenarioError("cannot write " + path.string());
}

std::string with_top_level_value(const std::string& text, const std::string& key,
                                 const std::function<std::string(const std::string&)>& replace) {
  std::size_t line = 0;
  while (line < text.size()) {
    const std::size_t end = std::min(text.find('\n', line), text.size());
    if (text.compare(line, key.size() + 1, key + ":") == 0) {
      std::size_t begin = line + key.size() + 1;
      while (begin < end && text[begin] == ' ') ++begin;
      std::size_t stop = begin;
      while (stop < end && text[stop] != ' ' && text[stop] != '#') ++stop;
      return text.substr(0, begin) + replace(text.substr(begin, stop - begin)) + text.substr(stop);
    }
    line = end + 1;
  }
  return text;
}

std::string absolute_path_line(const std::string& text, const std::string& key,
                               const std::filesystem::path& dir) {
  return with_top_level_value(text, key, [&](const std::string& value) {
    const std::filesystem::path p = value;
    return (p.is_absolute() ? p : std::filesystem::weakly_canonical(dir / p)).string();
  });
}

}  // namespace ltp::sim::app
