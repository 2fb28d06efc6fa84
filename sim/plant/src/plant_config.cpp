#include "ltp/sim/plant/plant_config.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <initializer_list>
#include <limits>
#include <span>
#include <sstream>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "ltp/host/yaml_duplicates.hpp"

namespace ltp::sim {

namespace {

class Reader {
 public:
  explicit Reader(std::string source) : source_(std::move(source)) {}

  [[noreturn]] void fail(const YAML::Node& at, const std::string& message) const {
    const YAML::Mark mark = at.Mark();
    throw ConfigError(location(mark) + message);
  }
  std::string location(const YAML::Mark& mark) const {
    if (mark.is_null()) return source_ + ": ";
    return source_ + ":" + std::to_string(mark.line + 1) + ":" + std::to_string(mark.column + 1) +
           ": ";
  }

  void require_map(const YAML::Node& node, const std::string& what) const {
    if (!node.IsMap()) fail(node, what + " must be a mapping of keys to values");
  }

  // Unknown keys are errors: a misspelt parameter must not fall back to a default silently.
  void check_keys(const YAML::Node& node, const std::string& what,
                  std::initializer_list<std::string_view> allowed) const {
    check_keys(node, what, std::span<const std::string_view>(allowed.begin(), allowed.size()));
  }
  void check_keys(const YAML::Node& node, const std::string& what,
                  std::span<const std::string_view> allowed) const {
    // (A key given twice is refused for the whole document first: host::first_duplicate_key.)
    for (const auto& entry : node) {
      if (!entry.first.IsScalar())
        fail(entry.first, "a key in " + what + " must be a plain name, not a list or a map");
      const std::string key = entry.first.as<std::string>();
      if (std::find(allowed.begin(), allowed.end(), key) == allowed.end()) {
        std::string list;
        for (std::string_view a : allowed) list += (list.empty() ? "" : ", ") + std::string(a);
        fail(entry.first, "unknown key '" + key + "' in " + what + " (allowed: " + list + ")");
      }
    }
  }

  double number(const YAML::Node& node, const std::string& what) const {
    double value = 0.0;
    if (!node.IsScalar() || !YAML::convert<double>::decode(node, value) || !std::isfinite(value)) {
      fail(node, what + " must be a finite number");
    }
    return value;
  }

  int64_t integer(const YAML::Node& node, const std::string& what, int64_t min, int64_t max) const {
    long long value = 0;
    if (!node.IsScalar() || !YAML::convert<long long>::decode(node, value)) {
      fail(node, what + " must be an integer");
    }
    if (value < min || value > max) {
      fail(node, what + " = " + std::to_string(value) + " is outside [" + std::to_string(min) +
                     ", " + std::to_string(max) + "]");
    }
    return value;
  }

  uint64_t unsigned_integer(const YAML::Node& node, const std::string& what) const {
    const std::string text = node.IsScalar() ? node.Scalar() : std::string();
    if (text.empty() || text.size() > 20 ||
        !std::all_of(text.begin(), text.end(), [](char c) { return c >= '0' && c <= '9'; })) {
      fail(node, what + " must be a non-negative integer");
    }
    try {
      return std::stoull(text);
    } catch (const std::out_of_range&) {
      fail(node, what + " does not fit 64 bits");
    }
  }

  bool boolean(const YAML::Node& node, const std::string& what) const {
    bool value = false;
    if (!node.IsScalar() || !YAML::convert<bool>::decode(node, value)) {
      fail(node, what + " must be true or false");
    }
    return value;
  }

  Eigen::Vector3d vector3(const YAML::Node& node, const std::string& what) const {
    if (!node.IsSequence() || node.size() != 3) fail(node, what + " must be a list of 3 numbers");
    return {number(node[0], what + "[0]"), number(node[1], what + "[1]"),
            number(node[2], what + "[2]")};
  }

  // A key of a joint's section, looked up in the joint first and then in joint_defaults.
  YAML::Node joint_key(const YAML::Node& joint_section, const YAML::Node& default_section,
                       const YAML::Node& joint, const std::string& section,
                       const std::string& key) const {
    if (joint_section && joint_section[key]) return joint_section[key];
    if (default_section && default_section[key]) return default_section[key];
    fail(joint_section ? joint_section : joint,
         section + "." + key + " is missing (set it in the joint or in joint_defaults." + section +
             ")");
  }

  YAML::Node required(const YAML::Node& map, const std::string& key,
                      const std::string& what) const {
    if (!map[key]) fail(map, what + ": key '" + key + "' is missing");
    return map[key];
  }

 private:
  std::string source_;
};

constexpr std::array<std::string_view, 6> kFrictionKeys = {"bristle_stiffness_nm_rad",
                                                           "bristle_damping_nms_rad",
                                                           "viscous_nms_rad",
                                                           "coulomb_nm",
                                                           "stiction_nm",
                                                           "stribeck_velocity_rad_s"};
constexpr std::array<std::string_view, 5> kMotorKeys = {
    "torque_constant_nm_a", "gear_ratio", "current_limit_a", "current_loop_time_constant_s",
    "rotor_inertia_kgm2"};
constexpr std::array<std::string_view, 3> kCurrentSensorKeys = {"lsb_a", "noise_stddev_a",
                                                                "full_scale_counts"};
constexpr std::array<std::string_view, 1> kEncoderKeys = {"counts_per_turn"};
constexpr std::array<std::string_view, 4> kSectionKeys = {"friction", "motor", "current_sensor",
                                                          "encoder"};

bool is_none(const YAML::Node& node) {
  return node && node.IsScalar() && node.Scalar() == "none";
}

void check_section(const Reader& r, const YAML::Node& section, const std::string& name,
                   std::span<const std::string_view> keys) {
  if (!section) return;
  r.require_map(section, name);
  r.check_keys(section, name, keys);
}

PlantJoint read_joint(const Reader& r, const YAML::Node& joint, const YAML::Node& defaults,
                           std::size_t index) {
  r.require_map(joint, "joints[" + std::to_string(index) + "]");
  r.check_keys(joint, "a joint", {"name", "friction", "motor", "current_sensor", "encoder"});
  PlantJoint jp;
  jp.name = joint["name"] ? joint["name"].as<std::string>() : "joint" + std::to_string(index);

  auto section = [&](const YAML::Node& map, const std::string& name) -> YAML::Node {
    return map ? map[name] : YAML::Node();
  };
  const YAML::Node friction = section(joint, "friction");
  const YAML::Node default_friction = section(defaults, "friction");
  const bool frictionless = is_none(friction) || (!friction && is_none(default_friction));
  if (!frictionless) {
    check_section(r, friction, "friction", kFrictionKeys);
    auto get = [&](const std::string& key) {
      return r.number(r.joint_key(friction, default_friction, joint, "friction", key),
                      "friction." + key);
    };
    jp.friction = LuGreParameters{get("bristle_stiffness_nm_rad"),
                                  get("bristle_damping_nms_rad"),
                                  get("viscous_nms_rad"),
                                  get("coulomb_nm"),
                                  get("stiction_nm"),
                                  get("stribeck_velocity_rad_s")};
  }

  const YAML::Node motor = section(joint, "motor");
  const YAML::Node default_motor = section(defaults, "motor");
  check_section(r, motor, "motor", kMotorKeys);
  auto motor_number = [&](const std::string& key) {
    return r.number(r.joint_key(motor, default_motor, joint, "motor", key), "motor." + key);
  };
  jp.motor =
      MotorParameters{motor_number("torque_constant_nm_a"), motor_number("gear_ratio"),
                      motor_number("current_limit_a"), motor_number("current_loop_time_constant_s"),
                      motor_number("rotor_inertia_kgm2")};

  const YAML::Node sensor = section(joint, "current_sensor");
  const YAML::Node default_sensor = section(defaults, "current_sensor");
  check_section(r, sensor, "current_sensor", kCurrentSensorKeys);
  jp.current_sensor.lsb_a =
      r.number(r.joint_key(sensor, default_sensor, joint, "current_sensor", "lsb_a"),
               "current_sensor.lsb_a");
  jp.current_sensor.noise_stddev_a =
      r.number(r.joint_key(sensor, default_sensor, joint, "current_sensor", "noise_stddev_a"),
               "current_sensor.noise_stddev_a");
  jp.current_sensor.full_scale_counts = static_cast<int32_t>(
      r.integer(r.joint_key(sensor, default_sensor, joint, "current_sensor", "full_scale_counts"),
                "current_sensor.full_scale_counts", 1, std::numeric_limits<int32_t>::max()));

  const YAML::Node encoder = section(joint, "encoder");
  const YAML::Node default_encoder = section(defaults, "encoder");
  check_section(r, encoder, "encoder", kEncoderKeys);
  jp.encoder.counts_per_turn =
      r.integer(r.joint_key(encoder, default_encoder, joint, "encoder", "counts_per_turn"),
                "encoder.counts_per_turn", 1, int64_t{1} << 40);

  try {
    if (jp.friction) validate(*jp.friction);
    validate(jp.motor);
    validate(jp.current_sensor);
    validate(jp.encoder);
  } catch (const std::invalid_argument& e) {
    r.fail(joint, "joint '" + jp.name + "': " + e.what());
  }
  return jp;
}

AttachmentPoint read_point(const Reader& r, const YAML::Node& node, const std::string& what) {
  AttachmentPoint point;
  point.link = static_cast<int>(r.integer(r.required(node, "link", what), what + ".link", 0, 1000));
  point.point_in_link_m =
      r.vector3(r.required(node, "point_in_link_m", what), what + ".point_in_link_m");
  return point;
}

OperatorHandParameters read_hand(const Reader& r, const YAML::Node& node) {
  r.require_map(node, "hand");
  r.check_keys(node, "hand",
               {"link", "point_in_link_m", "mode", "stiffness_n_m", "damping_ns_m",
                "relative_to_start", "waypoints"});
  OperatorHandParameters hand;
  hand.grasp = read_point(r, node, "hand");
  const std::string mode = r.required(node, "mode", "hand").as<std::string>();
  if (mode == "path") {
    hand.mode = OperatorHandParameters::Mode::path;
    hand.stiffness_n_m = r.number(r.required(node, "stiffness_n_m", "hand"), "hand.stiffness_n_m");
    hand.damping_ns_m = r.number(r.required(node, "damping_ns_m", "hand"), "hand.damping_ns_m");
    if (node["relative_to_start"]) {
      hand.path_relative_to_start = r.boolean(node["relative_to_start"], "hand.relative_to_start");
    }
  } else if (mode == "force_profile") {
    hand.mode = OperatorHandParameters::Mode::force_profile;
    for (const char* key : {"stiffness_n_m", "damping_ns_m", "relative_to_start"}) {
      if (node[key]) r.fail(node[key], std::string("hand.") + key + " applies to mode: path only");
    }
  } else {
    r.fail(node["mode"], "hand.mode must be 'path' or 'force_profile', got '" + mode + "'");
  }
  const YAML::Node waypoints = r.required(node, "waypoints", "hand");
  if (!waypoints.IsSequence() || waypoints.size() == 0) {
    r.fail(waypoints, "hand.waypoints must be a non-empty list");
  }
  const std::string value_key =
      hand.mode == OperatorHandParameters::Mode::path ? "position_m" : "force_n";
  for (std::size_t i = 0; i < waypoints.size(); ++i) {
    const YAML::Node w = waypoints[i];
    const std::string what = "hand.waypoints[" + std::to_string(i) + "]";
    r.require_map(w, what);
    r.check_keys(w, what, {"time_s", value_key});
    TimedVector tv;
    tv.time_s = r.number(r.required(w, "time_s", what), what + ".time_s");
    tv.value = r.vector3(r.required(w, value_key, what), what + "." + value_key);
    if (i > 0 && !(tv.time_s > hand.waypoints.back().time_s)) {
      r.fail(w["time_s"], what + ".time_s must be later than the previous waypoint's");
    }
    hand.waypoints.push_back(tv);
  }
  try {
    validate(hand);
  } catch (const std::invalid_argument& e) {
    r.fail(node, e.what());
  }
  return hand;
}

WallParameters read_wall(const Reader& r, const YAML::Node& node, std::size_t index) {
  const std::string what = "walls[" + std::to_string(index) + "]";
  r.require_map(node, what);
  r.check_keys(node, what,
               {"link", "point_in_link_m", "normal", "offset_m", "stiffness_n_m", "damping_ns_m"});
  WallParameters wall;
  wall.contact = read_point(r, node, what);
  const Eigen::Vector3d normal = r.vector3(r.required(node, "normal", what), what + ".normal");
  if (!(normal.norm() > 0.0)) r.fail(node["normal"], what + ".normal must not be zero");
  wall.normal = normal.normalized();  // a config may give any direction; the model wants unit
  wall.offset_m = r.number(r.required(node, "offset_m", what), what + ".offset_m");
  wall.stiffness_n_m = r.number(r.required(node, "stiffness_n_m", what), what + ".stiffness_n_m");
  wall.damping_ns_m = r.number(r.required(node, "damping_ns_m", what), what + ".damping_ns_m");
  try {
    validate(wall);
  } catch (const std::invalid_argument& e) {
    r.fail(node, e.what());
  }
  return wall;
}

PlantParameters read_plant(const Reader& r, const YAML::Node& root) {
  r.require_map(root, "the plant config");
  r.check_keys(root, "the plant config",
               {"step_s", "seed", "free_coordinates", "joint_defaults", "joints", "hand", "walls"});
  PlantParameters p;
  if (root["step_s"]) p.step_s = r.number(root["step_s"], "step_s");
  if (root["seed"]) p.seed = r.unsigned_integer(root["seed"], "seed");
  if (root["free_coordinates"]) {
    p.free_coordinates =
        static_cast<int>(r.integer(root["free_coordinates"], "free_coordinates", 0, 6));
  }
  const YAML::Node defaults = root["joint_defaults"];
  if (defaults) {
    r.require_map(defaults, "joint_defaults");
    r.check_keys(defaults, "joint_defaults", kSectionKeys);
    if (!is_none(defaults["friction"])) {
      check_section(r, defaults["friction"], "joint_defaults.friction", kFrictionKeys);
    }
    check_section(r, defaults["motor"], "joint_defaults.motor", kMotorKeys);
    check_section(r, defaults["current_sensor"], "joint_defaults.current_sensor",
                  kCurrentSensorKeys);
    check_section(r, defaults["encoder"], "joint_defaults.encoder", kEncoderKeys);
  }
  const YAML::Node joints = r.required(root, "joints", "the plant config");
  if (!joints.IsSequence() || joints.size() == 0) r.fail(joints, "joints must be a non-empty list");
  for (std::size_t i = 0; i < joints.size(); ++i) {
    p.joints.push_back(read_joint(r, joints[i], defaults, i));
  }
  if (root["hand"]) p.hand = read_hand(r, root["hand"]);
  if (root["walls"]) {
    const YAML::Node walls = root["walls"];
    if (!walls.IsSequence()) r.fail(walls, "walls must be a list");
    for (std::size_t i = 0; i < walls.size(); ++i) p.walls.push_back(read_wall(r, walls[i], i));
  }
  try {
    validate(p);
  } catch (const std::invalid_argument& e) {
    r.fail(root, e.what());
  }
  return p;
}

}  // namespace

PlantParameters parse_plant_config(std::string_view yaml_text, const std::string& source_name) {
  const Reader reader(source_name);
  YAML::Node root;
  try {
    root = YAML::Load(std::string(yaml_text));
  } catch (const YAML::ParserException& e) {
    throw ConfigError(reader.location(e.mark) + "YAML syntax error: " + e.msg);
  }
  if (const auto d = host::first_duplicate_key(root))
    throw ConfigError(reader.location(d->mark) + d->message);
  try {
    return read_plant(reader, root);
  } catch (const YAML::Exception& e) {
    // A value of an unexpected shape that the checks above did not anticipate.
    throw ConfigError(reader.location(e.mark) + e.msg);
  }
}

PlantParameters load_plant_config(const std::filesystem::path& path) {
  std::ifstream file(path, std::ios::binary);
  if (!file) {
    throw ConfigError(path.string() + ": cannot open the plant config file");
  }
  std::ostringstream text;
  text << file.rdbuf();
  if (file.bad()) throw ConfigError(path.string() + ": error while reading the file");
  return parse_plant_config(text.str(), path.string());
}

}  // namespace ltp::sim
