#include "ltp/sim/app/sim_config.hpp"

#include <cmath>
#include <set>
#include <string>

#include <yaml-cpp/yaml.h>

#include "ltp/host/yaml_duplicates.hpp"
#include "ltp/sim/plant/plant_config.hpp"

namespace ltp::sim::app {
namespace {

class Reader {
 public:
  explicit Reader(std::string file) : file_(std::move(file)) {}
  [[noreturn]] void fail(const YAML::Node& node, const std::string& message) const {
    const YAML::Mark m = node.Mark();
    throw SimConfigError(file_ + ":" + std::to_string(m.line + 1) + ":" +
                         std::to_string(m.column + 1) + ": " + message);
  }
  [[noreturn]] void fail_file(const std::string& message) const {
    throw SimConfigError(file_ + ": " + message);
  }
  void check_keys(const YAML::Node& map, const std::string& where,
                  const std::set<std::string>& allowed) const {
    if (!map.IsMap()) fail(map, where + " must be a map");
    for (const auto& kv : map) {
      if (!kv.first.IsScalar())
        fail(kv.first, (where.empty() ? std::string("a key") : "a key in " + where) +
                           " must be a plain name, not a list or a map");
      const std::string key = kv.first.as<std::string>();
      if (!allowed.count(key)) {
        std::string list;
        for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
        fail(kv.first,
             (where.empty() ? "" : where + ".") + key + ": unknown key (known: " + list + ")");
      }
    }
  }
  double number(const YAML::Node& node, const std::string& key, double lo, double hi) const {
    double v = 0.0;
    try {
      v = node.as<double>();
    } catch (const YAML::Exception&) {
      fail(node, key + ": expected a number");
    }
    if (!std::isfinite(v) || v < lo || v > hi) {
      fail(node, key + " = " + node.as<std::string>() + ": must be in [" + std::to_string(lo) +
                     ", " + std::to_string(hi) + "]");
    }
    return v;
  }
  bool boolean(const YAML::Node& node, const std::string& key) const {
    try {
      return node.as<bool>();
    } catch (const YAML::Exception&) {
      fail(node, key + ": expected true or false");
    }
  }
  std::string text(const YAML::Node& node, const std::string& key) const {
    if (!node.IsScalar()) fail(node, key + ": expected a string");
    return node.as<std::string>();
  }

 private:
  std::string file_;
};

}  // namespace

SimConfig load_sim_config(const std::filesystem::path& path) {
  const Reader r(path.string());
  YAML::Node root;
  try {
    root = YAML::LoadFile(path.string());
  } catch (const YAML::BadFile&) {
    throw SimConfigError(path.string() + ": cannot open the file");
  } catch (const YAML::ParserException& e) {
    throw SimConfigError(path.string() + ":" + std::to_string(e.mark.line + 1) + ":" +
                         std::to_string(e.mark.column + 1) + ": " + e.msg);
  }
  if (const auto d = host::first_duplicate_key(root)) {
    throw SimConfigError(path.string() + ":" + std::to_string(d->mark.line + 1) + ": " +
                         d->message);
  }
  r.check_keys(root, "",
               {"robot", "plant", "initial_position_rad", "host_cycle_s", "board", "bus",
                "admittance", "fixed_base_robot"});
  for (const char* required : {"robot", "plant", "initial_position_rad"}) {
    if (!root[required]) r.fail_file(std::string(required) + ": missing");
  }
  const std::filesystem::path dir = path.parent_path();
  SimConfig c;
  c.source = path;
  const std::filesystem::path robot_path = dir / r.text(root["robot"], "robot");
  try {
    c.robot = host::load_robot(robot_path.string());
  } catch (const std::exception& e) {
    r.fail(root["robot"], std::string("robot: ") + e.what());
  }
  if (const YAML::Node f = root["fixed_base_robot"]) {
    const std::filesystem::path fixed_path = dir / r.text(f, "fixed_base_robot");
    try {
      c.fixed_base_robot = host::load_robot(fixed_path.string());
    } catch (const std::exception& e) {
      r.fail(f, std::string("fixed_base_robot: ") + e.what());
    }
    if (c.robot.model.base_coordinates == 0)
      r.fail(f, "fixed_base_robot: the robot's base is already fixed");
    if (c.fixed_base_robot->model.base_coordinates != 0)
      r.fail(f, "fixed_base_robot: its base must be fixed");
    if (c.fixed_base_robot->model.actuated_joints() != c.robot.model.actuated_joints()) {
      r.fail(f, "fixed_base_robot: has " +
                    std::to_string(c.fixed_base_robot->model.actuated_joints()) +
                    " actuated joints, the robot " +
                    std::to_string(c.robot.model.actuated_joints()));
    }
  }
  const std::filesystem::path plant_path = dir / r.text(root["plant"], "plant");
  try {
    c.plant = load_plant_config(plant_path);
  } catch (const std::exception& e) {
    r.fail(root["plant"], std::string("plant: ") + e.what());
  }
  const YAML::Node q = root["initial_position_rad"];
  if (!q.IsSequence() || static_cast<int>(q.size()) != c.robot.model.coordinates()) {
    r.fail(q, "initial_position_rad: expected a list of " +
                  std::to_string(c.robot.model.coordinates()) +
                  " numbers (the robot's coordinates)");
  }
  c.initial_position = Eigen::VectorXd(c.robot.model.coordinates());
  for (std::size_t k = 0; k < q.size(); ++k) {
    c.initial_position[static_cast<Eigen::Index>(k)] =
        r.number(q[k], "initial_position_rad[" + std::to_string(k) + "]", -100.0, 100.0);
  }
  if (root["host_cycle_s"])
    c.settings.host_cycle_s = r.number(root["host_cycle_s"], "host_cycle_s", 1e-4, 0.1);
  // The robot config's board tuning (its board section, its tick), which the simulation's own
  // board section may override key by key.
  c.settings.arm.board = c.robot.model.board;
  if (const YAML::Node b = root["board"]) {
    r.check_keys(
        b, "board",
        {"tick_rate_hz", "pd_bandwidth_rad_s", "pd_damping_ratio", "kp_nm_rad", "kd_nms_rad",
         "dither_fraction", "friction_feedforward_fraction", "velocity_bandwidth_rad_s"});
    BoardTuning& t = c.settings.arm.board;
    if (b["tick_rate_hz"])
      t.tick_rate_hz =
          static_cast<uint32_t>(r.number(b["tick_rate_hz"], "board.tick_rate_hz", 1000, 20000));
    if (b["pd_bandwidth_rad_s"])
      t.pd_bandwidth_rad_s =
          r.number(b["pd_bandwidth_rad_s"], "board.pd_bandwidth_rad_s", 0.0, 1000.0);
    if (b["pd_damping_ratio"])
      t.pd_damping_ratio = r.number(b["pd_damping_ratio"], "board.pd_damping_ratio", 0.0, 10.0);
    // Explicit gains (a paper's) replace the bandwidth rule; both or neither.
    if (static_cast<bool>(b["kp_nm_rad"]) != static_cast<bool>(b["kd_nms_rad"])) {
      r.fail(b, "board: kp_nm_rad and kd_nms_rad go together (explicit PD gains), one is missing");
    }
    if (b["kp_nm_rad"]) {
      t.kp_nm_rad = r.number(b["kp_nm_rad"], "board.kp_nm_rad", 0.0, 20000.0);
      t.kd_nms_rad = r.number(b["kd_nms_rad"], "board.kd_nms_rad", 0.0, 2000.0);
    }
    if (b["velocity_bandwidth_rad_s"]) {
      t.velocity_bandwidth_rad_s =
          r.number(b["velocity_bandwidth_rad_s"], "board.velocity_bandwidth_rad_s", 1.0, 20000.0);
    }
    if (b["dither_fraction"])
      t.dither_fraction = r.number(b["dither_fraction"], "board.dither_fraction", 0.0, 1.0);
    if (b["friction_feedforward_fraction"]) {
      t.friction_feedforward_fraction = r.number(b["friction_feedforward_fraction"],
                                                 "board.friction_feedforward_fraction", 0.0, 1.0);
    }
  }
  if (const YAML::Node b = root["bus"]) {
    r.check_keys(b, "bus", {"profile", "nominal_bit_s", "data_bit_s", "rx_latency_ns", "ideal"});
    if (b["profile"]) {
      const std::string p = r.text(b["profile"], "bus.profile");
      if (p == "fd")
        c.settings.profile = protocol::Profile::fd;
      else if (p == "classic")
        c.settings.profile = protocol::Profile::classic;
      else
        r.fail(b["profile"], "bus.profile must be 'fd' or 'classic', got '" + p + "'");
    }
    if (b["nominal_bit_s"])
      c.settings.bus.nominal_bit_s =
          static_cast<uint32_t>(r.number(b["nominal_bit_s"], "bus.nominal_bit_s", 1e4, 1e6));
    if (b["data_bit_s"])
      c.settings.bus.data_bit_s =
          static_cast<uint32_t>(r.number(b["data_bit_s"], "bus.data_bit_s", 1e4, 8e6));
    if (b["rx_latency_ns"])
      c.settings.bus.rx_latency_ns =
          static_cast<uint64_t>(r.number(b["rx_latency_ns"], "bus.rx_latency_ns", 0, 1e6));
    if (b["ideal"]) c.settings.ideal_bus = r.boolean(b["ideal"], "bus.ideal");
  }
  if (const YAML::Node a = root["admittance"]) {
    r.check_keys(a, "admittance",
                 {"inertia_scale", "damping_nms_per_rad", "grip_damping_max_factor"});
    if (a["inertia_scale"])
      c.admittance_inertia_scale =
          r.number(a["inertia_scale"], "admittance.inertia_scale", 0.5, 100.0);
    if (a["damping_nms_per_rad"]) {
      c.admittance_damping_nms_per_rad =
          r.number(a["damping_nms_per_rad"], "admittance.damping_nms_per_rad", 0.0, 1000.0);
    }
    if (a["grip_damping_max_factor"]) {
      c.grip_damping_max_factor =
          r.number(a["grip_damping_max_factor"], "admittance.grip_damping_max_factor", 1.0, 100.0);
    }
  }
  c.settings.coordinator.admittance = host::AdmittanceSettings::defaults_for(c.robot.model);
  c.settings.coordinator.admittance.inertia_scale = c.admittance_inertia_scale;
  c.settings.coordinator.admittance.damping_nms_per_rad.setConstant(
      c.admittance_damping_nms_per_rad);
  c.settings.coordinator.admittance.grip_damping.max_factor = c.grip_damping_max_factor;
  return c;
}

}  // namespace ltp::sim::app
