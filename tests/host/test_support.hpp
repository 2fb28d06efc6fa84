// Helpers shared by the host tests: the bundled robots and reproducible random states.
#pragma once

#include <random>
#include <string>

#include <Eigen/Core>

#include "ltp/host/dynamics.hpp"
#include "ltp/host/model_loader.hpp"
#include "ltp/source_tree.hpp"

namespace ltp::host::test {

inline std::string model_path(const std::string& relative) {
  return std::string(ltp::source_tree::models_dir()) + "/" + relative;
}

inline Model load(const std::string& relative) {
  return load_robot(model_path(relative)).model;
}

// Random joint state within +-range (positions inside the joint limits where they are finite).
inline VectorX random_positions(const Model& model, std::mt19937& rng) {
  VectorX q(model.coordinates());
  for (int i = 0; i < model.coordinates(); ++i) {
    const JointLimits& l = model.joints[static_cast<std::size_t>(i)].limits;
    const double lo = std::isfinite(l.position_min_rad) ? l.position_min_rad : -3.0;
    const double hi = std::isfinite(l.position_max_rad) ? l.position_max_rad : 3.0;
    q[i] = std::uniform_real_distribution<double>(lo, hi)(rng);
  }
  return q;
}

inline VectorX random_vector(int n, double range, std::mt19937& rng) {
  VectorX v(n);
  for (int i = 0; i < n; ++i) v[i] = std::uniform_real_distribution<double>(-range, range)(rng);
  return v;
}

// ||a - b|| / max(||b||, floor): relative error with a floor for (near-)zero references.
template <class A, class B>
double relative_error(const A& a, const B& b, double floor = 1e-6) {
  return (a - b).norm() / std::max(b.norm(), floor);
}

}  // namespace ltp::host::test
