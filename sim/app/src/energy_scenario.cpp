// ltp-sim scenario: the plant's energy error in free motion (run_energy). Shared parts:
// guided_session.hpp, scenario_output.hpp.
#include <unistd.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <limits>
#include <memory>
#include <numbers>
#include <random>
#include <sstream>

#include "guided_session.hpp"
#include "ltp/host/dynamics.hpp"
#include "ltp/host/wrench.hpp"
#include "ltp/sim/app/estimate_quality.hpp"
#include "ltp/sim/app/sim_config.hpp"
#include "ltp/sim/loop/host_rigid_body_model.hpp"
#include "ltp/teach/recording_file.hpp"
#include "scenario_list.hpp"
#include "scenario_output.hpp"

namespace ltp::sim::app {

using coordinator::HostMode;

namespace {

// ---- energy: the plant's integration error in free motion -------------------------------------

struct EnergyRun {
  std::vector<double> t, relative_error;  // (E(t) - E0) / peak kinetic energy
  double worst = 0.0;                     // largest |E - E0| / peak kinetic energy
  double final = 0.0;                     // the same at the end: the drift
  double worst_j = 0.0;
  double peak_kinetic_j = 0.0;
  double e0_j = 0.0;
  double peak_joint_speed_rad_s = 0.0;
  long steps = 0;
};

// The plant alone (no boards: they would put energy in) with friction, hand and walls removed and
// the motors at zero current, so that only the rigid body (gravity included, rotor inertia
// included) moves: its energy E = T + V + sum 1/2 N^2 J_rotor qd_i^2 is conserved exactly by the
// equations, and whatever changes is the integrator's error. A motor push (push_current_a for
// push_s) gives a robot without gravity in its plane something to do; E0 is taken after it.
EnergyRun free_motion(const host::LoadedRobot& robot, PlantParameters p, const Eigen::VectorXd& q0,
                      double step_s, double duration_s, const std::vector<double>& push_current_a,
                      double push_s) {
  p.step_s = step_s;
  p.hand.reset();
  p.walls.clear();
  for (PlantJoint& j : p.joints) j.friction.reset();
  auto model = std::make_shared<HostRigidBodyModel>(robot.model);
  Plant plant(model, p, q0);
  const int nb = p.free_coordinates;
  auto energy = [&]() {
    double rotor = 0.0;
    for (std::size_t j = 0; j < plant.joint_count(); ++j) {
      const double v = plant.velocity()[nb + static_cast<int>(j)];
      rotor += 0.5 * plant.motor(j).reflected_inertia_kgm2() * v * v;
    }
    const double kinetic = model->kinetic_energy_j(plant.position(), plant.velocity()) + rotor;
    return std::pair<double, double>{kinetic,
                                     kinetic + model->potential_energy_j(plant.position())};
  };
  for (std::size_t j = 0; j < push_current_a.size(); ++j)
    plant.command_current_a(j, push_current_a[j]);
  const auto push_steps = static_cast<long>(std::lround(push_s / step_s));
  for (long i = 0; i < push_steps; ++i) plant.step();
  for (std::size_t j = 0; j < plant.joint_count(); ++j) plant.command_current_a(j, 0.0);
  // The current loop (first order, 0.1 ms) decays in a few steps; 2 ms leave it below 1e-8.
  const auto settle_steps = static_cast<long>(std::lround(2e-3 / step_s));
  for (long i = 0; i < settle_steps; ++i) plant.step();
  EnergyRun r;
  r.e0_j = energy().second;
  std::vector<double> error_j;
  const auto steps = static_cast<long>(std::lround(duration_s / step_s));
  const long every = std::max(1L, static_cast<long>(std::lround(1e-3 / step_s)));
  for (long i = 1; i <= steps; ++i) {
    plant.step();
    const auto [kinetic, total] = energy();
    r.peak_kinetic_j = std::max(r.peak_kinetic_j, kinetic);
    r.peak_joint_speed_rad_s =
        std::max(r.peak_joint_speed_rad_s, plant.velocity()
                                               .tail(static_cast<Eigen::Index>(plant.joint_count()))
                                               .cwiseAbs()
                                               .maxCoeff());
    r.worst_j = std::max(r.worst_j, std::abs(total - r.e0_j));
    if (i % every == 0 || i == steps) {
      r.t.push_back(static_cast<double>(i) * step_s);
      error_j.push_back(total - r.e0_j);
    }
  }
  r.steps = steps;
  for (double e : error_j) r.relative_error.push_back(e / r.peak_kinetic_j);
  r.worst = r.worst_j / r.peak_kinetic_j;
  r.final = error_j.empty() ? 0.0 : error_j.back() / r.peak_kinetic_j;
  return r;
}

}  // namespace

ScenarioResult run_energy(const RunOptions& o) {
  const auto start = Clock::now();
  ScenarioResult r{"energy", "The plant's energy error in free motion (integration at 10 kHz)",
                   {},       {},
                   {},       {},
                   {},       0,
                   0,        cpu_s()};
  const double duration = o.duration_s.value_or(10.0);
  // The YuMi arm released at rest from the demo's posture under gravity, frictionless: a
  // chaotic 7-joint swing. And seed 001's floating robot, pushed by its motors for 0.2 s and
  // then free: base and arm exchange momentum without gravity in the plane.
  const SimConfig yumi = load(o, "demo.yaml");
  const SimConfig floating = load_sim_config(o.source_dir / "sim/config/air_floating_sim.yaml");
  const std::vector<double> push = {0.3, -0.2, 0.05};  // A for 0.2 s: joints up to about 2 rad/s
  // The YuMi arm without gravity, pushed by its motors for 0.2 s; frictionless, the light wrist
  // joints take up speed from the others (a 10 times larger push whirls them at 36 rad/s).
  host::LoadedRobot weightless = yumi.robot;
  weightless.model.gravity_m_s2.setZero();
  const std::vector<double> yumi_push = {0.03, -0.03, 0.03, 0.02,
                                         0.0,  0.0,   0.0};  // A for 0.2 s, joints 1-4
  const double h = yumi.plant.step_s;
  const EnergyRun w10 =
      free_motion(weightless, yumi.plant, yumi.initial_position, h, duration, yumi_push, 0.2);
  const EnergyRun w20 =
      free_motion(weightless, yumi.plant, yumi.initial_position, h / 2, duration, yumi_push, 0.2);
  const EnergyRun y10 =
      free_motion(yumi.robot, yumi.plant, yumi.initial_position, h, duration, {}, 0.0);
  const EnergyRun y20 =
      free_motion(yumi.robot, yumi.plant, yumi.initial_position, h / 2, duration, {}, 0.0);
  const EnergyRun f10 = free_motion(floating.robot, floating.plant, floating.initial_position,
                                    floating.plant.step_s, duration, push, 0.2);
  const EnergyRun f20 = free_motion(floating.robot, floating.plant, floating.initial_position,
                                    floating.plant.step_s / 2, duration, push, 0.2);
  auto step_note = [](double s) {
    return std::to_string(static_cast<int>(std::lround(1.0 / s))) + " Hz step";
  };
  auto report = [&](const std::string& what, const EnergyRun& full, const EnergyRun& half,
                    double step_s, const std::string& speed_note) {
    r.metrics.push_back(
        {what + ": peak kinetic energy", full.peak_kinetic_j, "J", "the energy scale"});
    r.metrics.push_back(
        {what + ": peak joint speed", full.peak_joint_speed_rad_s, "rad/s", speed_note});
    std::ostringstream after;
    after << step_note(step_s) << ", after " << duration << " s";
    r.metrics.push_back(
        {what + ": largest energy error / peak kinetic energy", full.worst, "", step_note(step_s)});
    r.metrics.push_back(
        {what + ": energy error at the end / peak kinetic energy", full.final, "", after.str()});
    r.metrics.push_back({what + ": largest energy error / peak kinetic energy, half step",
                         half.worst, "", step_note(step_s / 2)});
    r.metrics.push_back({what + ": error ratio step / half step", full.worst / half.worst, "",
                         "2 for a first-order method"});
  };
  report("YuMi arm, no gravity, pushed", w10, w20, h, "the YuMi's limits: 3.1 to 7.0 rad/s");
  report("YuMi arm, falling under gravity", y10, y20, h,
         "a frictionless free fall whirls the wrist, far beyond its limits");
  report("air-floating robot, pushed", f10, f20, floating.plant.step_s, "URDF limit 2 rad/s");
  r.metrics.push_back({"plant steps per run at 10 kHz", static_cast<double>(y10.steps), "", ""});
  r.notes.push_back(
      "The plant alone (no boards, which would put energy in), friction, hand and walls removed, "
      "motors at zero"
      " current after an optional 0.2 s push; E = kinetic (rigid body + reflected rotor inertia) + "
      "potential,"
      " E0 2 ms after the push. The integrator is linearly implicit Euler with q1 = q0 + h v1 "
      "(sim/plant/plant.hpp):"
      " first order (the error halves with the step). With the inertia depending on q the method "
      "is not"
      " symplectic, so nothing bounds the error over long times: at working speeds it wanders "
      "within a few 1e-4"
      " of the peak kinetic energy over 10 s, in the whirling free fall it grows in steps when the "
      "wrist spins"
      " fastest. Where energy matters over long runs, halve the step (the plant's step_s) or slow "
      "the motion.");
  Csv csv({"t_s", "yumi_pushed_rel_error", "yumi_pushed_rel_error_half_step",
           "yumi_falling_rel_error", "yumi_falling_rel_error_half_step", "floating_rel_error",
           "floating_rel_error_half_step"});
  const std::size_t rows = std::min(
      {w10.t.size(), w20.t.size(), y10.t.size(), y20.t.size(), f10.t.size(), f20.t.size()});
  for (std::size_t k = 0; k < rows; ++k) {
    csv.row({y10.t[k], w10.relative_error[k], w20.relative_error[k], y10.relative_error[k],
             y20.relative_error[k], f10.relative_error[k], f20.relative_error[k]});
  }
  finish(r, o, csv, "energy: (E - E0) / peak kinetic energy in free motion, full and half step",
         {"yumi_pushed_rel_error,yumi_pushed_rel_error_half_step",
          "yumi_falling_rel_error,yumi_falling_rel_error_half_step",
          "floating_rel_error,floating_rel_error_half_step"},
         start, 6.0 * duration);
  return r;
}

}  // namespace ltp::sim::app
