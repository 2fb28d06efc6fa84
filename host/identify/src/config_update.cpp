#include "ltp/identify/config_update.hpp"

#include <cctype>
#include <cstdio>
#include <cstring>
#include <sstream>

namespace ltp::identify {
namespace {

std::vector<std::string> split_lines(const std::string& text) {
  std::vector<std::string> lines;
  std::string line;
  std::istringstream in(text);
  while (std::getline(in, line)) lines.push_back(line);
  return lines;
}

int indentation(const std::string& line) {
  int n = 0;
  while (n < static_cast<int>(line.size()) && line[static_cast<std::size_t>(n)] == ' ') ++n;
  return n;
}

bool blank_or_comment(const std::string& line) {
  const std::size_t k = line.find_first_not_of(' ');
  return k == std::string::npos || line[k] == '#';
}

// Four significant digits: the identification's own precision is about 0.1 %.
std::string number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g", v);
  return buf;
}

// Replaces `key: <number>` on the line (the key as a whole word); false when it is not there.
// Plain string code: GCC 12's std::regex trips -Wmaybe-uninitialized in the sanitizer build.
bool replace_value(std::string& line, const std::string& key, double value) {
  const std::string pattern = key + ":";
  for (std::size_t at = line.find(pattern); at != std::string::npos;
       at = line.find(pattern, at + 1)) {
    const bool word_start =
        at == 0 || !(std::isalnum(static_cast<unsigned char>(line[at - 1])) || line[at - 1] == '_');
    if (!word_start) continue;
    std::size_t begin = at + pattern.size();
    while (begin < line.size() && line[begin] == ' ') ++begin;
    std::size_t end = begin;
    while (end < line.size() && std::strchr("+-0123456789.eE", line[end]) != nullptr) ++end;
    if (end == begin) return false;
    line.replace(begin, end - begin, number(value));
    return true;
  }
  return false;
}

}  // namespace

std::string update_friction(const std::string& config_text, const std::string& joint_name,
                            const FrictionUpdate& update, std::vector<ChangedLine>* changes) {
  std::vector<std::string> lines = split_lines(config_text);
  const std::string where = "joint '" + joint_name + "': ";
  // The joint's block: its key line under `joints:`, then every line indented deeper.
  int key_line = -1;
  for (std::size_t k = 0; k < lines.size(); ++k) {
    const std::string& l = lines[k];
    const int ind = indentation(l);
    if (ind > 0 &&
        l.compare(static_cast<std::size_t>(ind), joint_name.size() + 1, joint_name + ":") == 0) {
      key_line = static_cast<int>(k);
      break;
    }
  }
  if (key_line < 0) throw ConfigUpdateError(where + "not found in the config");
  const int key_indent = indentation(lines[static_cast<std::size_t>(key_line)]);
  int friction_line = -1;
  for (std::size_t k = static_cast<std::size_t>(key_line) + 1; k < lines.size(); ++k) {
    if (blank_or_comment(lines[k])) continue;
    if (indentation(lines[k]) <= key_indent) break;
    const std::string body = lines[k].substr(static_cast<std::size_t>(indentation(lines[k])));
    if (body.rfind("friction:", 0) == 0) {
      friction_line = static_cast<int>(k);
      break;
    }
  }
  if (friction_line < 0) throw ConfigUpdateError(where + "has no friction line to update");
  std::string line = lines[static_cast<std::size_t>(friction_line)];
  const std::size_t open = line.find('{'), close = line.rfind('}');
  if (open == std::string::npos || close == std::string::npos || close < open) {
    throw ConfigUpdateError(
        where + "its friction is not a one-line flow map ({...}); write the values by hand");
  }
  const std::string before = line;
  auto set = [&](const char* key, const std::optional<double>& v) {
    if (!v) return;
    if (!replace_value(line, key, *v))
      throw ConfigUpdateError(where + "its friction line has no '" + key + "' to update");
  };
  set("coulomb_min_nm", update.coulomb_min_nm);
  set("coulomb_max_nm", update.coulomb_max_nm);
  set("coulomb_nm", update.coulomb_nm);
  set("viscous_nm_s_rad", update.viscous_nm_s_rad);
  set("breakaway_nm", update.breakaway_nm);
  set("stribeck_velocity_rad_s", update.stribeck_velocity_rad_s);
  lines[static_cast<std::size_t>(friction_line)] = line;
  if (changes && line != before) changes->push_back({friction_line + 1, before, line});
  std::string out;
  for (const std::string& l : lines) out += l + "\n";
  if (!config_text.empty() && config_text.back() != '\n') out.pop_back();
  return out;
}

std::string update_payload(const std::string& config_text, double mass_kg, const double (&com_m)[3],
                           const std::string& frame, std::vector<ChangedLine>* changes) {
  std::vector<std::string> lines = split_lines(config_text);
  const std::string line = "payload: {mass_kg: " + number(mass_kg) + ", com_m: [" +
                           number(com_m[0]) + ", " + number(com_m[1]) + ", " + number(com_m[2]) +
                           "], frame: " + frame + "}  # identified (identify gravity)";
  int at = -1;
  for (std::size_t k = 0; k < lines.size(); ++k) {
    if (lines[k].rfind("payload:", 0) == 0) {
      at = static_cast<int>(k);
      break;
    }
  }
  std::string before;
  if (at >= 0) {
    before = lines[static_cast<std::size_t>(at)];
    const std::size_t open = before.find('{'), close = before.rfind('}');
    if (open == std::string::npos || close == std::string::npos || close < open)
      throw ConfigUpdateError(
          "payload: the config's payload is not a one-line flow map ({...}); write the values by "
          "hand");
    lines[static_cast<std::size_t>(at)] = line;
  } else {
    lines.push_back(line);
    at = static_cast<int>(lines.size()) - 1;
  }
  if (changes && line != before) changes->push_back({at + 1, before, line});
  std::string out;
  for (const std::string& l : lines) out += l + "\n";
  return out;
}

std::string describe_changes(const std::string& file, const std::vector<ChangedLine>& changes) {
  std::ostringstream s;
  for (const ChangedLine& c : changes) {
    s << file << ":" << c.line << "\n-" << c.before << "\n+" << c.after << "\n";
  }
  return s.str();
}

}  // namespace ltp::identify
