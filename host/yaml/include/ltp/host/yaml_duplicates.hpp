// yaml-cpp accepts a key given twice in one map and node[key] then finds one of them: a config
// with `base:` twice loaded silently with either value. Every config reader (robot, simulation,
// plant) runs this over the whole document first and refuses the file, naming the key and both
// lines.
#pragma once

#include <map>
#include <optional>
#include <string>

#include <yaml-cpp/yaml.h>

namespace ltp::host {

struct DuplicateKey {
  YAML::Mark mark;      // of the second occurrence
  std::string message;  // "key 'base' is given twice (lines 3 and 7)"
};

inline std::optional<DuplicateKey> first_duplicate_key(const YAML::Node& node) {
  if (node.IsMap()) {
    std::map<std::string, int> seen;  // key -> its line (1-based)
    for (const auto& kv : node) {
      if (kv.first.IsScalar()) {
        const std::string key = kv.first.Scalar();
        const int line = kv.first.Mark().line + 1;
        const auto [at, inserted] = seen.emplace(key, line);
        if (!inserted) {
          return DuplicateKey{kv.first.Mark(), "key '" + key + "' is given twice (lines " +
                                                   std::to_string(at->second) + " and " +
                                                   std::to_string(line) + ")"};
        }
      }
      if (auto d = first_duplicate_key(kv.second)) return d;
    }
  } else if (node.IsSequence()) {
    for (const auto& item : node) {
      if (auto d = first_duplicate_key(item)) return d;
    }
  }
  return std::nullopt;
}

}  // namespace ltp::host
