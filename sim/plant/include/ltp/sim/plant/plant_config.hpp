// Plant parameters from a YAML file (format: docs/simulation.md, example:
// sim/plant/config/seven_joint_arm.yaml).
//
// Every error is a ConfigError whose message starts with "<file>:<line>:<column>: " and names
// the key: syntax errors, unknown keys (typos are not silently ignored), missing keys, values
// of the wrong type or out of range, and parameters that fail the models' own validate().
// Joints inherit every key they do not set from `joint_defaults`.
#pragma once

#include <filesystem>
#include <stdexcept>
#include <string>
#include <string_view>

#include "ltp/sim/plant/plant.hpp"

namespace ltp::sim {

class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

PlantParameters load_plant_config(const std::filesystem::path& path);
// The same from text; source_name stands for the file name in messages.
PlantParameters parse_plant_config(std::string_view yaml_text, const std::string& source_name);

}  // namespace ltp::sim
