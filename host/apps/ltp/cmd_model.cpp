// ltp model: check a robot model (docs/host.md).
//   ltp model summary --robot FILE                      joints, limits, masses, actuators
//   ltp model eval --robot FILE --q a,b,.. [--qd a,b,..]  M, C, C^T qd, G, J as one JSON object
//   ltp model gains --robot FILE                        the designed observer gains
//   ltp model margin --robot FILE --q a,b,.. [...]       the lead-through loop's damping per joint
// FILE is a project config (.yaml) or a bare URDF (default actuators, with a warning on stderr).
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "ltp/command.hpp"
#include "ltp/host/admittance_stability.hpp"
#include "ltp/host/dynamics.hpp"
#include "ltp/host/model_loader.hpp"
#include "ltp/host/observer_gains.hpp"

namespace {

using namespace ltp::host;

constexpr const char* kUsage =
    "usage: ltp model summary --robot FILE\n"
    "       ltp model eval --robot FILE --q a,b,... [--qd a,b,...]\n"
    "       ltp model gains --robot FILE\n"
    "       ltp model margin --robot FILE --q a,b,... [--dtilde D] [--alpha A] [--grip K,C]\n"
    "                        [--pd-bandwidth W] [--tick-hz H] [--host-cycle S]\n"
    "FILE: a project config (.yaml) or a bare URDF (.urdf: default motors, no friction model).\n"
    "eval prints one JSON object: M, C, CT_qd, G and J (the deepest link's geometric Jacobian,\n"
    "fixed children included, in the base frame at that link's origin, linear rows first), and\n"
    "for a floating base also Hg, cg, Jg. q and qd have one entry per coordinate (a floating\n"
    "base's x, y[, z], yaw[, pitch, roll] first); qd defaults to zeros.\n"
    "margin: per joint, the damping ratio and frequency of the least damped mode of active\n"
    "lead-through's loop (the operator's grip K N/m, C N s/m at the end effector, default\n"
    "300,10; Dtilde in Nm s/rad, default 1; alpha = Mtilde / M, default 1; the boards' PD from\n"
    "the config's board section or W; observer gains designed at H Hz, default the config's\n"
    "tick; one host cycle S of delay, default the config's). A linear, per-joint model:\n"
    "docs/results.md, \"The loop's stability margin\".\n";

int usage_error(const std::string& message) {
  std::fprintf(stderr, "ltp model: %s\n%s", message.c_str(), kUsage);
  return ltp::cli::kExitUsage;
}

// Parses "a,b,c" into finite doubles; false with a reason on error.
bool parse_list(std::string_view text, std::vector<double>& out, std::string& reason) {
  out.clear();
  std::string item;
  const std::string s(text);
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = s.find(',', start);
    item = s.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    if (item.empty()) {
      reason = "empty entry " + std::to_string(out.size() + 1);
      return false;
    }
    errno = 0;
    char* end = nullptr;
    const double v = std::strtod(item.c_str(), &end);
    if (end != item.c_str() + item.size() || errno == ERANGE || !std::isfinite(v)) {
      reason = "entry " + std::to_string(out.size() + 1) + " '" + item + "' is not a finite number";
      return false;
    }
    out.push_back(v);
    if (comma == std::string::npos) return true;
    start = comma + 1;
  }
}

struct Options {
  std::string robot;
  std::string q, qd;
  bool has_q = false, has_qd = false;
};

// Reads --robot and, where allowed, --q / --qd. Returns an empty string or the usage error.
std::string parse_options(ltp::cli::Args args, bool state_allowed, Options& o) {
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string_view a = args[i];
    auto value = [&](std::string& into) -> bool {
      if (i + 1 >= args.size()) return false;
      into = std::string(args[++i]);
      return true;
    };
    if (a == "--robot") {
      if (!value(o.robot)) return "--robot needs a file";
    } else if (state_allowed && a == "--q") {
      if (!value(o.q)) return "--q needs a list";
      o.has_q = true;
    } else if (state_allowed && a == "--qd") {
      if (!value(o.qd)) return "--qd needs a list";
      o.has_qd = true;
    } else {
      return "unknown argument '" + std::string(a) + "'";
    }
  }
  if (o.robot.empty()) return "--robot FILE is required";
  return {};
}

// Loads the robot, printing warnings to stderr; prints the error and returns false on failure.
bool load(const std::string& path, LoadedRobot& out) {
  try {
    out = load_robot(path);
  } catch (const ModelError& e) {
    std::fprintf(stderr, "ltp model: %s\n", e.what());
    return false;
  }
  for (const std::string& w : out.warnings)
    std::fprintf(stderr, "ltp model: warning: %s\n", w.c_str());
  return true;
}

const char* base_name(BaseKind b) {
  switch (b) {
    case BaseKind::fixed:
      return "fixed";
    case BaseKind::planar:
      return "planar (x, y, yaw)";
    case BaseKind::spatial:
      return "spatial (x, y, z, yaw, pitch, roll)";
  }
  return "?";
}

const char* friction_name(FrictionModel::Kind k) {
  switch (k) {
    case FrictionModel::Kind::none:
      return "none";
    case FrictionModel::Kind::coulomb_viscous:
      return "coulomb_viscous";
    case FrictionModel::Kind::two_sigmoid:
      return "two_sigmoid";
    case FrictionModel::Kind::gaz_sigmoid:
      return "gaz_sigmoid";
  }
  return "?";
}

const char* observer_name(ObserverKind k) {
  return k == ObserverKind::kKalman ? "kalman" : "reaction_force";
}

int run_summary(ltp::cli::Args args) {
  Options o;
  if (const std::string e = parse_options(args, false, o); !e.empty()) return usage_error(e);
  LoadedRobot loaded;
  if (!load(o.robot, loaded)) return ltp::cli::kExitFailure;
  const Model& m = loaded.model;
  std::printf("robot          %s (%s)\n", m.name.c_str(), m.source.c_str());
  std::printf("base           %s\n", base_name(m.base));
  std::printf("coordinates    %d (%d base, %d actuated joints)\n", m.coordinates(),
              m.base_coordinates, m.actuated_joints());
  std::printf("total mass     %.4f kg\n", m.total_mass_kg());
  if (m.payload) {
    // What identify gravity wrote (or the user): already in the total mass and the dynamics.
    std::printf("payload        %.4f kg at %s, centre of mass [%g, %g, %g] m (in the total)\n",
                m.payload->mass_kg,
                m.frames[static_cast<std::size_t>(m.payload->frame)].name.c_str(),
                m.payload->com_m.x(), m.payload->com_m.y(), m.payload->com_m.z());
  }
  std::printf("end effector   %s\n",
              m.frames[static_cast<std::size_t>(m.end_effector_frame)].name.c_str());
  std::printf("gravity        [%g, %g, %g] m/s^2\n", m.gravity_m_s2.x(), m.gravity_m_s2.y(),
              m.gravity_m_s2.z());
  std::printf("board tick     %g s (%g Hz), host cycle %g s\n", m.board_tick_s,
              1.0 / m.board_tick_s, m.host_cycle_s);
  std::printf("\n%-3s %-16s %-9s %9s %9s %8s %8s %9s %4s %8s %6s %10s %-16s %s\n", "#", "joint",
              "kind", "min_rad", "max_rad", "vmax_r/s", "tmax_Nm", "mass_kg", "can", "Kt_Nm/A",
              "gear", "arm_kgm2", "friction", "observer");
  for (int i = 0; i < m.coordinates(); ++i) {
    const Joint& j = m.joints[static_cast<std::size_t>(i)];
    const JointLimits& l = j.limits;
    if (j.is_base_coordinate) {
      std::printf("%-3d %-16s %-9s %9s %9s %8s %8s %9.4f %4s %8s %6s %10s %-16s %s\n", i,
                  j.name.c_str(), j.kind == JointKind::revolute ? "base rot" : "base lin", "-", "-",
                  "-", "-", j.body.mass_kg, "-", "-", "-", "-", "-", "-");
      continue;
    }
    std::printf("%-3d %-16s %-9s %9.4f %9.4f %8.3f %8.2f %9.4f %4d %8.5f %6.1f %10.3e %-16s %s\n",
                i, j.name.c_str(), j.kind == JointKind::revolute ? "revolute" : "prismatic",
                l.position_min_rad, l.position_max_rad, l.velocity_max_rad_s, l.torque_max_nm,
                j.body.mass_kg, j.actuator.can_node_id, j.actuator.torque_constant_nm_per_a,
                j.actuator.gear_ratio, j.actuator.armature_kgm2(),
                friction_name(j.actuator.friction.kind), observer_name(j.actuator.observer.kind));
  }
  return ltp::cli::kExitOk;
}

void print_number(double v) {
  std::printf("%.17g", v);
}

template <class Mat>
void print_matrix(const char* key, const Mat& m, bool last = false) {
  std::printf("\"%s\":[", key);
  for (int r = 0; r < m.rows(); ++r) {
    std::printf("%s[", r ? "," : "");
    for (int c = 0; c < m.cols(); ++c) {
      if (c) std::printf(",");
      print_number(m(r, c));
    }
    std::printf("]");
  }
  std::printf("]%s", last ? "" : ",");
}

template <class Vec>
void print_vector(const char* key, const Vec& v, bool last = false) {
  std::printf("\"%s\":[", key);
  for (int i = 0; i < v.size(); ++i) {
    if (i) std::printf(",");
    print_number(v[i]);
  }
  std::printf("]%s", last ? "" : ",");
}

int run_eval(ltp::cli::Args args) {
  Options o;
  if (const std::string e = parse_options(args, true, o); !e.empty()) return usage_error(e);
  if (!o.has_q) return usage_error("--q a,b,... is required");
  std::vector<double> q, qd;
  std::string reason;
  if (!parse_list(o.q, q, reason)) return usage_error("--q: " + reason);
  if (o.has_qd && !parse_list(o.qd, qd, reason)) return usage_error("--qd: " + reason);
  LoadedRobot loaded;
  if (!load(o.robot, loaded)) return ltp::cli::kExitFailure;
  const Model& m = loaded.model;
  const int n = m.coordinates();
  if (!o.has_qd) qd.assign(static_cast<std::size_t>(n), 0.0);
  if (static_cast<int>(q.size()) != n || static_cast<int>(qd.size()) != n) {
    return usage_error("--q and --qd need " + std::to_string(n) + " entries for " + m.source +
                       " (got " + std::to_string(q.size()) + " and " + std::to_string(qd.size()) +
                       ")");
  }
  VectorX qv(n), qdv(n);
  for (int i = 0; i < n; ++i) {
    qv[i] = q[static_cast<std::size_t>(i)];
    qdv[i] = qd[static_cast<std::size_t>(i)];
  }
  Data d(m);
  cycle_terms(m, d, qv, qdv);
  coriolis_times_velocity(m, d);
  coriolis_matrix(m, d);
  // JSON has no NaN or infinity: an input that makes a term non-finite (a velocity of 1e200
  // squares past the doubles' range) is refused, naming the term, rather than printed.
  const std::pair<const char*, bool> finite[] = {{"M", d.M.allFinite()},
                                                 {"C", d.C.allFinite()},
                                                 {"CT_qd", d.CT_qd.allFinite()},
                                                 {"G", d.G.allFinite()},
                                                 {"J", d.J.allFinite()}};
  for (const auto& [name, ok] : finite) {
    if (!ok) {
      std::fprintf(stderr,
                   "ltp model eval: %s is not finite at this --q/--qd (values too large for "
                   "doubles); nothing printed\n",
                   name);
      return ltp::cli::kExitFailure;
    }
  }
  if (m.base_coordinates > 0 && !(d.Hg.allFinite() && d.cg.allFinite() && d.Jg.allFinite())) {
    std::fprintf(stderr,
                 "ltp model eval: the floating-base terms are not finite at this --q/--qd; nothing "
                 "printed\n");
    return ltp::cli::kExitFailure;
  }
  std::printf("{");
  print_matrix("M", d.M);
  print_matrix("C", d.C);
  print_vector("CT_qd", d.CT_qd);
  print_vector("G", d.G);
  if (m.base_coordinates > 0) {
    print_matrix("J", d.J);
    print_matrix("Hg", d.Hg);
    print_vector("cg", d.cg);
    print_matrix("Jg", d.Jg, true);
  } else {
    print_matrix("J", d.J, true);
  }
  std::printf("}\n");
  return ltp::cli::kExitOk;
}

int run_gains(ltp::cli::Args args) {
  Options o;
  if (const std::string e = parse_options(args, false, o); !e.empty()) return usage_error(e);
  LoadedRobot loaded;
  if (!load(o.robot, loaded)) return ltp::cli::kExitFailure;
  std::vector<JointObserverDesign> designs;
  try {
    designs = design_observers(loaded.model);
  } catch (const GainDesignError& e) {
    std::fprintf(stderr, "ltp model: %s\n", e.what());
    return ltp::cli::kExitFailure;
  }
  const double tick = loaded.model.board_tick_s;
  std::printf("observer gains of %s at the board tick %g s (%g Hz)\n", loaded.model.source.c_str(),
              tick, 1.0 / tick);
  std::printf(
      "Kalman (seed 000): continuous ARE (k1 [1/s], k2 [1/s^2]) and discrete ARE at the tick (what "
      "the\n"
      "board runs, as Q12 fixed point); error-dynamics natural frequency wn [rad/s] and damping "
      "zeta.\n\n");
  std::printf("%-16s %-14s %-5s %9s %9s %9s | %10s %11s | %10s %11s %9s %6s | %11s %11s\n", "joint",
              "observer", "speed", "Qp", "Qtau", "R", "k1_cont", "k2_cont", "k1_disc", "k2_disc",
              "wn", "zeta", "k1_Q12_raw", "k2_Q12_raw");
  int status = ltp::cli::kExitOk;
  for (const JointObserverDesign& d : designs) {
    ltp::joint::JointParameters p;
    std::string error;
    try {
      p = to_joint_parameters(d);
    } catch (const GainDesignError& e) {
      error = e.what();
      status = ltp::cli::kExitFailure;
    }
    for (int level = 0; level < 2; ++level) {
      const KalmanGains& c = d.continuous[level];
      const KalmanGains& k = d.discrete[level];
      // Poles s = -zeta wn +- j wn sqrt(1 - zeta^2) (or two real ones): wn^2 = s1 s2, 2 zeta wn =
      // -(s1 + s2).
      const double wn = std::sqrt(std::abs((k.poles_per_s[0] * k.poles_per_s[1]).real()));
      const double zeta = -(k.poles_per_s[0] + k.poles_per_s[1]).real() / (2.0 * wn);
      const ltp::joint::Q12 k1 =
          level == 0 ? p.kalman_k1_low_speed_per_s : p.kalman_k1_high_speed_per_s;
      const ltp::joint::Q12 k2 =
          level == 0 ? p.kalman_k2_low_speed_per_s2 : p.kalman_k2_high_speed_per_s2;
      std::printf(
          "%-16s %-14s %-5s %9.3g %9.3g %9.3g | %10.4f %11.4f | %10.4f %11.4f %9.3f %6.3f | %11ld "
          "%11ld\n",
          level == 0 ? d.joint.c_str() : "", level == 0 ? observer_name(d.kind) : "",
          level == 0 ? "low" : "high", d.noise[level].process_noise, d.noise[level].torque_noise,
          d.noise[level].measurement_noise, c.k1_per_s, c.k2_per_s2, k.k1_per_s, k.k2_per_s2, wn,
          zeta, error.empty() ? static_cast<long>(k1.raw()) : 0L,
          error.empty() ? static_cast<long>(k2.raw()) : 0L);
    }
    std::printf("%-16s switch velocity %g rad/s, reaction force observer cut-off g = %g rad/s\n",
                "", d.switch_velocity_rad_s, d.rfob_cutoff_rad_s);
    if (d.natural_frequency_capped) {
      std::printf(
          "%-16s Qtau lowered from the config's %g (wn %.1f rad/s): the observer stays %gx below "
          "the boards'\n"
          "%-16s velocity estimate (%g rad/s at this tick; docs/host.md, \"Observer design\")\n",
          "",
          d.configured_natural_frequency_rad_s * d.configured_natural_frequency_rad_s *
              d.configured_natural_frequency_rad_s * d.configured_natural_frequency_rad_s *
              d.noise[0].measurement_noise,
          d.configured_natural_frequency_rad_s, ltp::host::kObserverBelowVelocityLoop, "",
          d.velocity_bandwidth_rad_s);
    }
    if (!error.empty()) std::fprintf(stderr, "ltp model: %s\n", error.c_str());
  }
  return status;
}

int run_margin(ltp::cli::Args args) {
  std::string robot, q_text, grip_text;
  double dtilde = 1.0, alpha = 1.0;
  std::optional<double> pd_bandwidth, tick_hz, host_cycle;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string_view a = args[i];
    if (i + 1 >= args.size())
      return usage_error("'" + std::string(a) + "' needs a value (or is unknown)");
    const std::string v(args[++i]);
    auto number = [&](double& into, double lo, double hi) {
      char* end = nullptr;
      errno = 0;
      into = std::strtod(v.c_str(), &end);
      return end == v.c_str() + v.size() && !v.empty() && errno != ERANGE && std::isfinite(into) &&
             into >= lo && into <= hi;
    };
    double x = 0.0;
    if (a == "--robot") {
      robot = v;
    } else if (a == "--q") {
      q_text = v;
    } else if (a == "--grip") {
      grip_text = v;
    } else if (a == "--dtilde") {
      if (!number(dtilde, 0.0, 1e4))
        return usage_error("--dtilde '" + v + "' must be a number in 0 .. 1e4 Nm s/rad");
    } else if (a == "--alpha") {
      if (!number(alpha, 0.5, 100.0))
        return usage_error("--alpha '" + v + "' must be in 0.5 .. 100 (seed 000: Mtilde >= M / 2)");
    } else if (a == "--pd-bandwidth") {
      if (!number(x, 0.1, 1e4))
        return usage_error("--pd-bandwidth '" + v + "' must be in 0.1 .. 1e4 rad/s");
      pd_bandwidth = x;
    } else if (a == "--tick-hz") {
      if (!number(x, 100.0, 1e5)) return usage_error("--tick-hz '" + v + "' must be in 100 .. 1e5");
      tick_hz = x;
    } else if (a == "--host-cycle") {
      if (!number(x, 1e-5, 1.0))
        return usage_error("--host-cycle '" + v + "' must be in 1e-5 .. 1 s");
      host_cycle = x;
    } else {
      return usage_error("unknown argument '" + std::string(a) + "'");
    }
  }
  if (robot.empty()) return usage_error("--robot FILE is required");
  if (q_text.empty()) return usage_error("--q is required (the posture the margin is computed at)");
  LoadedRobot loaded;
  if (!load(robot, loaded)) return ltp::cli::kExitFailure;
  const Model& m = loaded.model;
  std::vector<double> q_values, grip_values;
  std::string reason;
  if (!parse_list(q_text, q_values, reason)) return usage_error("--q: " + reason);
  if (static_cast<int>(q_values.size()) != m.coordinates()) {
    return usage_error("--q has " + std::to_string(q_values.size()) + " entries, the model " +
                       std::to_string(m.coordinates()) + " coordinates");
  }
  LoopSettings s;
  if (!grip_text.empty()) {
    if (!parse_list(grip_text, grip_values, reason) || grip_values.size() != 2 ||
        grip_values[0] < 0.0 || grip_values[1] < 0.0) {
      return usage_error("--grip takes K,C: the grip's stiffness N/m and damping N s/m, both >= 0");
    }
    s.grip.stiffness_n_m = grip_values[0];
    s.grip.damping_ns_m = grip_values[1];
  }
  VectorX q(m.coordinates());
  for (int i = 0; i < m.coordinates(); ++i) q[i] = q_values[static_cast<std::size_t>(i)];
  Data data(m);
  forward_kinematics(m, data, q);
  mass_matrix(m, data);
  const int n = m.actuated_joints();
  const double w = pd_bandwidth.value_or(m.board.pd_bandwidth_rad_s),
               zeta = m.board.pd_damping_ratio;
  for (int j = 0; j < n; ++j) {
    const double inertia = data.M(m.base_coordinates + j, m.base_coordinates + j);
    const bool explicit_gains = !pd_bandwidth && m.board.kp_nm_rad && m.board.kd_nms_rad;
    s.kp_nm_rad.push_back(explicit_gains ? *m.board.kp_nm_rad : inertia * w * w);
    s.kd_nms_rad.push_back(explicit_gains ? *m.board.kd_nms_rad : 2.0 * zeta * w * inertia);
  }
  s.damping_nms_per_rad.assign(static_cast<std::size_t>(n), dtilde);
  s.inertia_scale = alpha;
  s.tick_s = tick_hz ? 1.0 / *tick_hz : m.board_tick_s;
  s.host_cycle_s = host_cycle.value_or(m.host_cycle_s);
  const std::vector<JointLoop> loops = joint_loops(m, q, s);
  std::printf(
      "lead-through loop of %s at q = %s: grip %g N/m, %g N s/m; Dtilde %g Nm s/rad, Mtilde = %g "
      "M;\n"
      "PD %s; observer at %g Hz; delay %g s. Least damped mode per joint (linear, decoupled):\n\n",
      m.source.c_str(), q_text.c_str(), s.grip.stiffness_n_m, s.grip.damping_ns_m, dtilde, alpha,
      (!pd_bandwidth && m.board.kp_nm_rad)
          ? "the config's explicit gains"
          : ("kp = M w^2, kd = 2 zeta w M, w " + std::to_string(w) + " rad/s").c_str(),
      1.0 / s.tick_s, s.host_cycle_s);
  std::printf("%-16s %10s %10s %10s %10s %9s %8s  %s\n", "joint", "M_kgm2", "k_Nm/rad", "c_Nms/rad",
              "zeta", "w_rad/s", "f_Hz", "");
  int status = ltp::cli::kExitOk;
  for (int j = 0; j < n; ++j) {
    const JointLoop& l = loops[static_cast<std::size_t>(j)];
    const LoopMargin mg = loop_margin(l);
    std::printf("%-16s %10.4g %10.4g %10.4g %10.3f %9.2f %8.2f  %s\n", m.actuated(j).name.c_str(),
                l.inertia_kgm2, l.grip_stiffness_nm_rad, l.grip_damping_nms_rad, mg.damping_ratio,
                mg.frequency_rad_s, mg.frequency_rad_s / (2.0 * M_PI),
                mg.stable ? (mg.damping_ratio < 0.1 ? "lightly damped" : "") : "GROWS");
    if (!mg.stable) status = ltp::cli::kExitFailure;
  }
  return status;
}

int run_model(ltp::cli::Args args) {
  if (args.empty()) return usage_error("a subcommand is required");
  const std::string_view sub = args[0];
  const ltp::cli::Args rest = args.subspan(1);
  try {
    if (sub == "summary") return run_summary(rest);
    if (sub == "eval") return run_eval(rest);
    if (sub == "gains") return run_gains(rest);
    if (sub == "margin") return run_margin(rest);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "ltp model: %s\n", e.what());
    return ltp::cli::kExitFailure;
  }
  if (sub == "--help" || sub == "-h" || sub == "help") {
    std::printf("%s", kUsage);
    return ltp::cli::kExitOk;
  }
  return usage_error("unknown subcommand '" + std::string(sub) + "'");
}

}  // namespace

static const ltp::cli::Registration kModel{
    "model", "check a robot model: summary, eval (JSON), observer gains, loop margin", run_model};
