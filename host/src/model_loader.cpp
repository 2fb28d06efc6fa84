#include "ltp/host/model_loader.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <stdexcept>

#include <console_bridge/console.h>
#include <urdf_parser/urdf_parser.h>
#include <yaml-cpp/yaml.h>
#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

#include "ltp/host/yaml_duplicates.hpp"

namespace ltp::host {
namespace {

// ---- URDF ------------------------------------------------------------------------------------

Matrix3 to_rotation(const urdf::Rotation& r) {
  return Eigen::Quaterniond(r.w, r.x, r.y, r.z).normalized().toRotationMatrix();
}
Vector3 to_vector(const urdf::Vector3& v) {
  return {v.x, v.y, v.z};
}

struct Placement {
  Matrix3 rotation = Matrix3::Identity();
  Vector3 translation = Vector3::Zero();
  Placement then(const Placement& inner) const {
    return {rotation * inner.rotation, translation + rotation * inner.translation};
  }
};

// Adds a body given in a frame placed at `where` (in the holder's frame) to the holder's body.
void merge_body(Body& into, const Body& body, const Placement& where) {
  const double mass = into.mass_kg + body.mass_kg;
  if (mass <= 0.0) return;
  const Vector3 com_added = where.translation + where.rotation * body.com_m;
  const Vector3 com = (into.mass_kg * into.com_m + body.mass_kg * com_added) / mass;
  auto shifted = [&](double m, const Vector3& c, const Matrix3& i_c) {
    const Vector3 d = c - com;
    return Matrix3(i_c + m * (d.squaredNorm() * Matrix3::Identity() - d * d.transpose()));
  };
  const Matrix3 inertia =
      shifted(into.mass_kg, into.com_m, into.inertia_com_kgm2) +
      shifted(body.mass_kg, com_added,
              where.rotation * body.inertia_com_kgm2 * where.rotation.transpose());
  into.mass_kg = mass;
  into.com_m = com;
  into.inertia_com_kgm2 = inertia;
}

Body link_body(const urdf::Link& link, const std::string& source) {
  Body body;
  if (!link.inertial) return body;
  const urdf::Inertial& in = *link.inertial;
  const std::string where = source + ": link '" + link.name + "': ";
  if (!std::isfinite(in.mass) || in.mass < 0.0)
    throw ModelError(where + "mass must be finite and >= 0");
  Matrix3 i;
  i << in.ixx, in.ixy, in.ixz, in.ixy, in.iyy, in.iyz, in.ixz, in.iyz, in.izz;
  if (!i.allFinite()) throw ModelError(where + "inertia must be finite");
  // A physical inertia tensor: positive semi-definite and its principal moments obey the
  // triangle inequality (each at most the sum of the other two).
  const Eigen::Vector3d principal = Eigen::SelfAdjointEigenSolver<Matrix3>(i).eigenvalues();
  const double tolerance = 1e-9 * std::max(1.0, principal.cwiseAbs().maxCoeff());
  if (principal.minCoeff() < -tolerance)
    throw ModelError(where + "inertia is not positive semi-definite");
  for (int k = 0; k < 3; ++k) {
    if (principal[k] > principal[(k + 1) % 3] + principal[(k + 2) % 3] + tolerance) {
      throw ModelError(where + "inertia violates the triangle inequality of principal moments");
    }
  }
  const Matrix3 r = to_rotation(in.origin.rotation);
  body.mass_kg = in.mass;
  body.com_m = to_vector(in.origin.position);
  body.inertia_com_kgm2 = r * i * r.transpose();
  return body;
}

class UrdfBuilder {
 public:
  UrdfBuilder(Model& model, std::string source) : model_(model), source_(std::move(source)) {}

  void build(const urdf::ModelInterface& urdf_model) {
    const urdf::LinkConstSharedPtr root = urdf_model.getRoot();
    if (!root) throw ModelError(source_ + ": the URDF has no root link");
    model_.name = urdf_model.getName();
    const int holder = add_base_coordinates();
    if (holder >= 0) {
      model_.joints[static_cast<std::size_t>(holder)].body = link_body(*root, source_);
    }
    add_frame(root->name, holder, Placement{}, 0);
    visited_links_.insert(root->name);
    visit_children(*root, holder, Placement{}, 0);
    // Every link must hang from the root (a joint that is its own parent leaves its link out).
    for (const auto& [name, link] : urdf_model.links_) {
      if (visited_links_.count(name) == 0) {
        throw ModelError(source_ + ": link '" + name + "' is not connected to the root link '" +
                         root->name +
                         "' (a joint that is its own parent, or a link no joint leads to)");
      }
    }
    if (holder >= 0)
      check_base_body(model_.joints[static_cast<std::size_t>(holder)].body, root->name);
    if (model_.actuated_joints() == 0)
      throw ModelError(source_ + ": the URDF has no movable joint");
    if (model_.coordinates() > kMaxCoordinates) {
      throw ModelError(source_ + ": " + std::to_string(model_.coordinates()) +
                       " coordinates exceed the capacity of " + std::to_string(kMaxCoordinates));
    }
    int deepest = 0;
    for (std::size_t f = 0; f < model_.frames.size(); ++f) {
      if (model_.frames[f].depth > model_.frames[static_cast<std::size_t>(deepest)].depth)
        deepest = static_cast<int>(f);
    }
    model_.end_effector_frame = deepest;
  }

 private:
  int add_base_coordinates() {
    struct Virtual {
      const char* name;
      JointKind kind;
      Vector3 axis;
    };
    std::vector<Virtual> coordinates;
    if (model_.base == BaseKind::planar) {
      coordinates = {{"base_x", JointKind::prismatic, Vector3::UnitX()},
                     {"base_y", JointKind::prismatic, Vector3::UnitY()},
                     {"base_yaw", JointKind::revolute, Vector3::UnitZ()}};
    } else if (model_.base == BaseKind::spatial) {
      coordinates = {{"base_x", JointKind::prismatic, Vector3::UnitX()},
                     {"base_y", JointKind::prismatic, Vector3::UnitY()},
                     {"base_z", JointKind::prismatic, Vector3::UnitZ()},
                     {"base_yaw", JointKind::revolute, Vector3::UnitZ()},
                     {"base_pitch", JointKind::revolute, Vector3::UnitY()},
                     {"base_roll", JointKind::revolute, Vector3::UnitX()}};
    }
    for (const Virtual& v : coordinates) {
      Joint j;
      j.name = v.name;
      j.kind = v.kind;
      j.axis = v.axis;
      j.parent = model_.coordinates() - 1;
      j.is_base_coordinate = true;
      model_.joints.push_back(j);
    }
    model_.base_coordinates = static_cast<int>(coordinates.size());
    return model_.coordinates() - 1;
  }

  // A free-floating base body (the root link with every link fixed to it) needs a positive mass
  // and a rotational inertia that is positive about every axis the base can turn about: with a
  // massless base, a motion of the base against the first joint costs no kinetic energy, M(q)
  // and H_g = H_m - H_bm^T H_b^-1 H_bm are singular, and the forward dynamics is undefined.
  void check_base_body(const Body& body, const std::string& root_name) const {
    const std::string where = source_ + ": root link '" + root_name +
                              "' (the floating base, with the links fixed to it): ";
    if (!(body.mass_kg > 0.0)) {
      throw ModelError(where +
                       "mass is 0 kg; a free-floating base needs a positive mass and inertia (give "
                       "the root link an <inertial>)");
    }
    double smallest_moment = 0.0;
    if (model_.base == BaseKind::planar) {
      smallest_moment = body.inertia_com_kgm2(2, 2);  // yaw about the world z axis
    } else {
      smallest_moment =
          Eigen::SelfAdjointEigenSolver<Matrix3>(body.inertia_com_kgm2).eigenvalues().minCoeff();
    }
    if (!(smallest_moment > 1e-12 * std::max(1.0, body.inertia_com_kgm2.norm()))) {
      throw ModelError(
          where +
          "rotational inertia about its centre of mass is singular; a free-floating base needs "
          "a positive moment of inertia about every axis it can turn about");
    }
  }

  void add_frame(const std::string& name, int joint, const Placement& p, int depth) {
    model_.frames.push_back(Frame{name, joint, p.rotation, p.translation, depth});
  }

  // holder: the joint whose body the link belongs to (-1: the world); in_holder: the link's
  // frame in the holder's frame.
  void visit_children(const urdf::Link& link, int holder, const Placement& in_holder, int depth) {
    for (const urdf::JointSharedPtr& uj : link.child_joints) {
      const urdf::LinkConstSharedPtr child = find_child(uj->child_link_name, link);
      // A tree reaches each link once. urdfdom accepts a link with two parent joints, or a joint
      // whose child is its parent, and then a recursive walk never ends (a stack overflow).
      if (!visited_links_.insert(child->name).second) {
        throw ModelError(
            source_ + ": joint '" + uj->name + "' leads to link '" + child->name +
            "' a second time: the URDF is not a tree (a link with two parent joints, or a cycle)");
      }
      const Placement origin{to_rotation(uj->parent_to_joint_origin_transform.rotation),
                             to_vector(uj->parent_to_joint_origin_transform.position)};
      const Placement joint_in_holder = in_holder.then(origin);
      const std::string where = source_ + ": joint '" + uj->name + "': ";
      // urdfdom takes name="" (fuzz_urdf_loader, 20 Dec): a joint nobody can name in a config,
      // a message or a recording. Links too: a frame is found by its link's name.
      if (uj->name.empty()) {
        throw ModelError(source_ + ": a joint from link '" + link.name + "' to '" + child->name +
                         "' has an empty name");
      }
      if (child->name.empty()) throw ModelError(where + "its child link has an empty name");
      switch (uj->type) {
        case urdf::Joint::FIXED: {
          if (holder >= 0) {
            merge_body(model_.joints[static_cast<std::size_t>(holder)].body,
                       link_body(*child, source_), joint_in_holder);
          }
          add_frame(child->name, holder, joint_in_holder, depth + 1);
          visit_children(*child, holder, joint_in_holder, depth + 1);
          break;
        }
        case urdf::Joint::REVOLUTE:
        case urdf::Joint::CONTINUOUS:
        case urdf::Joint::PRISMATIC: {
          Joint j;
          j.name = uj->name;
          j.kind = uj->type == urdf::Joint::PRISMATIC ? JointKind::prismatic : JointKind::revolute;
          j.parent = holder;
          j.placement_rotation = joint_in_holder.rotation;
          j.placement_translation_m = joint_in_holder.translation;
          const Vector3 axis = to_vector(uj->axis);
          if (!axis.allFinite() || axis.norm() < 1e-9) throw ModelError(where + "axis is zero");
          j.axis = axis.normalized();
          j.body = link_body(*child, source_);
          if (uj->limits) {
            if (uj->type != urdf::Joint::CONTINUOUS) {
              if (!(std::isfinite(uj->limits->lower) && std::isfinite(uj->limits->upper))) {
                throw ModelError(where + "limit lower and upper must be finite numbers");
              }
              if (!(uj->limits->lower <= uj->limits->upper))
                throw ModelError(where + "limit lower > upper");
              // urdfdom reads a missing range as 0..0 (then: no position limits); any other
              // lower == upper is a joint that cannot move, which a movable joint must not be.
              if (uj->limits->lower == uj->limits->upper && uj->limits->lower != 0.0) {
                throw ModelError(where + "limit lower == upper (" +
                                 std::to_string(uj->limits->lower) +
                                 "): a joint that cannot move; make it fixed, or give its range");
              }
              if (uj->limits->lower != uj->limits->upper) {
                j.limits.position_min_rad = uj->limits->lower;
                j.limits.position_max_rad = uj->limits->upper;
              }
            }
            if (uj->limits->velocity > 0.0) j.limits.velocity_max_rad_s = uj->limits->velocity;
            if (uj->limits->effort > 0.0) j.limits.torque_max_nm = uj->limits->effort;
          }
          model_.joints.push_back(j);
          const int index = model_.coordinates() - 1;
          add_frame(child->name, index, Placement{}, depth + 1);
          visit_children(*child, index, Placement{}, depth + 1);
          break;
        }
        case urdf::Joint::FLOATING:
        case urdf::Joint::PLANAR:
          throw ModelError(
              where +
              "floating and planar URDF joints are not supported; declare the base in the "
              "project config (base: planar | spatial)");
        default:
          throw ModelError(where + "unknown joint type");
      }
    }
  }

  urdf::LinkConstSharedPtr find_child(const std::string& name, const urdf::Link& parent) const {
    for (const urdf::LinkSharedPtr& l : parent.child_links) {
      if (l->name == name) return l;
    }
    throw ModelError(source_ + ": link '" + name + "' not found below '" + parent.name + "'");
  }

  Model& model_;
  std::string source_;
  std::set<std::string> visited_links_;
};

// urdfdom reports through console_bridge (to stderr, naming its own source file and line) and
// goes on after some errors: `<mass value="abc"/>` loaded the link with mass 0, exit 0. While
// it parses, its messages are collected instead; any error refuses the file, in the user's
// terms (the file, urdfdom's words), with nothing on stderr.
class UrdfdomMessages final : public console_bridge::OutputHandler {
 public:
  UrdfdomMessages() { console_bridge::useOutputHandler(this); }
  ~UrdfdomMessages() override { console_bridge::restorePreviousOutputHandler(); }
  UrdfdomMessages(const UrdfdomMessages&) = delete;
  UrdfdomMessages& operator=(const UrdfdomMessages&) = delete;
  void log(const std::string& text, console_bridge::LogLevel level, const char*, int) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_ERROR)
      errors += (errors.empty() ? "" : "; ") + text;
  }
  std::string errors;
};

Model model_from_urdf_text(const std::string& text, const std::string& source, BaseKind base) {
  // urdfdom 3.0 passes its XML parser's error text to console_bridge as the printf format
  // (`CONSOLE_BRIDGE_logError(xml_doc.ErrorStr())`), so a broken URDF with a '%' in it makes
  // printf read arguments that are not there: a crash (fuzz_urdf_loader, 20 Dec) or worse. No
  // URDF this project loads needs a '%'; one is refused before urdfdom sees it.
  if (const std::size_t at = text.find('%'); at != std::string::npos) {
    const long line =
        1 + std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(at), '\n');
    throw ModelError(
        source + ":" + std::to_string(line) +
        ": a '%' in the URDF is refused: urdfdom 3.0 would pass it to printf as a format "
        "(write names and paths without it)");
  }
  urdf::ModelInterfaceSharedPtr parsed;
  std::string urdfdom_errors;
  {
    UrdfdomMessages messages;
    parsed = urdf::parseURDF(text);
    urdfdom_errors = messages.errors;
  }
  if (!parsed)
    throw ModelError(source + ": not a valid URDF: " +
                     (urdfdom_errors.empty() ? "urdfdom refused it" : urdfdom_errors));
  if (!urdfdom_errors.empty()) {
    // Refused whole (cut the child lists first, as below: a refused model must not leak).
    for (const auto& entry : parsed->links_) {
      entry.second->child_links.clear();
      entry.second->child_joints.clear();
    }
    throw ModelError(source + ": " + urdfdom_errors);
  }
  // urdfdom's links own their children by shared_ptr, so a URDF with a cycle (refused below)
  // leaves a reference cycle that outlives the model: cut the child lists when done, whichever
  // way the build ends.
  struct CutChildLists {
    const urdf::ModelInterface& m;
    ~CutChildLists() {
      for (const auto& entry : m.links_) {
        entry.second->child_links.clear();
        entry.second->child_joints.clear();
      }
    }
  } cut{*parsed};
  Model model;
  model.source = source;
  model.base = base;
  UrdfBuilder(model, source).build(*parsed);
  return model;
}

std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ModelError(path + ": cannot open");
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

// ---- YAML config -----------------------------------------------------------------------------

class ConfigReader {
 public:
  explicit ConfigReader(std::string source) : source_(std::move(source)) {}

  [[noreturn]] void fail(const YAML::Node& node, const std::string& what) const {
    const YAML::Mark mark = node.Mark();
    std::string where = source_;
    if (!mark.is_null()) where += ":" + std::to_string(mark.line + 1);
    throw ModelError(where + ": " + what);
  }

  void expect_map(const YAML::Node& node, const std::string& what,
                  std::initializer_list<const char*> allowed) const {
    if (!node.IsMap()) fail(node, what + " must be a map");
    for (const auto& kv : node) {
      if (!kv.first.IsScalar())
        fail(kv.first, "a key in " + what + " must be a plain name, not a list or a map");
      const std::string key = kv.first.as<std::string>();
      bool known = false;
      std::string list;
      for (const char* a : allowed) {
        known = known || key == a;
        list += std::string(list.empty() ? "" : ", ") + a;
      }
      if (!known)
        fail(kv.first, "unknown key '" + key + "' in " + what + " (allowed: " + list + ")");
    }
  }

  double number(const YAML::Node& map, const char* key, double fallback, double min, double max,
                const std::string& what) const {
    const YAML::Node n = map[key];
    if (!n) return fallback;
    double v = 0.0;
    try {
      v = n.as<double>();
    } catch (const YAML::Exception&) {
      fail(n, what + "." + key + " must be a number");
    }
    if (!std::isfinite(v) || v < min || v > max) {
      std::ostringstream msg;
      msg << what << "." << key << " = " << v << " is outside [" << min << ", " << max << "]";
      fail(n, msg.str());
    }
    return v;
  }

  std::string text(const YAML::Node& map, const char* key, const std::string& what) const {
    const YAML::Node n = map[key];
    if (!n || !n.IsScalar()) fail(n ? n : map, what + "." + key + " must be given as text");
    return n.as<std::string>();
  }

  const std::string& source() const { return source_; }

 private:
  std::string source_;
};

constexpr double kInf = std::numeric_limits<double>::infinity();

// The config's optional `payload:` (a tool at the flange, as `identify gravity` measures it):
// {mass_kg, com_m: [x, y, z] in the frame, frame: a URDF link, default the end effector}. Added
// to the frame's body, so that gravity, the inertias and the boards' blocks include it.
void read_payload(const ConfigReader& r, const YAML::Node& root, Model& model) {
  const YAML::Node p = root["payload"];
  if (!p) return;
  const std::string what = "payload";
  r.expect_map(p, what, {"mass_kg", "com_m", "frame"});
  if (!p["mass_kg"]) r.fail(p, "payload.mass_kg must be given");
  Payload payload;
  payload.mass_kg = r.number(p, "mass_kg", 0.0, 1e-6, 1e4, what);
  if (const YAML::Node c = p["com_m"]) {
    if (!c.IsSequence() || c.size() != 3) r.fail(c, "payload.com_m must be a list of 3 numbers");
    for (int k = 0; k < 3; ++k) {
      double v = 0.0;
      try {
        v = c[static_cast<std::size_t>(k)].as<double>();
      } catch (const YAML::Exception&) {
        r.fail(c, "payload.com_m must be a list of 3 numbers");
      }
      if (!std::isfinite(v) || std::abs(v) > 10.0)
        r.fail(c, "payload.com_m: each coordinate must be finite and within 10 m");
      payload.com_m[k] = v;
    }
  }
  payload.frame = model.end_effector_frame;
  if (p["frame"]) {
    const std::string name = r.text(p, "frame", what);
    payload.frame = model.find_frame(name);
    if (payload.frame < 0)
      r.fail(p["frame"], "payload.frame '" + name + "' is not a link of the URDF");
  }
  try {
    model = with_point_mass(std::move(model), payload.frame, payload.mass_kg, payload.com_m);
  } catch (const std::invalid_argument& e) {
    r.fail(p, e.what());
  }
  model.payload = payload;
}

// The config's optional `board:` section (BoardTuning, model.hpp); the tick comes from
// board_tick_s, which must be a whole number of hertz.
void read_board_tuning(const ConfigReader& r, const YAML::Node& root, Model& model) {
  const double hz = 1.0 / model.board_tick_s;
  if (std::abs(hz - std::round(hz)) > 1e-6 * hz || std::round(hz) < 100.0 ||
      std::round(hz) > 40000.0) {
    r.fail(root["board_tick_s"] ? root["board_tick_s"] : root,
           "board_tick_s = " + std::to_string(model.board_tick_s) +
               " is not a whole number of hertz in 100..40000");
  }
  BoardTuning& t = model.board;
  t.tick_rate_hz = static_cast<uint32_t>(std::lround(hz));
  const YAML::Node b = root["board"];
  if (!b) return;
  const std::string what = "board";
  r.expect_map(b, what,
               {"pd_bandwidth_rad_s", "pd_damping_ratio", "kp_nm_rad", "kd_nms_rad",
                "dither_fraction", "friction_feedforward_fraction", "watchdog_ms",
                "sizing_posture_rad", "velocity_bandwidth_rad_s"});
  t.pd_bandwidth_rad_s = r.number(b, "pd_bandwidth_rad_s", t.pd_bandwidth_rad_s, 0.0, 1000.0, what);
  t.pd_damping_ratio = r.number(b, "pd_damping_ratio", t.pd_damping_ratio, 0.0, 10.0, what);
  if (static_cast<bool>(b["kp_nm_rad"]) != static_cast<bool>(b["kd_nms_rad"])) {
    r.fail(b, "board: kp_nm_rad and kd_nms_rad go together (explicit PD gains), one is missing");
  }
  if (b["kp_nm_rad"]) {
    t.kp_nm_rad = r.number(b, "kp_nm_rad", 0.0, 0.0, 20000.0, what);
    t.kd_nms_rad = r.number(b, "kd_nms_rad", 0.0, 0.0, 2000.0, what);
  }
  if (b["velocity_bandwidth_rad_s"]) {
    t.velocity_bandwidth_rad_s = r.number(b, "velocity_bandwidth_rad_s", 0.0, 1.0, 20000.0, what);
  }
  t.dither_fraction = r.number(b, "dither_fraction", t.dither_fraction, 0.0, 1.0, what);
  t.friction_feedforward_fraction =
      r.number(b, "friction_feedforward_fraction", t.friction_feedforward_fraction, 0.0, 1.0, what);
  t.watchdog_timeout_ms = r.number(b, "watchdog_ms", t.watchdog_timeout_ms, 1.0, 1000.0, what);
  if (const YAML::Node q = b["sizing_posture_rad"]) {
    const int n = model.actuated_joints();
    if (!q.IsSequence() || static_cast<int>(q.size()) != n) {
      r.fail(q, "board.sizing_posture_rad must be a list of " + std::to_string(n) +
                    " numbers (one per actuated joint)");
    }
    t.sizing_posture_rad.clear();
    for (int j = 0; j < n; ++j) {
      double v = 0.0;
      try {
        v = q[static_cast<std::size_t>(j)].as<double>();
      } catch (const YAML::Exception&) {
        r.fail(q, "board.sizing_posture_rad[" + std::to_string(j) + "] must be a number");
      }
      const JointLimits& l = model.actuated(j).limits;
      if (!std::isfinite(v) || v < l.position_min_rad || v > l.position_max_rad) {
        r.fail(q, "board.sizing_posture_rad[" + std::to_string(j) + "] = " + std::to_string(v) +
                      " is outside joint " + std::to_string(j + 1) + "'s limits");
      }
      t.sizing_posture_rad.push_back(v);
    }
  }
}

FrictionModel read_friction(const ConfigReader& r, const YAML::Node& node,
                            const std::string& what) {
  FrictionModel f;
  if (!node) return f;
  const std::string kind = r.text(node, "model", what);
  if (kind == "none") {
    r.expect_map(node, what, {"model"});
  } else if (kind == "coulomb_viscous") {
    r.expect_map(node, what,
                 {"model", "coulomb_nm", "linear_zone_rad_s", "viscous_nm_s_rad", "presliding"});
    f.kind = FrictionModel::Kind::coulomb_viscous;
    f.coulomb_nm = r.number(node, "coulomb_nm", 0.0, 0.0, kInf, what);
    f.linear_zone_rad_s = r.number(node, "linear_zone_rad_s", 0.0, 0.0, kInf, what);
    f.viscous_nm_s_rad = r.number(node, "viscous_nm_s_rad", 0.0, 0.0, kInf, what);
  } else if (kind == "two_sigmoid") {
    r.expect_map(node, what,
                 {"model", "coulomb_min_nm", "coulomb_max_nm", "sigmoid_slope_s_rad",
                  "sigmoid_offset_rad_s", "viscous_nm_s_rad", "presliding"});
    f.kind = FrictionModel::Kind::two_sigmoid;
    f.coulomb_min_nm = r.number(node, "coulomb_min_nm", 0.0, -kInf, kInf, what);
    f.coulomb_max_nm = r.number(node, "coulomb_max_nm", 0.0, -kInf, kInf, what);
    f.sigmoid_slope_s_rad = r.number(node, "sigmoid_slope_s_rad", 0.0, 0.0, kInf, what);
    f.sigmoid_offset_rad_s = r.number(node, "sigmoid_offset_rad_s", 0.0, 0.0, kInf, what);
    f.viscous_nm_s_rad = r.number(node, "viscous_nm_s_rad", 0.0, 0.0, kInf, what);
    if (f.coulomb_min_nm > f.coulomb_max_nm)
      r.fail(node, what + ": coulomb_min_nm > coulomb_max_nm");
  } else if (kind == "gaz_sigmoid") {
    r.expect_map(node, what, {"model", "phi1_nm", "phi2_s_rad", "phi3_rad_s"});
    f.kind = FrictionModel::Kind::gaz_sigmoid;
    f.phi1_nm = r.number(node, "phi1_nm", 0.0, 0.0, kInf, what);
    f.phi2_s_rad = r.number(node, "phi2_s_rad", 0.0, 0.0, kInf, what);
    f.phi3_rad_s = r.number(node, "phi3_rad_s", 0.0, -kInf, kInf, what);
  } else {
    r.fail(node["model"], what + ".model '" + kind +
                              "' is not one of none, coulomb_viscous, two_sigmoid, gaz_sigmoid");
  }
  if (const YAML::Node pre = node["presliding"]) {
    const std::string pw = what + ".presliding";
    r.expect_map(pre, pw, {"stiffness_nm_rad", "breakaway_nm", "stribeck_velocity_rad_s"});
    for (const char* key : {"stiffness_nm_rad", "breakaway_nm", "stribeck_velocity_rad_s"}) {
      if (!pre[key]) r.fail(pre, pw + "." + key + " is missing (presliding needs all three)");
    }
    FrictionModel::Presliding p;
    p.stiffness_nm_rad = r.number(pre, "stiffness_nm_rad", 0.0, 1.0, 8e6, pw);
    p.breakaway_nm = r.number(pre, "breakaway_nm", 0.0, 0.0, kInf, pw);
    p.stribeck_velocity_rad_s = r.number(pre, "stribeck_velocity_rad_s", 0.0, 1e-4, 10.0, pw);
    const double half = f.sliding_half_band_nm();
    if (!(half > 0.0))
      r.fail(pre, pw + ": needs a sliding level (a coulomb_viscous or two_sigmoid model with "
                       "Coulomb friction > 0)");
    if (p.breakaway_nm < half) {
      r.fail(pre["breakaway_nm"], pw + ".breakaway_nm " + std::to_string(p.breakaway_nm) +
                                      " is below the sliding Coulomb level " +
                                      std::to_string(half) + " Nm");
    }
    f.presliding = p;
  }
  return f;
}

ObserverDesign read_observer(const ConfigReader& r, const YAML::Node& node,
                             const std::string& what) {
  ObserverDesign o;
  if (!node) return o;
  r.expect_map(node, what,
               {"kind", "process_noise_still", "process_noise_moving", "torque_noise",
                "measurement_noise", "moving_threshold_rad_s", "cutoff_rad_s"});
  if (node["kind"]) {
    const std::string kind = r.text(node, "kind", what);
    if (kind == "kalman") {
      o.kind = ObserverKind::kKalman;
    } else if (kind == "reaction_force") {
      o.kind = ObserverKind::kReactionForce;
    } else {
      r.fail(node["kind"], what + ".kind '" + kind + "' is not one of kalman, reaction_force");
    }
  }
  o.process_noise_still =
      r.number(node, "process_noise_still", o.process_noise_still, 1e-12, 1e12, what);
  o.process_noise_moving =
      r.number(node, "process_noise_moving", o.process_noise_moving, 1e-12, 1e12, what);
  o.torque_noise = r.number(node, "torque_noise", o.torque_noise, 1e-12, 1e12, what);
  o.measurement_noise = r.number(node, "measurement_noise", o.measurement_noise, 1e-15, 1e12, what);
  o.moving_threshold_rad_s =
      r.number(node, "moving_threshold_rad_s", o.moving_threshold_rad_s, 0.0, 1e3, what);
  o.cutoff_rad_s = r.number(node, "cutoff_rad_s", o.cutoff_rad_s, 1e-3, 1e6, what);
  return o;
}

void read_joint(const ConfigReader& r, const YAML::Node& node, Joint& joint) {
  const std::string what = "joint '" + joint.name + "'";
  r.expect_map(node, what,
               {"can_node_id", "torque_constant_nm_per_a", "gear_ratio", "rotor_inertia_kgm2",
                "current_limit_a", "encoder_counts_per_rev", "friction", "observer", "limits"});
  ActuatorConfig& a = joint.actuator;
  a.can_node_id = static_cast<int>(r.number(node, "can_node_id", 0, 1, 127, what));
  if (!node["can_node_id"]) r.fail(node, what + " needs a can_node_id");
  a.torque_constant_nm_per_a =
      r.number(node, "torque_constant_nm_per_a", a.torque_constant_nm_per_a, 1e-6, 1e3, what);
  a.gear_ratio = r.number(node, "gear_ratio", a.gear_ratio, 1e-3, 1e5, what);
  a.rotor_inertia_kgm2 = r.number(node, "rotor_inertia_kgm2", a.rotor_inertia_kgm2, 0.0, 1.0, what);
  if (node["current_limit_a"])
    a.current_limit_a = r.number(node, "current_limit_a", 0.0, 1e-3, 200.0, what);
  if (node["encoder_counts_per_rev"]) {
    const double counts =
        r.number(node, "encoder_counts_per_rev", 0.0, 16.0, 67108864.0, what);  // 16 .. 2^26
    if (counts != std::floor(counts))
      r.fail(node["encoder_counts_per_rev"],
             what + ".encoder_counts_per_rev must be a whole number");
    a.encoder_counts_per_rev = static_cast<int64_t>(counts);
  }
  a.friction = read_friction(r, node["friction"], what + ".friction");
  a.observer = read_observer(r, node["observer"], what + ".observer");
  if (const YAML::Node l = node["limits"]) {
    const std::string lw = what + ".limits";
    r.expect_map(l, lw,
                 {"position_min_rad", "position_max_rad", "velocity_max_rad_s", "torque_max_nm"});
    JointLimits& lim = joint.limits;
    lim.position_min_rad = r.number(l, "position_min_rad", lim.position_min_rad, -kInf, kInf, lw);
    lim.position_max_rad = r.number(l, "position_max_rad", lim.position_max_rad, -kInf, kInf, lw);
    lim.velocity_max_rad_s =
        r.number(l, "velocity_max_rad_s", lim.velocity_max_rad_s, 1e-6, kInf, lw);
    lim.torque_max_nm = r.number(l, "torque_max_nm", lim.torque_max_nm, 1e-6, kInf, lw);
    if (lim.position_min_rad > lim.position_max_rad)
      r.fail(l, lw + ": position_min_rad > position_max_rad");
  }
}

void check_observers_fit_base(const Model& model) {
  for (int i = 0; i < model.actuated_joints(); ++i) {
    const Joint& j = model.actuated(i);
    if (model.base != BaseKind::fixed && j.actuator.observer.kind == ObserverKind::kKalman) {
      throw ModelError(
          model.source + ": joint '" + j.name +
          "': the generalized-momentum Kalman observer (seed 000) is derived for a fixed base; "
          "use observer kind reaction_force on a floating base");
    }
  }
}

}  // namespace

LoadedRobot load_robot_from_urdf_text(const std::string& urdf_text,
                                      const std::string& source_name) {
  LoadedRobot loaded{model_from_urdf_text(urdf_text, source_name, BaseKind::fixed), {}};
  int node_id = 1;
  for (Joint& j : loaded.model.joints) j.actuator.can_node_id = node_id++;
  loaded.model.board.tick_rate_hz =
      static_cast<uint32_t>(std::lround(1.0 / loaded.model.board_tick_s));
  loaded.warnings.push_back(
      source_name +
      ": bare URDF, no project config: fixed base, default motor (0.1 Nm/A, gear 100), "
      "no friction model, default Kalman observer noise, CAN node ids 1.." +
      std::to_string(node_id - 1) + " in URDF order");
  return loaded;
}

namespace {
LoadedRobot load_config_text(const std::string& yaml_text, const std::string& source_name,
                             const std::string& base_directory);
}  // namespace

LoadedRobot load_robot_from_config_text(const std::string& yaml_text,
                                        const std::string& source_name,
                                        const std::string& base_directory) {
  // The readers check every node's kind before converting it; a conversion that still fails (a
  // node of a kind no check foresaw) is the user's file, named with its line, never a yaml-cpp
  // exception.
  try {
    return load_config_text(yaml_text, source_name, base_directory);
  } catch (const YAML::Exception& e) {
    throw ModelError(source_name + (e.mark.is_null() ? "" : ":" + std::to_string(e.mark.line + 1)) +
                     ": " + e.msg);
  }
}

namespace {
LoadedRobot load_config_text(const std::string& yaml_text, const std::string& source_name,
                             const std::string& base_directory) {
  const ConfigReader r(source_name);
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::ParserException& e) {
    throw ModelError(source_name + ":" + std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
  if (const auto d = first_duplicate_key(root))
    throw ModelError(source_name + ":" + std::to_string(d->mark.line + 1) + ": " + d->message);
  r.expect_map(root, "the config",
               {"urdf", "base", "gravity_m_s2", "board_tick_s", "host_cycle_s", "board", "joints",
                "payload"});
  const std::string urdf_name = r.text(root, "urdf", "the config");
  const std::filesystem::path urdf_path = std::filesystem::path(base_directory) / urdf_name;
  BaseKind base = BaseKind::fixed;
  if (root["base"]) {
    const std::string b = r.text(root, "base", "the config");
    if (b == "fixed") {
      base = BaseKind::fixed;
    } else if (b == "planar") {
      base = BaseKind::planar;
    } else if (b == "spatial") {
      base = BaseKind::spatial;
    } else {
      r.fail(root["base"], "base '" + b + "' is not one of fixed, planar, spatial");
    }
  }
  Model model = model_from_urdf_text(read_file(urdf_path.string()), urdf_path.string(), base);
  model.source = source_name;
  if (const YAML::Node g = root["gravity_m_s2"]) {
    if (!g.IsSequence() || g.size() != 3) r.fail(g, "gravity_m_s2 must be a list of 3 numbers");
    for (int k = 0; k < 3; ++k) {
      try {
        model.gravity_m_s2[k] = g[static_cast<std::size_t>(k)].as<double>();
      } catch (const YAML::Exception&) {
        r.fail(g, "gravity_m_s2 must be a list of 3 numbers");
      }
    }
  }
  model.board_tick_s = r.number(root, "board_tick_s", model.board_tick_s, 1e-6, 1.0, "the config");
  model.host_cycle_s = r.number(root, "host_cycle_s", model.host_cycle_s, 1e-5, 1.0, "the config");
  read_board_tuning(r, root, model);

  const YAML::Node joints = root["joints"];
  if (!joints || !joints.IsMap())
    r.fail(joints ? joints : root, "joints must be a map from URDF joint name to its settings");
  std::set<std::string> seen;
  for (const auto& kv : joints) {
    if (!kv.first.IsScalar())
      r.fail(kv.first, "a key in joints must be a URDF joint's name, not a list or a map");
    const std::string name = kv.first.as<std::string>();
    Joint* joint = nullptr;
    for (int i = 0; i < model.actuated_joints(); ++i) {
      Joint& j = model.joints[static_cast<std::size_t>(model.base_coordinates + i)];
      if (j.name == name) joint = &j;
    }
    if (!joint)
      r.fail(kv.first, "joint '" + name + "' is not a movable joint of " + urdf_path.string());
    if (!seen.insert(name).second) r.fail(kv.first, "joint '" + name + "' is configured twice");
    read_joint(r, kv.second, *joint);
  }
  std::set<int> node_ids;
  for (int i = 0; i < model.actuated_joints(); ++i) {
    const Joint& j = model.actuated(i);
    if (!seen.count(j.name))
      r.fail(joints, "joint '" + j.name + "' of the URDF has no entry under joints");
    if (!node_ids.insert(j.actuator.can_node_id).second) {
      r.fail(joints[j.name], "joint '" + j.name + "': can_node_id " +
                                 std::to_string(j.actuator.can_node_id) +
                                 " is already used by another joint");
    }
  }
  read_payload(r, root, model);
  check_observers_fit_base(model);
  return LoadedRobot{std::move(model), {}};
}
}  // namespace

LoadedRobot load_robot(const std::string& path) {
  const std::filesystem::path p(path);
  const std::string ext = p.extension().string();
  const std::string text = read_file(path);
  if (ext == ".urdf" || ext == ".xml") return load_robot_from_urdf_text(text, path);
  if (ext == ".yaml" || ext == ".yml") {
    return load_robot_from_config_text(text, path, p.parent_path().string());
  }
  throw ModelError(path + ": unknown kind of file (expected .yaml / .yml project config or .urdf)");
}

}  // namespace ltp::host
