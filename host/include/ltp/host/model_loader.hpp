// Loading a robot: a URDF (through urdfdom) for the kinematics, inertias and limits, plus the
// project's YAML config (through yaml-cpp) for what URDF does not hold: the base kind, gravity,
// the board tick, and per joint the CAN node id, motor, friction model, observer design and
// limit overrides. The format is described in docs/host.md; the bundled robots are in models/.
//
// Loading is all or nothing: the Model is built in a local and returned only once everything
// has been checked; any error throws ModelError naming the file and the line (YAML) or the
// element (URDF) at fault.
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

#include "ltp/host/model.hpp"

namespace ltp::host {

class ModelError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct LoadedRobot {
  Model model;
  std::vector<std::string> warnings;  // e.g. a bare URDF loaded with default actuators
};

// path: a project config (.yaml / .yml) naming its URDF, or a bare URDF (.urdf), which loads
// as a fixed-base robot with default actuator parameters and a warning saying so.
LoadedRobot load_robot(const std::string& path);

// The same from in-memory text (tests, tools); base_directory resolves the config's `urdf:`.
LoadedRobot load_robot_from_urdf_text(const std::string& urdf_text, const std::string& source_name);
LoadedRobot load_robot_from_config_text(const std::string& yaml_text,
                                        const std::string& source_name,
                                        const std::string& base_directory);

}  // namespace ltp::host
