// Per-cycle cost of the host's model and control code (Google Benchmark; docs/host.md has the
// figures). The dynamics bundle of a 7-joint arm (M, C^T qd, G, end-effector J, the per-joint
// cycle terms) runs in the same program as Orocos KDL doing M, C qd, G and J on the same chain,
// so the two are measured under the same conditions and their ratio is meaningful.
#include <benchmark/benchmark.h>

#include <random>
#include <string>

#include <kdl/chaindynparam.hpp>
#include <kdl/chainjnttojacsolver.hpp>

#include "kdl_chain.hpp"
#include "ltp/host/admittance.hpp"
#include "ltp/host/dynamics.hpp"
#include "ltp/host/model_loader.hpp"
#include "ltp/host/wrench.hpp"
#include "ltp/source_tree.hpp"

namespace {

using namespace ltp::host;

Model load(const char* relative) {
  return load_robot(std::string(ltp::source_tree::models_dir()) + "/" + relative).model;
}

// A fixed set of states inside the limits, cycled through so no branch predictor or cache
// learns one state.
struct States {
  std::vector<VectorX> q, qd;
  States(const Model& model, int count) {
    std::mt19937 rng(1);
    for (int s = 0; s < count; ++s) {
      VectorX a(model.coordinates()), b(model.coordinates());
      for (int i = 0; i < model.coordinates(); ++i) {
        const JointLimits& l = model.joints[static_cast<std::size_t>(i)].limits;
        const double lo = std::isfinite(l.position_min_rad) ? l.position_min_rad : -1.0;
        const double hi = std::isfinite(l.position_max_rad) ? l.position_max_rad : 1.0;
        a[i] = std::uniform_real_distribution<double>(lo, hi)(rng);
        b[i] = std::uniform_real_distribution<double>(-1.0, 1.0)(rng);
      }
      q.push_back(a);
      qd.push_back(b);
    }
  }
};

constexpr int kStates = 64;

// cycle_terms: M, C^T qd, G, end-effector J and the per-joint terms (plus C qd, Hg, cg, Jg
// where the model's observers or base need them).
void cycle_bundle(benchmark::State& state, const char* file) {
  const Model model = load(file);
  Data data(model);
  const States states(model, kStates);
  std::size_t k = 0;
  for (auto _ : state) {
    cycle_terms(model, data, states.q[k], states.qd[k]);
    benchmark::DoNotOptimize(data.M.data());
    benchmark::DoNotOptimize(data.cycle.data());
    k = (k + 1) % kStates;
  }
}

// KDL on the same chain: M, C qd, G, J (C qd is what KDL offers; it has no C^T qd).
void kdl_bundle(benchmark::State& state, const char* file) {
  const Model model = load(file);
  const KDL::Chain chain = reference::kdl_chain_to_frame(model, model.end_effector_frame);
  const unsigned n = chain.getNrOfJoints();
  const Vector3& g = model.gravity_m_s2;
  KDL::ChainDynParam dynamics(chain, KDL::Vector(g.x(), g.y(), g.z()));
  KDL::ChainJntToJacSolver jacobian(chain);
  KDL::JntArray q(n), qd(n), c(n), grav(n);
  KDL::JntSpaceInertiaMatrix m(n);
  KDL::Jacobian j(n);
  const States states(model, kStates);
  std::size_t k = 0;
  for (auto _ : state) {
    q.data = states.q[k];
    qd.data = states.qd[k];
    dynamics.JntToMass(q, m);
    dynamics.JntToCoriolis(q, qd, c);
    dynamics.JntToGravity(q, grav);
    jacobian.JntToJac(q, j);
    benchmark::DoNotOptimize(m.data.data());
    benchmark::DoNotOptimize(c.data.data());
    benchmark::DoNotOptimize(grav.data.data());
    benchmark::DoNotOptimize(j.data.data());
    k = (k + 1) % kStates;
  }
}

void admittance_step(benchmark::State& state, const char* file) {
  const Model model = load(file);
  Data data(model);
  const int n = model.actuated_joints();
  const States states(model, kStates);
  AdmittanceController admittance(model, AdmittanceSettings::defaults_for(model));
  cycle_terms(model, data, states.q[0], states.qd[0]);
  admittance.reset(states.q[0].tail(n), VectorX::Zero(n));
  const MatrixX inertia = model.base_coordinates > 0 ? data.Hg : data.M.bottomRightCorner(n, n);
  VectorX tau = VectorX::Constant(n, 0.3);
  for (auto _ : state) {
    admittance.step(inertia, tau, 1e-3);
    benchmark::DoNotOptimize(admittance.velocity_ref_rad_s().data());
    tau = -tau;  // push back and forth: stays inside the limits
  }
}

void wrench_estimate(benchmark::State& state, const char* file) {
  const Model model = load(file);
  Data data(model);
  const States states(model, kStates);
  WrenchEstimator estimator(model);
  cycle_terms(model, data, states.q[0], states.qd[0]);
  const VectorX tau = VectorX::Constant(model.actuated_joints(), 0.3);
  for (auto _ : state) {
    benchmark::DoNotOptimize(estimator.estimate(data, tau).data());
  }
}

BENCHMARK_CAPTURE(cycle_bundle, yumi_arm_7, "yumi_arm/yumi_arm.yaml");
BENCHMARK_CAPTURE(kdl_bundle, yumi_arm_7, "yumi_arm/yumi_arm.yaml");
BENCHMARK_CAPTURE(cycle_bundle, panda_7, "panda/panda.yaml");
BENCHMARK_CAPTURE(kdl_bundle, panda_7, "panda/panda.yaml");
BENCHMARK_CAPTURE(cycle_bundle, air_floating_planar_3p3,
                  "air_floating_planar/air_floating_planar.yaml");
BENCHMARK_CAPTURE(admittance_step, yumi_arm_7, "yumi_arm/yumi_arm.yaml");
BENCHMARK_CAPTURE(wrench_estimate, yumi_arm_7, "yumi_arm/yumi_arm.yaml");
BENCHMARK_CAPTURE(wrench_estimate, air_floating_planar_3p3,
                  "air_floating_planar/air_floating_planar.yaml");

}  // namespace

BENCHMARK_MAIN();
