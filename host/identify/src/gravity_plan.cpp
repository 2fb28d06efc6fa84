#include "ltp/identify/gravity_plan.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <map>
#include <random>
#include <sstream>

namespace ltp::identify {
namespace {

[[noreturn]] void fail(const std::string& what) {
  throw GravityIdentificationError(what);
}

std::string join(const std::vector<double>& v) {
  std::string s;
  char b[32];
  for (std::size_t k = 0; k < v.size(); ++k) {
    if (std::isinf(v[k])) {
      std::snprintf(b, sizeof b, "%s", v[k] > 0 ? "inf" : "-inf");
    } else {
      std::snprintf(b, sizeof b, "%.17g", v[k]);
    }
    s += (k ? "," : "") + std::string(b);
  }
  return s;
}

std::vector<double> split(const std::string& key, const std::string& text, bool allow_inf) {
  std::vector<double> v;
  std::istringstream in(text);
  for (std::string item; std::getline(in, item, ',');) {
    char* end = nullptr;
    const double x = std::strtod(item.c_str(), &end);
    if (item.empty() || *end != '\0' || std::isnan(x) || (!allow_inf && !std::isfinite(x)))
      fail("gravity plan line: " + key + " '" + item + "' is not a number");
    v.push_back(x);
  }
  return v;
}

}  // namespace

GravityPostures plan_gravity_postures(const std::vector<double>& start_rad,
                                      const std::vector<double>& min_rad,
                                      const std::vector<double>& max_rad,
                                      const GravityPlanSettings& s) {
  const std::size_t n = start_rad.size();
  if (n == 0 || min_rad.size() != n || max_rad.size() != n)
    fail("gravity identification: the start and the limits need one value per joint");
  for (double q : start_rad)
    if (!std::isfinite(q)) fail("gravity identification: the start must be finite");
  if (!(s.postures >= 2 && s.sweep_amplitude_rad > 0.0 && s.sweep_leg_s > 0.0 && s.move_s > 0.0 &&
        s.posture_spread_rad >= 0.0 && s.limit_margin_rad >= 0.0))
    fail("gravity identification: at least 2 postures, and positive sweep, leg and move times");
  // Each joint's range for the postures' centres: inside the limits by the margin and the sweep.
  std::vector<double> lo(n), hi(n);
  for (std::size_t j = 0; j < n; ++j) {
    const double keep = s.limit_margin_rad + s.sweep_amplitude_rad;
    lo[j] = std::isfinite(min_rad[j]) ? min_rad[j] + keep : -1e9;
    hi[j] = std::isfinite(max_rad[j]) ? max_rad[j] - keep : 1e9;
    if (!(lo[j] < hi[j]))
      fail("gravity identification: joint " + std::to_string(j + 1) +
           " has no room for a sweep of +-" + std::to_string(s.sweep_amplitude_rad) +
           " rad inside its limits");
  }
  GravityPostures plan;
  std::mt19937 random(s.seed);
  std::uniform_real_distribution<double> offset(-s.posture_spread_rad, s.posture_spread_rad);
  double t = 0.0;
  plan.waypoint_times_s.push_back(t);
  plan.waypoint_positions_rad.push_back(start_rad);
  for (int k = 0; k < s.postures; ++k) {
    std::vector<double> p = start_rad;
    for (std::size_t j = 0; j < n; ++j)
      p[j] = std::clamp(start_rad[j] + (k == 0 ? 0.0 : offset(random)), lo[j], hi[j]);
    plan.postures_rad.push_back(p);
    std::vector<double> below = p, above = p;
    for (std::size_t j = 0; j < n; ++j) {
      below[j] -= s.sweep_amplitude_rad;
      above[j] += s.sweep_amplitude_rad;
    }
    t += s.move_s;
    plan.waypoint_times_s.push_back(t);
    plan.waypoint_positions_rad.push_back(below);
    plan.up_leg_middle_s.push_back(t + 0.5 * s.sweep_leg_s);
    t += s.sweep_leg_s;
    plan.waypoint_times_s.push_back(t);
    plan.waypoint_positions_rad.push_back(above);
    plan.down_leg_middle_s.push_back(t + 0.5 * s.sweep_leg_s);
    t += s.sweep_leg_s;
    plan.waypoint_times_s.push_back(t);
    plan.waypoint_positions_rad.push_back(below);
  }
  // The middle third of each leg: the speed is near its top and changes least there.
  plan.window_s = s.sweep_leg_s / 3.0;
  plan.duration_s = t;
  return plan;
}

std::string GravityPlanRequest::to_line() const {
  char b[512];
  std::snprintf(b, sizeof b,
                " postures %d spread_rad %.17g margin_rad %.17g amplitude_rad %.17g leg_s %.17g "
                "move_s %.17g seed %u",
                settings.postures, settings.posture_spread_rad, settings.limit_margin_rad,
                settings.sweep_amplitude_rad, settings.sweep_leg_s, settings.move_s,
                static_cast<unsigned>(settings.seed));
  return "gravity_plan joints " + std::to_string(start_rad.size()) + " start_rad " +
         join(start_rad) + " min_rad " + join(min_rad) + " max_rad " + join(max_rad) + b;
}

GravityPlanRequest GravityPlanRequest::from_line(const std::string& line) {
  std::istringstream in(line);
  std::string word;
  if (!(in >> word) || word != "gravity_plan") fail("not a gravity plan line: '" + line + "'");
  std::map<std::string, std::string> values;
  for (std::string key, value; in >> key;) {
    if (!(in >> value)) fail("gravity plan line: '" + key + "' has no value");
    values[key] = value;
  }
  auto text = [&](const char* k) {
    const auto it = values.find(k);
    if (it == values.end()) fail(std::string("gravity plan line: no ") + k);
    return it->second;
  };
  auto number = [&](const char* k) {
    const std::vector<double> v = split(k, text(k), false);
    if (v.size() != 1) fail(std::string("gravity plan line: ") + k + " must be one number");
    return v[0];
  };
  GravityPlanRequest r;
  r.start_rad = split("start_rad", text("start_rad"), false);
  r.min_rad = split("min_rad", text("min_rad"), true);
  r.max_rad = split("max_rad", text("max_rad"), true);
  const double joints = number("joints");
  if (joints != static_cast<double>(r.start_rad.size()) || r.min_rad.size() != r.start_rad.size() ||
      r.max_rad.size() != r.start_rad.size())
    fail("gravity plan line: joints, start_rad, min_rad and max_rad disagree on the joint count");
  const double postures = number("postures");
  if (postures != std::floor(postures) || postures < 2 || postures > 1000)
    fail("gravity plan line: postures must be a whole number in 2..1000");
  r.settings.postures = static_cast<int>(postures);
  r.settings.posture_spread_rad = number("spread_rad");
  r.settings.limit_margin_rad = number("margin_rad");
  r.settings.sweep_amplitude_rad = number("amplitude_rad");
  r.settings.sweep_leg_s = number("leg_s");
  r.settings.move_s = number("move_s");
  const double seed = number("seed");
  if (seed != std::floor(seed) || seed < 0 || seed > 4294967295.0)
    fail("gravity plan line: seed must be a whole number");
  r.settings.seed = static_cast<uint32_t>(seed);
  return r;
}

}  // namespace ltp::identify
