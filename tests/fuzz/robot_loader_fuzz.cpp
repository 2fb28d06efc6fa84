// The robot loaders (host model_loader.hpp) against damaged files: the bundled YuMi arm's URDF
// (LTP_FUZZ_LOADER=1, load_robot_from_urdf_text) or its project config (LTP_FUZZ_LOADER=2,
// load_robot_from_config_text, its URDF read from models/yumi_arm), edited as the fuzzer says:
// at an offset the input chooses, some bytes of the file removed and the input's own bytes put
// in their place. Starting from a real file reaches the loaders' checks (limits, inertials,
// the tree, keys and ranges) instead of stopping at the first syntax error.
// Invariants: no crash, no sanitizer report; the only exception is host::ModelError (a clear
// message), and a model that loads has positive masses, ordered finite limits and a non-empty
// name for each joint.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <fstream>
#include <iterator>
#include <string>

#include "ltp/host/model_loader.hpp"
#include "ltp/source_tree.hpp"

namespace {

const std::string& original() {
  static const std::string text = [] {
    const std::string path =
        std::string(ltp::source_tree::models_dir()) +
        (LTP_FUZZ_LOADER == 1 ? "/yumi_arm/yumi_arm.urdf" : "/yumi_arm/yumi_arm.yaml");
    std::ifstream in(path, std::ios::binary);
    std::string t((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    if (t.empty()) {
      std::fprintf(stderr, "fuzz setup: cannot read %s\n", path.c_str());
      std::abort();
    }
    return t;
  }();
  return text;
}

[[noreturn]] void invariant_failed(const char* what) {
  std::fprintf(stderr, "fuzz invariant failed: %s\n", what);
  std::abort();
}

void check(const ltp::host::Model& m) {
  for (std::size_t k = 0; k < m.joints.size(); ++k) {
    const ltp::host::Joint& j = m.joints[k];
    if (!(std::isfinite(j.body.mass_kg) && j.body.mass_kg >= 0.0))
      invariant_failed("a body loaded with a mass that is not finite and >= 0");
    if (!j.body.inertia_com_kgm2.allFinite() || !j.body.com_m.allFinite())
      invariant_failed("a body loaded with a non-finite inertia");
    if (j.name.empty()) invariant_failed("a joint loaded without a name");
    if (j.parent >= static_cast<int>(k)) invariant_failed("joints not in topological order");
    if (!(j.limits.position_min_rad < j.limits.position_max_rad))
      invariant_failed("a joint loaded with empty or reversed limits");
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 3) return 0;
  const std::string& base = original();
  const std::size_t offset = (static_cast<std::size_t>(data[0]) << 8 | data[1]) % (base.size() + 1);
  const std::size_t removed = std::min<std::size_t>(data[2] % 64, base.size() - offset);
  std::string text = base.substr(0, offset);
  text.append(reinterpret_cast<const char*>(data + 3), size - 3);
  text.append(base, offset + removed, std::string::npos);
  try {
    const ltp::host::LoadedRobot r =
        LTP_FUZZ_LOADER == 1
            ? ltp::host::load_robot_from_urdf_text(text, "fuzz.urdf")
            : ltp::host::load_robot_from_config_text(
                  text, "fuzz.yaml", std::string(ltp::source_tree::models_dir()) + "/yumi_arm");
    check(r.model);
  } catch (const ltp::host::ModelError&) {
    // The loaders' one kind of refusal: fine.
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fuzz invariant failed: an exception other than ModelError: %s\n",
                 e.what());
    std::abort();
  }
  return 0;
}
