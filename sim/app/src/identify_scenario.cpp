// ltp-sim run identify: issue 15's friction identification, run joint by joint on the
// firmware-in-the-loop arm through the coordinator's replay mode (the PD of the real boards on
// a planned constant-velocity trajectory), scored against the plant's LuGre friction, which the
// identification never reads. The experiment and the fits: host/identify.
#include <algorithm>
#include <cmath>
#include <fstream>
#include <iterator>
#include <map>
#include <memory>
#include <optional>
#include <sstream>

#include "identification_session.hpp"
#include "ltp/host/dynamics.hpp"
#include "ltp/identify/config_update.hpp"
#include "ltp/identify/friction_analysis.hpp"
#include "ltp/identify/friction_identification.hpp"
#include "ltp/sim/loop/simulation.hpp"
#include "ltp/teach/replay.hpp"
#include "scenario_list.hpp"
#include "scenario_output.hpp"

namespace ltp::sim::app {
namespace {

using coordinator::HostMode;

// The identification's settings for a joint: the range is the joint's position at start +-
// 0.3 rad, inside its limits by 0.05 rad (what a user would confirm for a first run).
identify::ExperimentSettings settings_for(const host::Joint& joint, double start_rad) {
  identify::ExperimentSettings s;
  const double lo =
      std::isfinite(joint.limits.position_min_rad) ? joint.limits.position_min_rad + 0.05 : -1e9;
  const double hi =
      std::isfinite(joint.limits.position_max_rad) ? joint.limits.position_max_rad - 0.05 : 1e9;
  s.range_min_rad = std::max(lo, start_rad - 0.3);
  s.range_max_rad = std::min(hi, start_rad + 0.3);
  return s;
}

// The boards run the identification block (identification_config). The PD: a stiff one lets a
// light joint slide at the slow speeds instead of sticking and slipping, but biases the
// estimate of a heavy one (YuMi joint 2 at 0.5 rad/s: -1.70 Nm at 100 rad/s, -1.60 at 30, the
// friction 1.60; docs/identification.md). So each joint starts at 30 rad/s and is stiffened,
// run again, until at most kMaxStickSlipMoves of its moves stuck and slipped (the three slowest
// speeds), or it reaches the stiffest bandwidth the boards accept (kp = M w^2 has a ceiling in
// the firmware).
constexpr double kIdentificationPdBandwidthsRadS[] = {30.0, 50.0, 70.0, 100.0};
constexpr int kMaxStickSlipMoves = 6;

struct JointRun {
  identify::JointPlan plan;
  std::vector<identify::Sample> samples;
  identify::FrictionAnalysis analysis;  // what `ltp identify friction` makes of the samples
  double simulated_s = 0.0;
  bool safe_stop = false;
  double pd_bandwidth_rad_s = 0.0;
  int pd_tries = 0;  // bandwidths run before this one slid, this one included
};

// One joint's experiment on a fresh simulated arm: hold for 0.5 s, then replay the plan for
// that joint (the others held where they are), sampling every host cycle.
// The arm with the identification block at this PD bandwidth, or none when the boards refuse
// the block (kp out of its range).
// designed_block: the boards keep the block the config designs (friction model, feedforward,
// dither, PD), as ltpd's identification runs them; only the hand and the walls are removed.
// With bandwidth_rad_s > 0 the config's board tuning asks for that PD (an ltpd started with a
// config for the identification: the same models, a stiffer position loop).
std::unique_ptr<Simulation> identification_arm(const SimConfig& config_in, double bandwidth_rad_s,
                                               bool designed_block, SimConfig& config,
                                               std::string& refused) {
  if (designed_block) {
    config = config_in;
    config.plant.hand.reset();
    config.plant.walls.clear();
    if (bandwidth_rad_s > 0) config.settings.arm.board.pd_bandwidth_rad_s = bandwidth_rad_s;
  } else {
    config = identification_config(config_in, bandwidth_rad_s);
  }
  try {
    return std::make_unique<Simulation>(config.robot, config.plant, config.initial_position,
                                        config.settings);
  } catch (const std::exception& e) {
    refused = e.what();
    return nullptr;
  }
}

JointRun run_joint_at(const SimConfig& config_in, int j, double bandwidth_rad_s,
                      bool designed_block, bool& refused_block, std::string& refused) {
  SimConfig config;
  JointRun run;
  run.pd_bandwidth_rad_s = designed_block && bandwidth_rad_s <= 0
                               ? config_in.settings.arm.board.pd_bandwidth_rad_s
                               : bandwidth_rad_s;
  const std::unique_ptr<Simulation> arm =
      identification_arm(config_in, bandwidth_rad_s, designed_block, config, refused);
  refused_block = !arm;
  if (!arm) return run;
  Simulation& sim = *arm;
  const host::Model& model = config.robot.model;
  const int n = model.actuated_joints();
  if (!sim.coordinator().request_mode(HostMode::hold))
    throw ScenarioError("the coordinator refused hold");
  sim.run_until(0.5);
  const host::VectorX q0 = sim.coordinator().measured_position_rad();
  const host::Joint& joint = model.actuated(j);
  const identify::ExperimentSettings settings = settings_for(joint, q0[j]);
  const double velocity_limit =
      std::isfinite(joint.limits.velocity_max_rad_s) ? joint.limits.velocity_max_rad_s : 2.0;
  run.plan = identify::plan_joint(j, q0[j], velocity_limit, 10.0, settings);
  std::vector<teach::Waypoint> waypoints;
  for (std::size_t k = 0; k < run.plan.waypoint_times_s.size(); ++k) {
    teach::Waypoint w;
    w.time_s = run.plan.waypoint_times_s[k];
    for (int i = 0; i < n; ++i) w.q_rad[static_cast<std::size_t>(i)] = q0[i];
    w.q_rad[static_cast<std::size_t>(j)] = run.plan.waypoint_positions_rad[k];
    waypoints.push_back(w);
  }
  std::optional<identify::DesignedBlockSampler> designed;
  if (designed_block) designed.emplace(run.plan, model.actuated(j).actuator);
  start_identification_replay(sim, waypoints, model);
  const double end_s = sim.time_s() + run.plan.duration_s + 2.0;
  while (sim.time_s() < end_s && !sim.coordinator().replay_finished()) {
    sim.run_host_cycle();
    if (sim.coordinator().status().safe_stop) {
      run.safe_stop = true;
      break;
    }
    if (sim.coordinator().status().mode != HostMode::replay) continue;
    const host::VectorX& qd = sim.coordinator().measured_velocity_rad_s();
    // Gravity and the velocity terms are the host's, in the references the board's observer
    // uses: what is left in its estimate is the friction (less the board's model of it).
    const double t = sim.coordinator().replay_time_s();
    const double tau = sim.coordinator().estimated_external_torque_nm()[j];
    run.samples.push_back(
        designed ? designed->sample(t, sim.coordinator().measured_position_rad()[j], qd[j], tau)
                 : identify::friction_sample(run.plan, nullptr, t, qd[j], tau));
  }
  run.simulated_s = sim.time_s();
  run.analysis = identify::analyse_friction(run.plan, run.samples, settings,
                                            config_in.robot.model.actuated(j).actuator,
                                            config.settings.host_cycle_s);
  return run;
}

JointRun run_joint(const SimConfig& config, int j) {
  std::optional<JointRun> last;
  std::string refused;
  for (double w : kIdentificationPdBandwidthsRadS) {
    bool refused_block = false;
    JointRun run = run_joint_at(config, j, w, /*designed_block=*/false, refused_block, refused);
    if (refused_block) break;  // stiffer blocks are refused too
    run.pd_tries = last ? last->pd_tries + 1 : 1;
    const bool slides = run.analysis.stick_slip_moves <= kMaxStickSlipMoves;
    last = std::move(run);
    if (slides) break;
  }
  if (!last) throw ScenarioError("no identification PD the boards accept: " + refused);
  return std::move(*last);
}

}  // namespace

ScenarioResult run_identify(const RunOptions& o) {
  const auto start = Clock::now();
  SimConfig config = load(o, "demo.yaml");
  const host::Model& model = config.robot.model;
  ScenarioResult r{"identify",
                   "Friction identification of the " + model.name +
                       " arm (issue 15), against the plant's LuGre friction",
                   {},
                   {},
                   {},
                   {},
                   {},
                   0,
                   0,
                   cpu_s()};
  const int n = model.actuated_joints();
  double simulated_s = 0.0;
  double worst_coulomb = 0.0, worst_viscous = 0.0, worst_breakaway = 0.0;
  double designed_worst_coulomb = 0.0, designed_worst_viscous = 0.0, designed_worst_breakaway = 0.0;
  int designed_not_identified = 0, designed_stiffened = 0;
  std::map<double, std::vector<double>> rows;  // velocity -> per joint: measured, fit, truth
  // The robot config with what was identified written in (identified_robot.yaml in the output
  // folder, the shipped file untouched), and an ltp-sim config that runs it (identified_sim.yaml).
  const std::filesystem::path robot_file = model.source;
  std::string identified_text = read_text(robot_file);
  std::vector<identify::ChangedLine> changes;
  const double nan = kNaN;
  for (int j = 0; j < n; ++j) {
    const std::optional<LuGreParameters>& truth =
        config.plant.joints[static_cast<std::size_t>(j)].friction;
    if (!truth) continue;
    const LuGreFriction plant_friction(
        *truth);  // the truth the fits are scored against, never read by them
    const JointRun run = run_joint(config, j);
    simulated_s += run.simulated_s;
    const std::string prefix =
        "joint " + std::to_string(j + 1) + " (" + model.actuated(j).name + ") ";
    // The same plan with the boards on their designed block (ltpd's way: no block swap), the
    // friction read as the board's model less its estimate of tau_ext.
    if (o.wants_variants("designed block")) {
      bool refused_block = false;
      std::string refused;
      JointRun d = run_joint_at(config, j, 0.0, /*designed_block=*/true, refused_block, refused);
      simulated_s += d.simulated_s;
      std::string dp = prefix + "designed block: ";
      // A joint that sticks and slips at the config's PD: again with the stiffest PD the
      // identification block uses, in the config's tuning (what a user starts ltpd with).
      if (!d.analysis.fit) {
        r.metrics.push_back({dp + "points at the config's PD",
                             static_cast<double>(d.analysis.points.size()), "",
                             std::to_string(d.analysis.stick_slip_moves) + " moves stuck"});
        // The stiffest the boards accept (kp = M w^2 has a ceiling in the firmware).
        for (int k = 3; k >= 1; --k) {
          d = run_joint_at(config, j, kIdentificationPdBandwidthsRadS[k], /*designed_block=*/true,
                           refused_block, refused);
          simulated_s += d.simulated_s;
          if (!refused_block) break;
        }
        dp = prefix + "designed block, PD " +
             std::to_string(static_cast<int>(d.pd_bandwidth_rad_s)) + " rad/s in the config: ";
        if (refused_block)
          d.analysis.not_identified = "the boards refuse the stiffer PD: " + refused;
        ++designed_stiffened;
      }
      const identify::FrictionAnalysis& da = d.analysis;
      r.metrics.push_back({dp + "moves that stuck and slipped (no point)",
                           static_cast<double>(da.stick_slip_moves), "",
                           d.safe_stop ? "safe stop" : ""});
      std::string slid;
      for (const identify::FrictionPoint& p : da.points)
        slid += (slid.empty() ? "" : " ") + std::to_string(p.velocity_rad_s);
      r.metrics.push_back(
          {dp + "points", static_cast<double>(da.points.size()), "", "at " + slid + " rad/s"});
      if (da.fit) {
        const double e_c = da.fit->coulomb_nm / truth->coulomb_nm - 1.0;
        const double e_v = truth->viscous_nms_rad > 0.0
                               ? da.fit->viscous_nms_rad / truth->viscous_nms_rad - 1.0
                               : kNaN;
        const double e_b = da.breakaway_nm / truth->stiction_nm - 1.0;
        designed_worst_coulomb = std::max(designed_worst_coulomb, std::abs(e_c));
        designed_worst_viscous = std::max(designed_worst_viscous, std::abs(e_v));
        designed_worst_breakaway = std::max(designed_worst_breakaway, std::abs(e_b));
        r.metrics.push_back({dp + "Coulomb error", 100.0 * e_c, "%", ""});
        r.metrics.push_back({dp + "viscous error", 100.0 * e_v, "%", ""});
        r.metrics.push_back({dp + "breakaway error", 100.0 * e_b, "%", ""});
      } else {
        r.notes.push_back(dp + "not identified: " + da.not_identified);
        ++designed_not_identified;
      }
    }
    const identify::FrictionAnalysis& a = run.analysis;
    r.metrics.push_back({prefix + "points", static_cast<double>(a.points.size()), "",
                         run.safe_stop ? "safe stop" : ""});
    r.metrics.push_back({prefix + "moves that stuck and slipped (no point)",
                         static_cast<double>(a.stick_slip_moves), "", ""});
    r.metrics.push_back({prefix + "PD bandwidth during identification", run.pd_bandwidth_rad_s,
                         "rad/s",
                         "run " + std::to_string(run.pd_tries) +
                             " of 30, 50, 70, 100: the first at which at most " +
                             std::to_string(kMaxStickSlipMoves) + " moves stuck"});
    auto add_rows = [&](const identify::JointFrictionFit* fitted) {
      for (const identify::FrictionPoint& p : a.points) {
        std::vector<double>& row = rows[p.velocity_rad_s];
        row.resize(static_cast<std::size_t>(3 * n), nan);
        row[static_cast<std::size_t>(3 * j)] = p.friction_nm;
        row[static_cast<std::size_t>(3 * j + 1)] =
            fitted ? identify::stribeck_torque_nm(*fitted, p.velocity_rad_s) : nan;
        row[static_cast<std::size_t>(3 * j + 2)] =
            plant_friction.steady_state_torque_nm(p.velocity_rad_s);
      }
    };
    if (!a.fit) {
      add_rows(nullptr);
      r.notes.push_back(prefix + "not identified: " + a.not_identified);
      worst_coulomb = worst_viscous = worst_breakaway = nan;
      continue;
    }
    const identify::JointFrictionFit& fit = *a.fit;
    const identify::UncertaintyLevels& u = a.levels;
    const double e_c = fit.coulomb_nm / truth->coulomb_nm - 1.0;
    const double e_v =
        truth->viscous_nms_rad > 0.0 ? fit.viscous_nms_rad / truth->viscous_nms_rad - 1.0 : nan;
    const double breakaway_nm = a.breakaway_nm;
    const double e_b = breakaway_nm / truth->stiction_nm - 1.0;
    worst_coulomb = std::max(worst_coulomb, std::abs(e_c));
    worst_viscous = std::max(worst_viscous, std::abs(e_v));
    worst_breakaway = std::max(worst_breakaway, std::abs(e_b));
    std::ostringstream truth_note;
    truth_note << "plant: Fc " << truth->coulomb_nm << ", Fs " << truth->stiction_nm << ", viscous "
               << truth->viscous_nms_rad << ", vs " << truth->stribeck_velocity_rad_s;
    r.metrics.push_back({prefix + "Coulomb (sliding)", fit.coulomb_nm, "Nm", truth_note.str()});
    r.metrics.push_back({prefix + "Coulomb error", 100.0 * e_c, "%", ""});
    r.metrics.push_back({prefix + "viscous", fit.viscous_nms_rad, "Nm s/rad", ""});
    r.metrics.push_back({prefix + "viscous error", 100.0 * e_v, "%", ""});
    r.metrics.push_back({prefix + "breakaway (from rest, slowest move)", breakaway_nm, "Nm",
                         "+" + std::to_string(a.breakaway.positive_nm) + " / -" +
                             std::to_string(a.breakaway.negative_nm)});
    r.metrics.push_back({prefix + "breakaway error", 100.0 * e_b, "%", ""});
    r.metrics.push_back({prefix + "breakaway / sliding", breakaway_nm / fit.coulomb_nm, "", ""});
    r.metrics.push_back({prefix + "breakaway of the Stribeck fit", fit.breakaway_nm, "Nm", ""});
    r.metrics.push_back({prefix + "Stribeck velocity", fit.stribeck_velocity_rad_s, "rad/s", ""});
    r.metrics.push_back({prefix + "two-sigmoid coulomb_min / coulomb_max", fit.coulomb_min_nm, "Nm",
                         "coulomb_max " + std::to_string(fit.coulomb_max_nm)});
    r.metrics.push_back({prefix + "Stribeck fit residual RMS (positive direction)",
                         fit.positive.stribeck.residual_rms_nm, "Nm", ""});
    r.metrics.push_back(
        {prefix + "Coulomb-viscous (seed 001) Coulomb, positive direction",
         fit.positive.coulomb_viscous.coulomb_nm, "Nm",
         "residual " + std::to_string(fit.positive.coulomb_viscous.residual_rms_nm) + " Nm"});
    r.metrics.push_back({prefix + "Q_p still (2 sigma^2 tau_c)", u.still.process_noise_nm2_s,
                         "Nm^2 s",
                         "sigma " + std::to_string(u.still.sigma_nm) + " Nm, tau_c " +
                             std::to_string(u.still.correlation_time_s) + " s"});
    r.metrics.push_back({prefix + "Q_p moving (2 sigma^2 tau_c)", u.moving.process_noise_nm2_s,
                         "Nm^2 s",
                         "sigma " + std::to_string(u.moving.sigma_nm) + " Nm, tau_c " +
                             std::to_string(u.moving.correlation_time_s) + " s"});
    add_rows(&fit);
    const identify::FrictionUpdate& update = a.update;
    try {
      identified_text =
          identify::update_friction(identified_text, model.actuated(j).name, update, &changes);
    } catch (const identify::ConfigUpdateError& e) {
      r.notes.push_back(prefix + "not written into the config: " + e.what());
    }
  }
  const std::filesystem::path identified_robot = o.out_dir / "identified_robot.yaml";
  write_text(identified_robot,
             absolute_path_line(identified_text, "urdf", robot_file.parent_path()));
  write_text(o.out_dir / "identified_robot.diff",
             identify::describe_changes(robot_file.string(), changes));
  {
    const std::filesystem::path sim_file = config.source;
    std::string sim_text = read_text(sim_file);
    sim_text = absolute_path_line(sim_text, "plant", sim_file.parent_path());
    sim_text = with_top_level_value(sim_text, "robot", [&](const std::string&) {
      return std::filesystem::absolute(identified_robot).string();
    });
    write_text(o.out_dir / "identified_sim.yaml", sim_text);
  }
  r.metrics.push_back(
      {"config lines changed", static_cast<double>(changes.size()), "",
       "identified_robot.yaml, identified_robot.diff, identified_sim.yaml in the output folder"});
  r.metrics.push_back({"worst Coulomb error", 100.0 * worst_coulomb, "%", "issue 15: within 5 %"});
  r.metrics.push_back({"worst viscous error", 100.0 * worst_viscous, "%", "issue 15: within 10 %"});
  r.metrics.push_back(
      {"worst breakaway error", 100.0 * worst_breakaway, "%", "issue 15: within 10 %"});
  if (o.wants_variants("designed block")) {
    r.metrics.push_back({"designed block: joints run again with a stiffer PD in the config",
                         static_cast<double>(designed_stiffened), "",
                         "those that stuck and slipped at the config's PD: 100 rad/s, or the "
                         "stiffest the boards accept"});
    r.metrics.push_back({"designed block: joints not identified",
                         static_cast<double>(designed_not_identified), "",
                         "the boards on the config's block, as through ltpd: too few points"});
    r.metrics.push_back({"designed block: worst Coulomb error", 100.0 * designed_worst_coulomb, "%",
                         "over the joints identified"});
    r.metrics.push_back(
        {"designed block: worst viscous error", 100.0 * designed_worst_viscous, "%", ""});
    r.metrics.push_back(
        {"designed block: worst breakaway error", 100.0 * designed_worst_breakaway, "%", ""});
  }
  std::vector<std::string> columns = {"velocity_rad_s"};
  for (int j = 0; j < n; ++j) {
    const std::string k = std::to_string(j + 1);
    columns.push_back("measured_nm_" + k);
    columns.push_back("fit_nm_" + k);
    columns.push_back("plant_nm_" + k);
  }
  Csv csv(columns);
  for (auto& [v, row] : rows) {
    std::vector<double> out = {v};
    row.resize(static_cast<std::size_t>(3 * n), nan);
    out.insert(out.end(), row.begin(), row.end());
    csv.row(std::move(out));
  }
  std::vector<std::string> panels;
  for (int j = 0; j < n; j += 2) {
    std::string p;
    for (int k = j; k < std::min(n, j + 2); ++k) {
      const std::string s = std::to_string(k + 1);
      p += (p.empty() ? "" : ",") + ("measured_nm_" + s + ",fit_nm_" + s + ",plant_nm_" + s);
    }
    panels.push_back(p);
  }
  finish(r, o, csv,
         "identify: friction against velocity, measured, fitted (Stribeck) and the plant (LuGre)",
         panels, start, simulated_s, "velocity_rad_s");
  return r;
}

}  // namespace ltp::sim::app
