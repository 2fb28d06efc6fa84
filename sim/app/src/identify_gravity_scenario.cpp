// ltp-sim run identify-gravity: issue 15's payload identification on the firmware-in-the-loop
// arm. The plant carries a payload at the flange that the host's model does not know; the arm
// sweeps through a set of postures in replay (host/identify gravity_identification.hpp says
// why sweeps and how the fit works) with its boards' friction models off, and the payload is
// fitted to their estimates. A second run without a payload shows that the fit then says so.
#include <cmath>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "identification_session.hpp"
#include "ltp/host/dynamics.hpp"
#include "ltp/host/model_loader.hpp"
#include "ltp/identify/config_update.hpp"
#include "ltp/identify/gravity_identification.hpp"
#include "ltp/sim/loop/simulation.hpp"
#include "ltp/teach/replay.hpp"
#include "scenario_list.hpp"
#include "scenario_output.hpp"

namespace ltp::sim::app {
namespace {

using coordinator::HostMode;

// The payload the plant carries, in the end effector's frame: a 0.5 kg tool whose centre of
// mass is 5 cm out along the flange axis and 2 cm off it (issue 15's figure).
constexpr double kPayloadMassKg = 0.5;
const host::Vector3 kPayloadComM{0.02, -0.01, 0.05};
// The boards' PD during the sweeps (the friction identification's first bandwidth).
constexpr double kPdBandwidthRadS = 30.0;

struct GravityRun {
  identify::GravityPlan plan;
  identify::PayloadFit fit;
  double simulated_s = 0.0;
  bool safe_stop = false;
  Csv csv{{"t_s"}};
};

// designed_block: the boards keep the config's block (ltpd's way, no block swap): the legs'
// mean then cancels the friction model's error as it cancels the friction.
GravityRun run_gravity(SimConfig config_in, const host::LoadedRobot& plant_robot, int n,
                       bool designed_block = false) {
  // The identification block: the observers' estimate is then the friction and the gravity the
  // host's model lacks.
  SimConfig config;
  if (designed_block) {
    config = std::move(config_in);
    config.plant.hand.reset();
    config.plant.walls.clear();
  } else {
    config = identification_config(std::move(config_in), kPdBandwidthRadS);
  }
  Simulation sim(plant_robot, config.robot, config.plant, config.initial_position, config.settings);
  GravityRun run;
  std::vector<std::string> columns = {"t_s"};
  for (int j = 0; j < n; ++j) columns.push_back("tau_hat_nm_" + std::to_string(j + 1));
  run.csv = Csv(columns);
  if (!sim.coordinator().request_mode(HostMode::hold))
    throw ScenarioError("the coordinator refused hold");
  sim.run_until(0.5);
  const host::VectorX q0 = sim.coordinator().measured_position_rad();
  run.plan = identify::plan_gravity(config.robot.model, q0, identify::GravityPlanSettings{});
  std::vector<teach::Waypoint> waypoints;
  for (std::size_t k = 0; k < run.plan.waypoint_times_s.size(); ++k) {
    teach::Waypoint w;
    w.time_s = run.plan.waypoint_times_s[k];
    for (int i = 0; i < n; ++i)
      w.q_rad[static_cast<std::size_t>(i)] = run.plan.waypoint_positions_rad[k][i];
    waypoints.push_back(w);
  }
  const double replay_s = start_identification_replay(sim, waypoints, config.robot.model);
  if (std::abs(replay_s - run.plan.duration_s) > 1e-6)
    throw ScenarioError("the replay stretched the gravity plan (a move above the joints' limits)");
  std::vector<identify::GravitySample> samples;
  const double end_s = sim.time_s() + run.plan.duration_s + 2.0;
  while (sim.time_s() < end_s && !sim.coordinator().replay_finished()) {
    sim.run_host_cycle();
    if (sim.coordinator().status().safe_stop) {
      run.safe_stop = true;
      break;
    }
    if (sim.coordinator().status().mode != HostMode::replay) continue;
    identify::GravitySample s;
    s.time_s = sim.coordinator().replay_time_s();
    s.position_rad = sim.coordinator().measured_position_rad();
    s.external_nm = sim.coordinator().estimated_external_torque_nm();
    std::vector<double> row = {s.time_s};
    for (int j = 0; j < n; ++j) row.push_back(s.external_nm[j]);
    run.csv.row(std::move(row));
    samples.push_back(std::move(s));
  }
  run.simulated_s = sim.time_s();
  if (run.safe_stop) throw ScenarioError("the arm stopped (safe stop) during the gravity sweeps");
  run.fit = identify::fit_payload(config.robot.model, config.robot.model.end_effector_frame,
                                  run.plan, samples);
  return run;
}

}  // namespace

ScenarioResult run_identify_gravity(const RunOptions& o) {
  const auto start = Clock::now();
  SimConfig config = load(o, "demo.yaml");
  const host::Model& model = config.robot.model;
  ScenarioResult r{"identify-gravity",
                   "Payload identification of the " + model.name +
                       " arm (issue 15): a tool at the flange the host's model does not know",
                   {},
                   {},
                   {},
                   {},
                   {},
                   0,
                   0,
                   cpu_s()};
  const int n = model.actuated_joints();
  const int frame = model.end_effector_frame;
  if (frame < 0) throw ScenarioError("the robot has no end-effector frame for the payload");
  host::LoadedRobot with_tool = config.robot;
  with_tool.model = host::with_point_mass(with_tool.model, frame, kPayloadMassKg, kPayloadComM);
  GravityRun tool = run_gravity(config, with_tool, n);
  // The robot config with the identified tool written in (identified_robot.yaml in the output
  // folder, the shipped file untouched), and its diff.
  const std::string where = model.frames[static_cast<std::size_t>(frame)].name;
  std::vector<identify::ChangedLine> changes;
  std::string identified_text;
  if (tool.fit.payload_found) {
    const double com[3] = {tool.fit.com_m.x(), tool.fit.com_m.y(), tool.fit.com_m.z()};
    identified_text = absolute_path_line(
        identify::update_payload(read_text(model.source), tool.fit.mass_kg, com, where, &changes),
        "urdf", std::filesystem::path(model.source).parent_path());
    write_text(o.out_dir / "identified_robot.yaml", identified_text);
    write_text(o.out_dir / "identified_robot.diff",
               identify::describe_changes(model.source, changes));
  }
  // "verify": the same sweeps with the identified config as the host's model: what the tool
  // leaves unexplained once the host knows it.
  std::optional<GravityRun> verified;
  if (tool.fit.payload_found && o.wants_variants("verify")) {
    SimConfig identified = config;
    identified.robot = host::load_robot((o.out_dir / "identified_robot.yaml").string());
    verified = run_gravity(identified, with_tool, n);
  }
  // "bare": the same arm without the tool, where the fit should find nothing.
  std::optional<GravityRun> bare;
  if (o.wants_variants("bare")) bare = run_gravity(config, config.robot, n);
  // "designed block": the tool's run with the boards on the config's block (through ltpd).
  std::optional<GravityRun> designed;
  if (o.wants_variants("designed block"))
    designed = run_gravity(config, with_tool, n, /*designed_block=*/true);
  r.metrics.push_back(
      {"postures", static_cast<double>(tool.fit.postures_used), "",
       "swept up and down at each, " + std::to_string(tool.plan.duration_s) + " s of plan"});
  r.metrics.push_back({"payload mass, plant", kPayloadMassKg, "kg", "at frame " + where});
  r.metrics.push_back({"payload mass, identified", tool.fit.mass_kg, "kg",
                       "one sigma " + std::to_string(tool.fit.mass_std_kg) + " kg"});
  r.metrics.push_back({"payload mass error", 100.0 * (tool.fit.mass_kg / kPayloadMassKg - 1.0), "%",
                       "issue 15: within 10 %"});
  r.metrics.push_back({"payload centre of mass error",
                       100.0 * (tool.fit.com_m - kPayloadComM).norm(), "cm",
                       "issue 15: within 1 cm"});
  for (int a = 0; a < 3; ++a) {
    const char* axis[] = {"x", "y", "z"};
    r.metrics.push_back({std::string("payload centre of mass ") + axis[a] + ", identified",
                         100.0 * tool.fit.com_m[a], "cm",
                         "plant " + std::to_string(100.0 * kPayloadComM[a]) + " cm"});
  }
  r.metrics.push_back(
      {"payload found", tool.fit.payload_found ? 1.0 : 0.0, "", "mass at least 3 sigma and 10 g"});
  r.metrics.push_back({"residual RMS before the fit", tool.fit.residual_before_rms_nm, "Nm",
                       "tau_hat, the legs' mean, every posture and joint"});
  r.metrics.push_back({"residual RMS after the fit", tool.fit.residual_after_rms_nm, "Nm", ""});
  if (verified) {
    r.metrics.push_back({"with the identified config: mass left", verified->fit.mass_kg, "kg",
                         "identified_robot.yaml as the host's model, the same tool on the plant"});
    r.metrics.push_back({"with the identified config: residual RMS",
                         verified->fit.residual_before_rms_nm, "Nm", ""});
  }
  if (designed) {
    r.metrics.push_back({"designed block: payload mass error",
                         100.0 * (designed->fit.mass_kg / kPayloadMassKg - 1.0), "%",
                         "the boards on the config's block, as through ltpd"});
    r.metrics.push_back({"designed block: payload centre of mass error",
                         100.0 * (designed->fit.com_m - kPayloadComM).norm(), "cm", ""});
    r.metrics.push_back({"designed block: residual RMS after the fit",
                         designed->fit.residual_after_rms_nm, "Nm",
                         "before " + std::to_string(designed->fit.residual_before_rms_nm)});
  }
  if (bare) {
    r.metrics.push_back({"no payload: mass identified", bare->fit.mass_kg, "kg",
                         "one sigma " + std::to_string(bare->fit.mass_std_kg) + " kg"});
    r.metrics.push_back({"no payload: payload found", bare->fit.payload_found ? 1.0 : 0.0, "",
                         "the same arm without the tool"});
    r.metrics.push_back({"no payload: residual RMS", bare->fit.residual_before_rms_nm, "Nm", ""});
  }
  std::vector<std::string> panels;
  for (int j = 0; j < n; j += 2) {
    std::string p;
    for (int k = j; k < std::min(n, j + 2); ++k)
      p += (p.empty() ? "" : ",") + ("tau_hat_nm_" + std::to_string(k + 1));
    panels.push_back(p);
  }
  finish(r, o, tool.csv, "identify-gravity: the boards estimates during the sweeps, with the tool",
         panels, start,
         tool.simulated_s + (bare ? bare->simulated_s : 0.0) +
             (verified ? verified->simulated_s : 0.0) +
             (designed ? designed->simulated_s : 0.0));
  return r;
}

}  // namespace ltp::sim::app
