#include "ltp/host/admittance_stability.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/Eigenvalues>

#include "ltp/host/dynamics.hpp"
#include "ltp/host/observer_gains.hpp"

namespace ltp::host {
namespace {

// Polynomials as coefficient vectors, lowest power first.
using Poly = std::vector<double>;

Poly mul(const Poly& a, const Poly& b) {
  Poly r(a.size() + b.size() - 1, 0.0);
  for (std::size_t i = 0; i < a.size(); ++i) {
    for (std::size_t k = 0; k < b.size(); ++k) r[i + k] += a[i] * b[k];
  }
  return r;
}

Poly add(Poly a, const Poly& b) {
  if (b.size() > a.size()) a.resize(b.size(), 0.0);
  for (std::size_t i = 0; i < b.size(); ++i) a[i] += b[i];
  return a;
}

// Roots by the companion matrix's eigenvalues.
std::vector<std::complex<double>> roots(Poly p) {
  while (p.size() > 1 && p.back() == 0.0) p.pop_back();
  const int n = static_cast<int>(p.size()) - 1;
  if (n < 1) return {};
  Eigen::MatrixXd c = Eigen::MatrixXd::Zero(n, n);
  for (int i = 1; i < n; ++i) c(i, i - 1) = 1.0;
  for (int i = 0; i < n; ++i)
    c(i, n - 1) = -p[static_cast<std::size_t>(i)] / p[static_cast<std::size_t>(n)];
  const Eigen::VectorXcd ev = Eigen::EigenSolver<Eigen::MatrixXd>(c, false).eigenvalues();
  return std::vector<std::complex<double>>(ev.data(), ev.data() + ev.size());
}

void check(double v, const char* name, bool positive) {
  if (!std::isfinite(v) || (positive ? v <= 0.0 : v < 0.0)) {
    throw StabilityError(std::string(name) + " = " + std::to_string(v) + " must be finite and " +
                         (positive ? "> 0" : ">= 0"));
  }
}

}  // namespace

std::vector<std::complex<double>> loop_poles(const JointLoop& l) {
  check(l.inertia_kgm2, "inertia_kgm2", true);
  check(l.admittance_inertia_kgm2, "admittance_inertia_kgm2", true);
  check(l.observer_k2_per_s2, "observer_k2_per_s2", true);
  check(l.grip_stiffness_nm_rad, "grip_stiffness_nm_rad", false);
  check(l.grip_damping_nms_rad, "grip_damping_nms_rad", false);
  check(l.admittance_damping_nms_rad, "admittance_damping_nms_rad", false);
  check(l.kp_nm_rad, "kp_nm_rad", false);
  check(l.kd_nms_rad, "kd_nms_rad", false);
  check(l.observer_k1_per_s, "observer_k1_per_s", false);
  check(l.delay_s, "delay_s", false);
  const Poly plant = {l.kp_nm_rad, l.kd_nms_rad, l.inertia_kgm2};       // P
  const Poly grip = {l.grip_stiffness_nm_rad, l.grip_damping_nms_rad};  // H
  const Poly pd = {l.kp_nm_rad, l.kd_nms_rad};                          // C
  const Poly admittance = {0.0, l.admittance_damping_nms_rad, l.admittance_inertia_kgm2};
  const Poly observer = {l.observer_k2_per_s2, l.observer_k1_per_s, 1.0};
  const Poly delay_den = {1.0, 0.5 * l.delay_s}, delay_num = {1.0, -0.5 * l.delay_s};
  const Poly left = mul(mul(mul(add(plant, grip), admittance), observer), delay_den);
  Poly right = mul(mul(grip, pd), delay_num);
  for (double& c : right) c *= l.observer_k2_per_s2;
  return roots(add(left, right));
}

LoopMargin loop_margin(const JointLoop& l) {
  LoopMargin m;
  m.damping_ratio = 1e300;
  bool any = false;
  for (const std::complex<double>& s : loop_poles(l)) {
    const double magnitude = std::abs(s);
    // The admittance's free integrator (a root at 0 when nothing holds the joint): not a mode.
    if (magnitude < 1e-9) continue;
    const double zeta = -s.real() / magnitude;
    if (zeta < m.damping_ratio) {
      m.damping_ratio = zeta;
      m.least_damped_pole_per_s = s;
      m.frequency_rad_s = magnitude;
      any = true;
    }
  }
  if (!any) m.damping_ratio = 1.0;
  m.stable = m.damping_ratio > 0.0;
  return m;
}

std::vector<JointLoop> joint_loops(const Model& model, const VectorX& q, const LoopSettings& s) {
  const int n = model.actuated_joints();
  if (q.size() != model.coordinates())
    throw StabilityError("q has " + std::to_string(q.size()) + " entries, the model " +
                         std::to_string(model.coordinates()));
  auto sized = [&](const std::vector<double>& v, const char* name) {
    if (static_cast<int>(v.size()) != n) {
      throw StabilityError(std::string(name) + ": " + std::to_string(v.size()) + " values for " +
                           std::to_string(n) + " joints");
    }
  };
  sized(s.damping_nms_per_rad, "damping_nms_per_rad");
  sized(s.kp_nm_rad, "kp_nm_rad");
  sized(s.kd_nms_rad, "kd_nms_rad");
  check(s.inertia_scale, "inertia_scale", true);
  check(s.grip.stiffness_n_m, "grip stiffness_n_m", false);
  check(s.grip.damping_ns_m, "grip damping_ns_m", false);
  Data data(model);
  forward_kinematics(model, data, q);
  mass_matrix(model, data);
  frame_jacobian(model, data, model.end_effector_frame);
  std::vector<JointLoop> loops;
  const int nb = model.base_coordinates;
  for (int j = 0; j < n; ++j) {
    JointLoop l;
    const int c = nb + j;
    l.inertia_kgm2 = data.M(c, c);
    const double lever2 = data.J.col(c).head<3>().squaredNorm();
    l.grip_stiffness_nm_rad = s.grip.stiffness_n_m * lever2;
    l.grip_damping_nms_rad = s.grip.damping_ns_m * lever2;
    l.admittance_inertia_kgm2 = s.inertia_scale * l.inertia_kgm2;
    l.admittance_damping_nms_rad = s.damping_nms_per_rad[static_cast<std::size_t>(j)];
    l.kp_nm_rad = s.kp_nm_rad[static_cast<std::size_t>(j)];
    l.kd_nms_rad = s.kd_nms_rad[static_cast<std::size_t>(j)];
    const JointObserverDesign d = design_observer(model, j, s.tick_s);
    l.observer_k1_per_s = d.continuous[1].k1_per_s;
    l.observer_k2_per_s2 = d.continuous[1].k2_per_s2;
    l.delay_s = s.host_cycle_s;
    loops.push_back(l);
  }
  return loops;
}

}  // namespace ltp::host
