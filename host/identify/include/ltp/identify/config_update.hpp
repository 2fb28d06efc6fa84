// Writing identified friction into a robot config (docs/host.md format) as text, so that the
// file's comments, order and layout stay as the user wrote them: only the numbers of the joint's
// `friction:` line change. The line must be a one-line flow map (as every bundled config
// writes it); anything else is refused with the joint and the reason, and nothing is changed.
#pragma once

#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace ltp::identify {

class ConfigUpdateError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The identified values for one joint; a value not set keeps the config's.
struct FrictionUpdate {
  std::optional<double> coulomb_min_nm, coulomb_max_nm;  // two_sigmoid
  std::optional<double> coulomb_nm;                      // coulomb_viscous
  std::optional<double> viscous_nm_s_rad;
  std::optional<double> breakaway_nm;             // presliding
  std::optional<double> stribeck_velocity_rad_s;  // presliding
};

struct ChangedLine {
  int line = 0;  // 1-based
  std::string before, after;
};

// The config text with joint `joint_name`'s friction line updated; `changes` (if given) gets
// the line as it was and as it is. Throws ConfigUpdateError when the joint or its friction line
// is not found, the line is not a one-line flow map, or a key to update is not on it.
std::string update_friction(const std::string& config_text, const std::string& joint_name,
                            const FrictionUpdate& update,
                            std::vector<ChangedLine>* changes = nullptr);

// The config text with its top-level `payload:` line set to the identified tool (a one-line
// flow map: {mass_kg, com_m, frame}); added as the file's last line when there is none. Throws
// ConfigUpdateError when a `payload:` entry spans several lines (not rewritten: the user's
// layout) and changes nothing then.
std::string update_payload(const std::string& config_text, double mass_kg, const double (&com_m)[3],
                           const std::string& frame, std::vector<ChangedLine>* changes = nullptr);

// "-   old\n+   new" per changed line, with its line number: what --write shows.
std::string describe_changes(const std::string& file, const std::vector<ChangedLine>& changes);

}  // namespace ltp::identify
