#include "ltp/sim/app/scenarios.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <limits>
#include <memory>
#include <sstream>

#include "ltp/host/dynamics.hpp"
#include "ltp/host/wrench.hpp"
#include "ltp/sim/app/sim_config.hpp"
#include "ltp/teach/recording_file.hpp"

namespace ltp::sim::app {
namespace {

using Clock = std::chrono::steady_clock;
using coordinator::HostMode;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// ---- output helpers ---------------------------------------------------------------------------

class Csv {
 public:
  explicit Csv(std::vector<std::string> columns) : columns_(std::move(columns)) {}
  void row(std::vector<double> values) { rows_.push_back(std::move(values)); }
  void write(const std::filesystem::path& path) const {
    std::ofstream out(path);
    if (!out) throw ScenarioError("cannot write " + path.string());
    for (std::size_t c = 0; c < columns_.size(); ++c) out << (c ? "," : "") << columns_[c];
    out << "\n" << std::setprecision(9);
    for (const auto& r : rows_) {
      for (std::size_t c = 0; c < r.size(); ++c) out << (c ? "," : "") << r[c];
      out << "\n";
    }
  }

 private:
  std::vector<std::string> columns_;
  std::vector<std::vector<double>> rows_;
};

class Progress {
 public:
  Progress(const std::string& name, double duration_s, bool enabled)
      : name_(name), duration_s_(duration_s), enabled_(enabled), start_(Clock::now()), last_(start_) {}
  void update(double t_s) {
    if (!enabled_) return;
    const auto now = Clock::now();
    if (now - last_ < std::chrono::milliseconds(250)) return;
    last_ = now;
    const double wall = std::chrono::duration<double>(now - start_).count();
    std::fprintf(stderr, "\r[%s] %6.2f / %.2f s simulated, %5.1fx real time ", name_.c_str(), t_s, duration_s_,
                 wall > 0 ? t_s / wall : 0.0);
    std::fflush(stderr);
    shown_ = true;
  }
  ~Progress() {
    if (shown_) std::fprintf(stderr, "\n");
  }

 private:
  std::string name_;
  double duration_s_;
  bool enabled_;
  bool shown_ = false;
  Clock::time_point start_, last_;
};

double rms(const std::vector<double>& v) {
  if (v.empty()) return 0.0;
  double s = 0.0;
  for (double x : v) s += x * x;
  return std::sqrt(s / static_cast<double>(v.size()));
}

void plot(const RunOptions& o, const std::filesystem::path& csv, const std::filesystem::path& png, const std::string& title,
          const std::vector<std::string>& panels, const std::string& x = "t_s") {
  if (!o.plot) return;
  const std::filesystem::path script = o.source_dir / "sim/plots/plot.py";
  // Debian's interpreter, which has python3-matplotlib (scripts/setup-deps.sh), before any other.
  const std::string python = std::filesystem::exists("/usr/bin/python3") ? "/usr/bin/python3" : "python3";
  std::string cmd = python + " '" + script.string() + "' '" + csv.string() + "' '" + png.string() + "' --x " + x +
                    " --title '" + title + "'";
  for (const auto& p : panels) cmd += " --panel '" + p + "'";
  cmd += " > /dev/null 2>&1";
  if (std::system(cmd.c_str()) != 0) {
    std::cerr << "ltp-sim: plotting " << png.string() << " failed (python3 with matplotlib missing?); the CSV is there\n";
  }
}

SimConfig load(const RunOptions& o, const char* default_config) {
  SimConfig c = load_sim_config(o.config.value_or(o.source_dir / "sim/config" / default_config));
  c.plant.seed = o.seed;
  return c;
}

double cpu_s() { return static_cast<double>(std::clock()) / CLOCKS_PER_SEC; }

void finish(ScenarioResult& r, const RunOptions& o, const Csv& csv, const std::string& plot_title,
            const std::vector<std::string>& panels, Clock::time_point start, double simulated_s,
            const std::string& x = "t_s") {
  r.wall_s = std::chrono::duration<double>(Clock::now() - start).count();
  const double cpu = cpu_s() - r.cpu_start_s;
  r.simulated_s = simulated_s;
  r.csv_path = o.out_dir / (r.name + ".csv");
  r.png_path = o.out_dir / (r.name + ".png");
  csv.write(r.csv_path);
  plot(o, r.csv_path, r.png_path, plot_title, panels, x);
  r.metrics.push_back({"simulated time", r.simulated_s, "s", ""});
  r.metrics.push_back({"real-time factor (wall clock)", r.real_time_factor(), "x",
                       "wall " + std::to_string(r.wall_s) + " s, logging and recording included"});
  r.metrics.push_back({"real-time factor (CPU time)", cpu > 0.0 ? r.simulated_s / cpu : 0.0, "x",
                       "CPU " + std::to_string(cpu) + " s; differs from wall when other jobs share the cores"});
  r.markdown_path = o.out_dir / (r.name + ".md");
  std::ofstream(r.markdown_path) << markdown_section(r);
}

std::string joint_col(const char* prefix, int j) { return std::string(prefix) + std::to_string(j + 1); }

Eigen::Vector3d grasp_position(const Simulation& sim) {
  const OperatorHandParameters& h = sim.arm().plant().hand()->parameters();
  return sim.arm().rigid_body_model().point_position_m(h.grasp.link, h.grasp.point_in_link_m, sim.arm().plant().position());
}

// ---- a guided YuMi session (demo, fig5, fig6, wall) ---------------------------------------------

struct GuidedRun {
  std::vector<double> force_n;        // |F_hand| per host cycle
  std::vector<double> follow_error_m; // |hand - grasp|
  std::vector<double> tau_error_moving_nm;  // estimate - truth on moving joints
  double onset_s = kNaN;               // first time the grasp point is 5 mm from where it started
  double peak_force_n = 0.0;
  double peak_wall_force_n = 0.0;
  double duration_s = 0.0;
  double bus_load = 0.0;
  uint32_t decode_errors = 0;
  bool safe_stop = false;
  double safe_stop_s = kNaN;
  std::string safe_stop_reason;
  int inertia_clamped = 0;
  std::vector<double> wall_force_n;
  std::vector<double> pd_rms_nm, feedforward_rms_nm, operator_rms_nm;  // per joint (fig5)
  int64_t recorded = 0;
};

struct GuidedOptions {
  HostMode mode = HostMode::active;
  double duration_s = 9.0;
  const char* name = "";
  std::optional<std::filesystem::path> record_to;
  Csv* csv = nullptr;
  int detail_joint = -1;  // fig5: log this joint's torque terms
};

GuidedRun guided(const SimConfig& config, const RunOptions& o, const GuidedOptions& g) {
  Simulation sim(config.robot, config.plant, config.initial_position, config.settings);
  const int n = sim.coordinator().joint_count();
  if (!sim.coordinator().request_mode(g.mode)) throw ScenarioError("the coordinator refused mode " + std::string(to_string(g.mode)));
  std::unique_ptr<teach::RecordingWriter> writer;
  if (g.record_to) {
    teach::DemonstrationInfo info;
    info.joint_count = n;
    info.rate_hz = 1.0 / config.settings.host_cycle_s;
    info.start_unix_ns = 0;  // simulated time: deterministic files
    info.robot_name = config.robot.model.name.substr(0, 27);
    teach::RecordingOptions ro;
    ro.overwrite = true;
    writer = std::make_unique<teach::RecordingWriter>(*g.record_to, info, ro);
  }
  host::WrenchEstimator wrench(config.robot.model);
  Progress progress(g.name, g.duration_s, o.progress);
  GuidedRun r;
  const Eigen::Vector3d start = grasp_position(sim);
  std::vector<std::vector<double>> pd(static_cast<std::size_t>(n)), ff(static_cast<std::size_t>(n)), op(static_cast<std::size_t>(n));
  while (sim.time_s() < g.duration_s) {
    sim.run_host_cycle();
    const double t = sim.time_s();
    const Plant& plant = sim.arm().plant();
    const Eigen::Vector3d hand = plant.hand()->hand_position_m(plant.time_s());
    const Eigen::Vector3d grasp = grasp_position(sim);
    const double f = plant.hand_force_n().norm();
    r.force_n.push_back(f);
    r.peak_force_n = std::max(r.peak_force_n, f);
    r.follow_error_m.push_back((hand - grasp).norm());
    if (std::isnan(r.onset_s) && (grasp - start).norm() > 0.005) r.onset_s = t;
    double wall_f = 0.0;
    for (std::size_t w = 0; w < plant.parameters().walls.size(); ++w) wall_f += plant.wall_force_n(w).norm();
    r.wall_force_n.push_back(wall_f);
    r.peak_wall_force_n = std::max(r.peak_wall_force_n, wall_f);
    const auto& tau_hat = sim.coordinator().estimated_external_torque_nm();
    const Eigen::VectorXd& tau_true = plant.hand_torque_nm();
    for (int j = 0; j < n; ++j) {
      if (std::abs(plant.velocity()[j]) > 0.05) r.tau_error_moving_nm.push_back(tau_hat[j] - tau_true[j]);
      const joint::TickTerms& terms = sim.arm().node(static_cast<std::size_t>(j)).module().terms();
      pd[static_cast<std::size_t>(j)].push_back(terms.pd_nm.to_double());
      ff[static_cast<std::size_t>(j)].push_back(terms.friction_feedforward_nm.to_double() + terms.dither_nm.to_double());
      op[static_cast<std::size_t>(j)].push_back(tau_true[j]);
    }
    if (writer && sim.coordinator().status().mode_confirmed) {
      teach::Sample s;
      s.time_s = t;
      for (int j = 0; j < n; ++j) {
        s.q_rad[static_cast<std::size_t>(j)] = sim.coordinator().measured_position_rad()[j];
        s.qd_rad_s[static_cast<std::size_t>(j)] = sim.coordinator().measured_velocity_rad_s()[j];
        s.tau_ext_nm[static_cast<std::size_t>(j)] = tau_hat[j];
      }
      const host::Vector6& w = wrench.estimate(sim.coordinator().data(), tau_hat);
      for (int k = 0; k < 6; ++k) s.wrench[static_cast<std::size_t>(k)] = w[k];
      writer->append(s);
    }
    if (g.csv) {
      std::vector<double> row = {t, f, grasp.x(), grasp.y(), grasp.z(), hand.x(), hand.y(), hand.z(), wall_f};
      for (int j = 0; j < n; ++j) row.push_back(tau_true[j]);
      for (int j = 0; j < n; ++j) row.push_back(tau_hat[j]);
      if (g.detail_joint >= 0) {
        const std::size_t d = static_cast<std::size_t>(g.detail_joint);
        const joint::TickTerms& terms = sim.arm().node(d).module().terms();
        row.push_back(sim.coordinator().velocity_ref_rad_s()[g.detail_joint]);
        row.push_back(plant.velocity()[g.detail_joint]);
        row.push_back(terms.pd_nm.to_double());
        row.push_back(terms.friction_feedforward_nm.to_double() + terms.dither_nm.to_double());
        row.push_back(terms.gravity_nm.to_double());
      }
      g.csv->row(std::move(row));
    }
    const coordinator::CoordinatorStatus& st = sim.coordinator().status();
    if (st.safe_stop && !r.safe_stop) {
      r.safe_stop = true;
      r.safe_stop_s = t;
      const int j = st.first_missing_joint >= 0 ? st.first_missing_joint : st.first_stopped_joint;
      r.safe_stop_reason = std::string(st.first_missing_joint >= 0 ? "missing" : "stopped") + " joint " + std::to_string(j + 1);
      if (j >= 0) {
        r.safe_stop_reason += ", fault flags 0x" +
            [](unsigned v) { std::ostringstream h; h << std::hex << v; return h.str(); }(sim.arm().node(static_cast<std::size_t>(j)).module().state().fault_flags);
      }
    }
    r.inertia_clamped = std::max(r.inertia_clamped, sim.coordinator().status().inertia_clamped_joints);
    progress.update(t);
  }
  r.duration_s = sim.time_s();
  if (sim.bus()) r.bus_load = sim.bus()->statistics().load();
  r.decode_errors = sim.coordinator().status().decode_errors.total();
  for (int j = 0; j < n; ++j) {
    r.pd_rms_nm.push_back(rms(pd[static_cast<std::size_t>(j)]));
    r.feedforward_rms_nm.push_back(rms(ff[static_cast<std::size_t>(j)]));
    r.operator_rms_nm.push_back(rms(op[static_cast<std::size_t>(j)]));
  }
  if (writer) {
    writer->close();
    r.recorded = writer->samples_written();
  }
  return r;
}

std::vector<std::string> guided_columns(int n, bool detail) {
  std::vector<std::string> c = {"t_s", "hand_force_n", "grasp_x_m", "grasp_y_m", "grasp_z_m",
                                "hand_x_m", "hand_y_m", "hand_z_m", "wall_force_n"};
  for (int j = 0; j < n; ++j) c.push_back(joint_col("tau_true_nm_", j));
  for (int j = 0; j < n; ++j) c.push_back(joint_col("tau_hat_nm_", j));
  if (detail) {
    for (const char* s : {"qd_ref_rad_s", "qd_rad_s", "pd_torque_nm", "friction_ff_dither_nm", "gravity_nm"}) c.push_back(s);
  }
  return c;
}

// ---- demo -------------------------------------------------------------------------------------

ScenarioResult run_demo(const RunOptions& o) {
  const auto start = Clock::now();
  SimConfig config = load(o, "demo.yaml");
  ScenarioResult r{"demo", "Teach session: the operator guides the YuMi arm along a square (active lead-through)", {}, {}, {}, {}, {}, 0, 0, cpu_s()};
  const int n = config.robot.model.actuated_joints();
  Csv csv(guided_columns(n, false));
  GuidedOptions g;
  g.mode = HostMode::active;
  g.duration_s = o.duration_s.value_or(9.0);
  g.name = "demo";
  g.record_to = o.out_dir / "demo.ltpdemo";
  g.csv = &csv;
  const GuidedRun run = guided(config, o, g);
  teach::ReadReport report;
  const teach::Demonstration demo = teach::read_demonstration(*g.record_to, &report);
  r.metrics.push_back({"joints (firmware nodes)", static_cast<double>(n), "", "4 kHz ticks, plant 10 kHz, host 1 kHz"});
  r.metrics.push_back({"samples recorded", static_cast<double>(run.recorded), "", g.record_to->filename().string()});
  r.metrics.push_back({"samples read back", static_cast<double>(report.records), "", report.dropped_reason});
  r.metrics.push_back({"hand-to-grasp distance RMS", 1e3 * rms(run.follow_error_m), "mm", "spring of the hand: 300 N/m"});
  r.metrics.push_back({"operator force RMS", rms(run.force_n), "N", ""});
  r.metrics.push_back({"operator force peak", run.peak_force_n, "N", ""});
  r.metrics.push_back({"tau_ext estimate error RMS (moving joints)", rms(run.tau_error_moving_nm), "Nm", "host view, wire resolution 1/64 Nm"});
  r.metrics.push_back({"bus load", 100.0 * run.bus_load, "%", "CAN FD 1/5 Mbit/s"});
  r.metrics.push_back({"decode errors", static_cast<double>(run.decode_errors), "", ""});
  r.metrics.push_back({"safe stop", run.safe_stop ? 1.0 : 0.0, "", run.safe_stop ? "at " + std::to_string(run.safe_stop_s) + " s: " + run.safe_stop_reason : "none"});
  r.metrics.push_back({"joints with inertia below the wire's LSB", static_cast<double>(run.inertia_clamped), "", "sent as 2^-10 kg m^2"});
  (void)demo;
  finish(r, o, csv, "demo: active lead-through, operator force and estimated vs true joint torques",
         {"hand_force_n", "grasp_x_m,hand_x_m,grasp_y_m,hand_y_m", "tau_true_nm_1,tau_hat_nm_1,tau_true_nm_2,tau_hat_nm_2",
          "tau_true_nm_6,tau_hat_nm_6,tau_true_nm_7,tau_hat_nm_7"},
         start, run.duration_s);
  return r;
}

// ---- fig6: active vs passive --------------------------------------------------------------------

ScenarioResult run_fig6(const RunOptions& o) {
  const auto start = Clock::now();
  ScenarioResult r{"fig6", "Seed 000 Fig. 6: active vs passive lead-through, same hand path", {}, {}, {}, {}, {}, 0, 0, cpu_s()};
  const double duration = o.duration_s.value_or(5.0);
  SimConfig config = load(o, "demo.yaml");
  const int n = config.robot.model.actuated_joints();
  Csv passive_csv(guided_columns(n, false)), active_csv(guided_columns(n, false));
  GuidedOptions g;
  g.duration_s = duration;
  g.mode = HostMode::passive;
  g.name = "fig6 passive";
  g.csv = &passive_csv;
  const GuidedRun passive = guided(config, o, g);
  g.mode = HostMode::active;
  g.name = "fig6 active";
  g.csv = &active_csv;
  const GuidedRun active = guided(config, o, g);
  const double hand_starts_s = 0.5;  // the configured path holds still for the first 0.5 s
  r.metrics.push_back({"operator force RMS, passive", rms(passive.force_n), "N", ""});
  r.metrics.push_back({"operator force RMS, active", rms(active.force_n), "N", ""});
  r.metrics.push_back({"active / passive force RMS", rms(active.force_n) / rms(passive.force_n), "", "paper: about 0.5"});
  r.metrics.push_back({"operator force peak, passive", passive.peak_force_n, "N", ""});
  r.metrics.push_back({"operator force peak, active", active.peak_force_n, "N", ""});
  r.metrics.push_back({"onset of motion after the hand starts, passive", 1e3 * (passive.onset_s - hand_starts_s), "ms", "grasp point 5 mm from its start"});
  r.metrics.push_back({"onset of motion after the hand starts, active", 1e3 * (active.onset_s - hand_starts_s), "ms", ""});
  r.metrics.push_back({"safe stops", (passive.safe_stop ? 1.0 : 0.0) + (active.safe_stop ? 1.0 : 0.0), "", ""});
  if (rms(active.force_n) / rms(passive.force_n) > 0.7) {
    r.notes.push_back(
        "Disagrees with the paper (active about half of passive). Likely cause, not verified by a separate run: in"
        " active mode the operator also drives the admittance's virtual damping Dtilde (2 Nm s/rad per joint,"
        " host::AdmittanceSettings::defaults_for) and the PD tracks the admittance reference, not the hand, so the"
        " friction the feedforward leaves (20 % of the model plus the unmodelled stiction) is replaced by the"
        " virtual damper rather than removed; seed 000 tuned Dtilde on the robot and gives no value. Not tuned.");
  }
  // One CSV with both runs' forces side by side for the plot.
  active_csv.write(o.out_dir / "fig6_active.csv");
  passive_csv.write(o.out_dir / "fig6_passive.csv");
  Csv both({"t_s", "force_passive_n", "force_active_n"});
  for (std::size_t k = 0; k < std::min(passive.force_n.size(), active.force_n.size()); ++k) {
    both.row({static_cast<double>(k) * config.settings.host_cycle_s, passive.force_n[k], active.force_n[k]});
  }
  finish(r, o, both, "fig6: operator force, passive vs active lead-through", {"force_passive_n,force_active_n"}, start,
         passive.duration_s + active.duration_s);
  return r;
}

// ---- fig5: the admittance's contribution ------------------------------------------------------

ScenarioResult run_fig5(const RunOptions& o) {
  const auto start = Clock::now();
  ScenarioResult r{"fig5", "Seed 000 Fig. 5: the admittance controller's contribution during a guided motion", {}, {}, {}, {}, {}, 0, 0, cpu_s()};
  SimConfig config = load(o, "demo.yaml");
  const int n = config.robot.model.actuated_joints();
  const int detail = 0;  // joint 1: the base rotation carries most of the square's x motion
  Csv csv(guided_columns(n, true));
  GuidedOptions g;
  g.mode = HostMode::active;
  g.duration_s = o.duration_s.value_or(5.0);
  g.name = "fig5";
  g.csv = &csv;
  g.detail_joint = detail;
  const GuidedRun run = guided(config, o, g);
  double pd_sum = 0.0, ff_sum = 0.0, op_sum = 0.0;
  for (int j = 0; j < n; ++j) {
    pd_sum += run.pd_rms_nm[static_cast<std::size_t>(j)];
    ff_sum += run.feedforward_rms_nm[static_cast<std::size_t>(j)];
    op_sum += run.operator_rms_nm[static_cast<std::size_t>(j)];
  }
  r.metrics.push_back({"PD (admittance) torque RMS, joint 1", run.pd_rms_nm[detail], "Nm", ""});
  r.metrics.push_back({"friction feedforward + dither RMS, joint 1", run.feedforward_rms_nm[detail], "Nm", ""});
  r.metrics.push_back({"operator torque RMS, joint 1", run.operator_rms_nm[detail], "Nm", ""});
  r.metrics.push_back({"admittance share of the assist, all joints", pd_sum / (pd_sum + ff_sum), "", "RMS PD / (RMS PD + RMS feedforward)"});
  r.metrics.push_back({"operator torque RMS summed over joints", op_sum, "Nm", ""});
  finish(r, o, csv, "fig5: joint 1 in active lead-through: admittance reference and torque terms",
         {"tau_true_nm_1,tau_hat_nm_1", "qd_ref_rad_s,qd_rad_s", "pd_torque_nm,friction_ff_dither_nm"}, start, run.duration_s);
  return r;
}

// ---- wall: stiff contact -----------------------------------------------------------------------

ScenarioResult run_wall(const RunOptions& o) {
  const auto start = Clock::now();
  ScenarioResult r{"wall", "Stiff contact: active lead-through pressing on a table, Mtilde = M vs 0.3 M", {}, {}, {}, {}, {}, 0, 0, cpu_s()};
  const double duration = o.duration_s.value_or(3.0);
  auto configure = [&](bool unsafe) {
    SimConfig c = load(o, "demo.yaml");
    // The hand presses the flange 3 cm down into a table 1 cm below it (stiff: 1e5 N/m).
    OperatorHandParameters& h = *c.plant.hand;
    h.waypoints = {{0.0, Eigen::Vector3d::Zero()}, {0.3, Eigen::Vector3d::Zero()}, {1.0, Eigen::Vector3d(0, 0, -0.03)}};
    Simulation probe(c.robot, c.plant, c.initial_position, c.settings);
    const double z0 = grasp_position(probe).z();
    WallParameters wall;
    wall.contact = h.grasp;
    wall.normal = Eigen::Vector3d::UnitZ();
    wall.offset_m = z0 - 0.01;
    wall.stiffness_n_m = 1e5;
    wall.damping_ns_m = 50.0;
    c.plant.walls = {wall};
    if (unsafe) {
      c.settings.coordinator.test_only_allow_unsafe_inertia = true;
      c.settings.coordinator.test_only_inertia_factor = 0.6;  // with alpha = 0.5: Mtilde = 0.3 M
      c.settings.coordinator.admittance.inertia_scale = 0.5;
    }
    return c;
  };
  Csv safe_csv(guided_columns(7, false)), unsafe_csv(guided_columns(7, false));
  GuidedOptions g;
  g.mode = HostMode::active;
  g.duration_s = duration;
  g.name = "wall alpha 1";
  g.csv = &safe_csv;
  const GuidedRun safe = guided(configure(false), o, g);
  g.name = "wall alpha 0.3";
  g.csv = &unsafe_csv;
  const GuidedRun unsafe = guided(configure(true), o, g);
  // Oscillation of the contact force in the last second (steady pressing).
  auto tail_std = [](const std::vector<double>& v) {
    const std::size_t k = v.size() > 1000 ? v.size() - 1000 : 0;
    double mean = 0.0;
    for (std::size_t i = k; i < v.size(); ++i) mean += v[i];
    mean /= static_cast<double>(v.size() - k);
    double s = 0.0;
    for (std::size_t i = k; i < v.size(); ++i) s += (v[i] - mean) * (v[i] - mean);
    return std::sqrt(s / static_cast<double>(v.size() - k));
  };
  r.metrics.push_back({"wall force peak, Mtilde = M", safe.peak_wall_force_n, "N", ""});
  r.metrics.push_back({"wall force std in the last 1 s, Mtilde = M", tail_std(safe.wall_force_n), "N", "bounded: no growing oscillation"});
  r.metrics.push_back({"wall force peak, Mtilde = 0.3 M (test-only override)", unsafe.peak_wall_force_n, "N", ""});
  r.metrics.push_back({"wall force std in the last 1 s, Mtilde = 0.3 M", tail_std(unsafe.wall_force_n), "N", ""});
  r.metrics.push_back({"safe stop, Mtilde = M", safe.safe_stop ? 1.0 : 0.0, "", ""});
  r.metrics.push_back({"safe stop, Mtilde = 0.3 M", unsafe.safe_stop ? 1.0 : 0.0, "", ""});
  if (tail_std(unsafe.wall_force_n) < 2.0 * tail_std(safe.wall_force_n) && !unsafe.safe_stop) {
    r.notes.push_back(
        "Mtilde = 0.3 M did not destabilise the contact here: this disagrees with the reason seed 000 gives for"
        " keeping Mtilde above M/2. Likely cause, not verified: the loop from the contact through each board's"
        " observer (bandwidth about 30 rad/s), the 1 kHz admittance and the boards' PD (30 rad/s) low-passes the"
        " contact force enough that the lighter virtual inertia stays stable against 1e5 N/m; the paper's robot"
        " closes a stiffer position loop. The test-only override (CoordinatorSettings::test_only_inertia_factor)"
        " is the only way to get there. Not tuned.");
  }
  Csv both({"t_s", "wall_force_alpha1_n", "wall_force_alpha03_n"});
  for (std::size_t k = 0; k < std::min(safe.wall_force_n.size(), unsafe.wall_force_n.size()); ++k) {
    both.row({static_cast<double>(k) * 1e-3, safe.wall_force_n[k], unsafe.wall_force_n[k]});
  }
  safe_csv.write(o.out_dir / "wall_alpha1.csv");
  unsafe_csv.write(o.out_dir / "wall_alpha03.csv");
  finish(r, o, both, "wall: contact force, Mtilde = M vs 0.3 M", {"wall_force_alpha1_n,wall_force_alpha03_n"}, start,
         safe.duration_s + unsafe.duration_s);
  return r;
}

// ---- the wrist bench (fig3, fig4) ----------------------------------------------------------------

struct BenchRun {
  std::vector<double> t, tau_true, tau_hat, qd;
  double onset_s = kNaN;       // |qd| above the motion threshold for 20 ms
  double onset_torque_nm = kNaN;
};

// force_n(t): the tangential push at 0.1 m; stop_at_onset ends the run 0.1 s after onset.
BenchRun bench(SimConfig config, const RunOptions& o, const std::vector<TimedVector>& force_profile, double duration_s,
               double dither_fraction, bool stop_at_onset, const char* name, Csv* csv) {
  config.plant.hand->waypoints = force_profile;
  config.settings.arm.board.dither_fraction = dither_fraction;
  Simulation sim(config.robot, config.plant, config.initial_position, config.settings);
  sim.coordinator().request_mode(HostMode::passive);
  Progress progress(name, duration_s, o.progress);
  BenchRun r;
  int moving_cycles = 0;
  while (sim.time_s() < duration_s) {
    sim.run_host_cycle();
    const double t = sim.time_s();
    const double tau_true = sim.arm().plant().hand_torque_nm()[0];
    const double tau_hat = sim.coordinator().estimated_external_torque_nm()[0];
    const double qd = sim.arm().plant().velocity()[0];
    r.t.push_back(t);
    r.tau_true.push_back(tau_true);
    r.tau_hat.push_back(tau_hat);
    r.qd.push_back(qd);
    moving_cycles = std::abs(qd) > 0.02 ? moving_cycles + 1 : 0;
    if (std::isnan(r.onset_s) && moving_cycles == 20) {
      r.onset_s = t - 0.019;
      r.onset_torque_nm = r.tau_true[r.tau_true.size() - 20];
    }
    if (csv) csv->row({t, tau_true, tau_hat, qd, sim.arm().node(0).module().terms().dither_nm.to_double()});
    progress.update(t);
    if (stop_at_onset && !std::isnan(r.onset_s) && t > r.onset_s + 0.1) break;
  }
  return r;
}

std::vector<TimedVector> push(std::vector<std::pair<double, double>> torque_nm_at) {
  std::vector<TimedVector> w;
  for (const auto& [t, tau] : torque_nm_at) w.push_back({t, Eigen::Vector3d(0.0, tau / 0.1, 0.0)});  // lever 0.1 m
  return w;
}

ScenarioResult run_fig4(const RunOptions& o) {
  const auto start = Clock::now();
  ScenarioResult r{"fig4", "Seed 000 Fig. 4: operator torque needed to start a wrist joint, without and with dither", {}, {}, {}, {}, {}, 0, 0, cpu_s()};
  const SimConfig config = load(o, "wrist_bench_sim.yaml");
  const double duration = o.duration_s.value_or(6.0);
  // A slow ramp, 0.1 Nm/s, from zero: the torque at which the joint starts is read at onset.
  const auto profile = push({{0.0, 0.0}, {0.2, 0.0}, {0.2 + duration, 0.1 * duration}});
  Csv plain_csv({"t_s", "tau_true_nm", "tau_hat_nm", "qd_rad_s", "dither_nm"});
  Csv dither_csv({"t_s", "tau_true_nm", "tau_hat_nm", "qd_rad_s", "dither_nm"});
  const BenchRun plain = bench(config, o, profile, duration, 0.0, true, "fig4 no dither", &plain_csv);
  const double fraction = config.settings.arm.board.dither_fraction;
  const BenchRun dithered = bench(config, o, profile, duration, fraction, true, "fig4 dither", &dither_csv);
  const double fs = config.plant.joints[0].friction->stiction_nm;
  r.metrics.push_back({"plant breakaway (LuGre Fs)", fs, "Nm", "sliding Fc " + std::to_string(config.plant.joints[0].friction->coulomb_nm) + " Nm"});
  r.metrics.push_back({"operator torque to start, no dither", plain.onset_torque_nm, "Nm", ""});
  r.metrics.push_back({"operator torque to start, dither", dithered.onset_torque_nm, "Nm", "dither " + std::to_string(fraction) + " of the modelled Coulomb, 15 Hz"});
  r.metrics.push_back({"with / without dither", dithered.onset_torque_nm / plain.onset_torque_nm, "", "paper: about 0.5"});
  {
    const double ratio = dithered.onset_torque_nm / plain.onset_torque_nm;
    const double coulomb_model_nm = config.robot.model.actuated(0).actuator.friction.coulomb_max_nm;
    std::ostringstream n;
    n << std::setprecision(3) << "Dither lowered the torque to start the wrist by " << plain.onset_torque_nm - dithered.onset_torque_nm
      << " Nm (ratio " << ratio << "), " << (plain.onset_torque_nm - dithered.onset_torque_nm) / (fraction * coulomb_model_nm)
      << " times the dither amplitude (" << fraction << " x " << coulomb_model_nm << " Nm modelled Coulomb).";
    if (ratio > 0.65) {
      n << " This is less than the paper's about half. Cause: the dither amplitude is a fraction of the modelled"
           " sliding friction (0.04 Nm) while the joint sticks up to its breakaway Fs = 1.4 Fc = 0.28 Nm; a square"
           " wave of that size can only bring the joint 0.04 Nm (plus the presliding it relaxes) closer to"
           " breakaway. The paper does not give its friction numbers; a joint whose breakaway exceeds the model by"
           " less, or a larger dither, would show more. Not tuned.";
    }
    r.notes.push_back(n.str());
  }
  plain_csv.write(o.out_dir / "fig4_no_dither.csv");
  dither_csv.write(o.out_dir / "fig4_dither.csv");
  Csv both({"t_s", "tau_no_dither_nm", "qd_no_dither_rad_s", "tau_dither_nm", "qd_dither_rad_s"});
  for (std::size_t k = 0; k < std::min(plain.t.size(), dithered.t.size()); ++k) {
    both.row({plain.t[k], plain.tau_true[k], plain.qd[k], dithered.tau_true[k], dithered.qd[k]});
  }
  finish(r, o, both, "fig4: push ramp on the wrist, without and with dither",
         {"tau_no_dither_nm,tau_dither_nm", "qd_no_dither_rad_s,qd_dither_rad_s"}, start,
         plain.t.empty() ? 0.0 : plain.t.back() + dithered.t.back());
  return r;
}

ScenarioResult run_fig3(const RunOptions& o) {
  const auto start = Clock::now();
  ScenarioResult r{"fig3", "Seed 000 Fig. 3: estimated vs true external torque on a wrist joint", {}, {}, {}, {}, {}, 0, 0, cpu_s()};
  const SimConfig config = load(o, "wrist_bench_sim.yaml");
  const double duration = o.duration_s.value_or(4.5);
  // The operator's hand (a 300 N/m spring-damper at 0.1 m from the axis) pushes sideways:
  // first 5 mm (1.5 N, 0.15 Nm, below the 0.28 Nm breakaway: the joint sticks), then it leads
  // the joint through 0.1 m at 0.1 m/s (about 1 rad/s), holds, and brings it back.
  SimConfig path_config = config;
  OperatorHandParameters& hand = *path_config.plant.hand;
  hand.mode = OperatorHandParameters::Mode::path;
  hand.stiffness_n_m = 300.0;
  hand.damping_ns_m = 5.0;
  hand.path_relative_to_start = true;
  auto at = [](double t, double y) { return TimedVector{t, Eigen::Vector3d(0.0, y, 0.0)}; };
  const std::vector<TimedVector> profile = {at(0.0, 0.0), at(0.3, 0.0), at(0.8, 0.005), at(1.3, 0.005),
                                            at(2.3, 0.105), at(2.8, 0.105), at(3.8, 0.005), at(4.0, 0.0)};
  Csv csv({"t_s", "tau_true_nm", "tau_hat_nm", "qd_rad_s", "dither_nm"});
  const BenchRun run = bench(path_config, o, profile, duration, config.settings.arm.board.dither_fraction, false, "fig3", &csv);
  std::vector<double> moving_err, stuck_hat, stuck_true;
  double detect_s = kNaN;
  double first_moving_s = kNaN;
  for (std::size_t k = 0; k < run.t.size(); ++k) {
    const bool moving = std::abs(run.qd[k]) > 0.02;
    if (moving) {
      moving_err.push_back(run.tau_hat[k] - run.tau_true[k]);
      if (std::isnan(first_moving_s)) first_moving_s = run.t[k];
    } else if (std::isnan(first_moving_s) && run.t[k] > 0.8 && run.t[k] < 1.3) {
      stuck_hat.push_back(run.tau_hat[k]);
      stuck_true.push_back(run.tau_true[k]);
    }
    if (!std::isnan(first_moving_s) && std::isnan(detect_s) &&
        std::abs(run.tau_hat[k] - run.tau_true[k]) < 0.2 * std::abs(run.tau_true[k])) {
      detect_s = run.t[k];
    }
  }
  r.metrics.push_back({"true torque while sticking", stuck_true.empty() ? kNaN : stuck_true.back(), "Nm", "below breakaway 0.28 Nm; hand spring stretched 5 mm"});
  r.metrics.push_back({"estimate while sticking (mean |tau_hat|)", stuck_hat.empty() ? kNaN : rms(stuck_hat), "Nm", "paper: undetected (near 0)"});
  r.metrics.push_back({"estimate RMS error while moving", rms(moving_err), "Nm", ""});
  r.metrics.push_back({"detection latency (motion onset to within 20 %)", 1e3 * (detect_s - first_moving_s), "ms", ""});
  finish(r, o, csv, "fig3: wrist joint, estimated vs true external torque", {"tau_true_nm,tau_hat_nm", "qd_rad_s"}, start,
         run.t.empty() ? 0.0 : run.t.back());
  return r;
}

}  // namespace

double ScenarioResult::metric(const std::string& metric_name) const {
  for (const Metric& m : metrics) {
    if (m.name == metric_name) return m.value;
  }
  throw ScenarioError("scenario " + name + " has no metric '" + metric_name + "'");
}

const std::vector<Scenario>& scenarios() {
  static const std::vector<Scenario> all = {
      {"demo", "7-joint YuMi teach session: the hand guides the arm along a square in active lead-through, recorded", 9.0, run_demo},
      {"fig3", "wrist joint: estimated vs true tau_ext (undetected while sticking, converging once moving)", 4.5, run_fig3},
      {"fig4", "wrist joint: operator torque to start it, without and with dither", 6.0, run_fig4},
      {"fig5", "the admittance controller's contribution during a guided motion", 5.0, run_fig5},
      {"fig6", "active vs passive lead-through on the same hand path: operator force, onset", 5.0, run_fig6},
      {"wall", "stiff contact in active lead-through: Mtilde = M stays stable, 0.3 M (test-only) does not", 3.0, run_wall},
  };
  return all;
}

const Scenario& find_scenario(const std::string& name) {
  for (const Scenario& s : scenarios()) {
    if (s.name == name) return s;
  }
  std::string known;
  for (const Scenario& s : scenarios()) known += (known.empty() ? "" : ", ") + s.name;
  throw ScenarioError("unknown scenario '" + name + "' (known: " + known + ")");
}

std::string markdown_section(const ScenarioResult& r) {
  std::ostringstream md;
  md << "<!-- ltp-sim:" << r.name << " begin -->\n";
  md << "### " << r.name << ": " << r.title << "\n\n";
  md << "Generated by `ltp-sim run " << r.name << "`.\n\n";
  md << "| figure | value | unit | note |\n| --- | ---: | --- | --- |\n";
  for (const Metric& m : r.metrics) {
    std::ostringstream v;
    v << std::setprecision(4) << m.value;
    md << "| " << m.name << " | " << v.str() << " | " << m.unit << " | " << m.note << " |\n";
  }
  md << "\n";
  for (const std::string& n : r.notes) md << n << "\n\n";
  if (!r.png_path.empty()) md << "![" << r.name << "](plots/" << r.png_path.filename().string() << ")\n";
  md << "<!-- ltp-sim:" << r.name << " end -->\n";
  return md.str();
}

void update_results_file(const std::filesystem::path& file, const ScenarioResult& result) {
  std::string text;
  if (std::ifstream in{file}) {
    std::stringstream s;
    s << in.rdbuf();
    text = s.str();
  }
  const std::string begin = "<!-- ltp-sim:" + result.name + " begin -->";
  const std::string end = "<!-- ltp-sim:" + result.name + " end -->\n";
  const std::string section = markdown_section(result);
  const std::size_t a = text.find(begin);
  const std::size_t b = a == std::string::npos ? std::string::npos : text.find(end, a);
  if (a != std::string::npos && b != std::string::npos) {
    text.replace(a, b + end.size() - a, section);
  } else {
    if (!text.empty() && text.back() != '\n') text += "\n";
    text += "\n" + section;
  }
  std::ofstream out(file);
  if (!out) throw ScenarioError("cannot write " + file.string());
  out << text;
}

}  // namespace ltp::sim::app
