// `ltp model` run as a program: eval's JSON against Orocos KDL, the bare-URDF warning, gains
// against the library's design, and the exit statuses of bad input.
#include <gtest/gtest.h>

#include <array>
#include <cctype>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <map>
#include <sstream>
#include <string>
#include <tuple>
#include <vector>

#include <sys/wait.h>
#include <unistd.h>

#include <kdl/chaindynparam.hpp>
#include <kdl/chainjnttojacsolver.hpp>

#include "kdl_chain.hpp"
#include "ltp/host/board_parameters.hpp"
#include "ltp/host/observer_gains.hpp"
#include "ltp/test_paths.hpp"
#include "test_support.hpp"

namespace ltp::host {
namespace {

struct CliRun {
  int status = -1;
  std::string out, err;
};

CliRun run_ltp(const std::string& arguments) {
  // One file per process: ctest runs the cases of this program in parallel.
  const std::string err_file =
      ::testing::TempDir() + "ltp_cli_model_stderr_" + std::to_string(getpid()) + ".txt";
  const std::string command =
      std::string(ltp::test_paths::program()) + " " + arguments + " 2>" + err_file;
  CliRun r;
  FILE* pipe = popen(command.c_str(), "r");
  if (!pipe) return r;
  std::array<char, 4096> buffer{};
  std::size_t got = 0;
  while ((got = std::fread(buffer.data(), 1, buffer.size(), pipe)) > 0)
    r.out.append(buffer.data(), got);
  const int raw = pclose(pipe);
  r.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  std::ifstream in(err_file);
  std::ostringstream text;
  text << in.rdbuf();
  r.err = text.str();
  return r;
}

// A reader for exactly what eval prints: one object of arrays of numbers or of rows.
class Json {
 public:
  explicit Json(const std::string& text) : s_(text) {}
  bool parse(std::map<std::string, std::vector<std::vector<double>>>& out) {
    skip();
    if (!eat('{')) return false;
    do {
      skip();
      std::string key;
      if (!string(key)) return false;
      skip();
      if (!eat(':')) return false;
      std::vector<std::vector<double>> rows;
      if (!value(rows)) return false;
      if (out.count(key)) return false;  // duplicate key
      out[key] = rows;
      skip();
    } while (eat(','));
    if (!eat('}')) return false;
    skip();
    return i_ == s_.size();
  }

 private:
  void skip() {
    while (i_ < s_.size() && std::isspace(static_cast<unsigned char>(s_[i_]))) ++i_;
  }
  bool eat(char c) {
    if (i_ < s_.size() && s_[i_] == c) {
      ++i_;
      return true;
    }
    return false;
  }
  bool string(std::string& out) {
    if (!eat('"')) return false;
    while (i_ < s_.size() && s_[i_] != '"') out += s_[i_++];
    return eat('"');
  }
  bool number(double& v) {
    skip();
    const char* begin = s_.c_str() + i_;
    char* end = nullptr;
    v = std::strtod(begin, &end);
    if (end == begin) return false;
    i_ += static_cast<std::size_t>(end - begin);
    return true;
  }
  // [n, n, ...] as one row, or [[...], [...]] as rows.
  bool value(std::vector<std::vector<double>>& rows) {
    skip();
    if (!eat('[')) return false;
    skip();
    if (i_ < s_.size() && s_[i_] == '[') {
      do {
        skip();
        if (!eat('[')) return false;
        std::vector<double> row;
        if (!numbers(row)) return false;
        rows.push_back(row);
        skip();
      } while (eat(','));
      return eat(']');
    }
    std::vector<double> row;
    if (!numbers(row)) return false;
    rows.push_back(row);
    return true;
  }
  bool numbers(std::vector<double>& row) {
    skip();
    if (eat(']')) return true;
    do {
      double v = 0;
      if (!number(v)) return false;
      row.push_back(v);
      skip();
    } while (eat(','));
    return eat(']');
  }
  std::string s_;
  std::size_t i_ = 0;
};

MatrixX to_matrix(const std::vector<std::vector<double>>& rows) {
  MatrixX m(static_cast<int>(rows.size()), static_cast<int>(rows.empty() ? 0 : rows[0].size()));
  for (std::size_t r = 0; r < rows.size(); ++r) {
    EXPECT_EQ(rows[r].size(), rows[0].size());
    for (std::size_t c = 0; c < rows[r].size(); ++c)
      m(static_cast<int>(r), static_cast<int>(c)) = rows[r][c];
  }
  return m;
}

std::string list(const VectorX& v) {
  std::ostringstream s;
  s.precision(17);
  for (int i = 0; i < v.size(); ++i) s << (i ? "," : "") << v[i];
  return s.str();
}

class CliEval : public ::testing::TestWithParam<const char*> {};

TEST_P(CliEval, JsonMatchesKdl) {
  const std::string file = test::model_path(GetParam());
  const Model model = load_robot(file).model;
  const int n = model.coordinates();
  const KDL::Chain chain = reference::kdl_chain_to_frame(model, model.end_effector_frame);
  const Vector3& g = model.gravity_m_s2;
  KDL::ChainDynParam kdl_dynamics(chain, KDL::Vector(g.x(), g.y(), g.z()));
  KDL::ChainJntToJacSolver kdl_jacobian(chain);
  std::mt19937 rng(31);
  for (int s = 0; s < 3; ++s) {
    const VectorX q = test::random_positions(model, rng);
    const VectorX qd = test::random_vector(n, 1.5, rng);
    const CliRun r =
        run_ltp("model eval --robot " + file + " --q " + list(q) + " --qd " + list(qd));
    ASSERT_EQ(r.status, 0) << r.err;
    std::map<std::string, std::vector<std::vector<double>>> json;
    ASSERT_TRUE(Json(r.out).parse(json)) << r.out;
    for (const char* key : {"M", "C", "CT_qd", "G", "J"}) ASSERT_EQ(json.count(key), 1u) << key;
    const MatrixX m = to_matrix(json["M"]);
    const MatrixX c = to_matrix(json["C"]);
    const VectorX ct_qd = to_matrix(json["CT_qd"]).row(0).transpose();
    const VectorX gravity = to_matrix(json["G"]).row(0).transpose();
    const MatrixX jacobian = to_matrix(json["J"]);
    ASSERT_EQ(m.rows(), n);
    ASSERT_EQ(jacobian.rows(), 6);
    ASSERT_EQ(jacobian.cols(), n);

    const auto un = static_cast<unsigned>(n);
    KDL::JntArray kq(un), kqd(un), kc(un), kg(un);
    kq.data = q;
    kqd.data = qd;
    KDL::JntSpaceInertiaMatrix km(un);
    KDL::Jacobian kj(un);
    ASSERT_GE(kdl_dynamics.JntToMass(kq, km), 0);
    ASSERT_GE(kdl_dynamics.JntToCoriolis(kq, kqd, kc), 0);
    ASSERT_GE(kdl_dynamics.JntToGravity(kq, kg), 0);
    ASSERT_GE(kdl_jacobian.JntToJac(kq, kj), 0);
    EXPECT_LT(test::relative_error(m, km.data), 1e-9);
    EXPECT_LT(test::relative_error(VectorX(c * qd), kc.data), 1e-9);  // KDL's C qd from our C
    EXPECT_LT(test::relative_error(gravity, kg.data), 1e-9);
    EXPECT_LT(test::relative_error(jacobian, kj.data), 1e-9);
    EXPECT_LT(test::relative_error(VectorX(c.transpose() * qd), ct_qd), 1e-9);
  }
}

INSTANTIATE_TEST_SUITE_P(BundledRobots, CliEval,
                         ::testing::Values("yumi_arm/yumi_arm.yaml", "panda/panda.yaml",
                                           "panda/panda.urdf"));

TEST(CliModel, BareUrdfLoadsWithAWarning) {
  const CliRun r = run_ltp("model eval --robot " + test::model_path("panda/panda.urdf") +
                           " --q 0,0.1,0,-1,0,1,0");
  EXPECT_EQ(r.status, 0);
  EXPECT_NE(r.err.find("warning"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("bare URDF"), std::string::npos) << r.err;
  std::map<std::string, std::vector<std::vector<double>>> json;
  EXPECT_TRUE(Json(r.out).parse(json));
  const CliRun s = run_ltp("model summary --robot " + test::model_path("panda/panda.urdf"));
  EXPECT_EQ(s.status, 0);
  EXPECT_NE(s.out.find("panda_joint7"), std::string::npos);
  EXPECT_NE(s.err.find("default motor"), std::string::npos);
}

// Non-finite terms are not JSON: refused with the term named, nothing on stdout (issue 14:
// `--qd 1e200,...` printed nan and -inf with exit 0).
TEST(CliModel, EvalRefusesInputsThatMakeNonFiniteTerms) {
  const CliRun r = run_ltp("model eval --robot " + test::model_path("panda/panda.yaml") +
                           " --q 0,0,0,0,0,0,0 --qd 1e200,0,0,0,0,0,0");
  EXPECT_EQ(r.status, 1);
  EXPECT_EQ(r.out, "");
  EXPECT_NE(r.err.find("is not finite"), std::string::npos) << r.err;
}

TEST(CliModel, FloatingBaseEvalHasTheGeneralizedTerms) {
  const CliRun r = run_ltp("model eval --robot " +
                           test::model_path("air_floating_planar/air_floating_planar.yaml") +
                           " --q 0.1,0.2,0.3,0.4,-0.5,0.6 --qd 0,0,0.1,0.2,0.3,-0.4");
  ASSERT_EQ(r.status, 0) << r.err;
  std::map<std::string, std::vector<std::vector<double>>> json;
  ASSERT_TRUE(Json(r.out).parse(json)) << r.out;
  EXPECT_EQ(to_matrix(json["Hg"]).rows(), 3);
  EXPECT_EQ(to_matrix(json["Jg"]).cols(), 3);
  EXPECT_EQ(to_matrix(json["cg"]).cols(), 3);
  EXPECT_EQ(to_matrix(json["M"]).rows(), 6);
}

TEST(CliModel, GainsPrintsTheDesign) {
  const std::string file = test::model_path("yumi_arm/yumi_arm.yaml");
  const CliRun r = run_ltp("model gains --robot " + file);
  ASSERT_EQ(r.status, 0) << r.err;
  const std::vector<JointObserverDesign> designs = design_observers(load_robot(file).model);
  for (const JointObserverDesign& d : designs) {
    EXPECT_NE(r.out.find(d.joint), std::string::npos);
    char k1[32];
    std::snprintf(k1, sizeof k1, "%.4f", d.discrete[1].k1_per_s);
    EXPECT_NE(r.out.find(k1), std::string::npos) << k1;
  }
}

// `ltp model margin`: the loop's least damped mode per joint; a grip it cannot hold is named
// and fails the command (docs/results.md, "The loop's stability margin").
TEST(CliModel, MarginNamesTheJointsWhoseLoopWouldRing) {
  const std::string yumi = test::model_path("yumi_arm/yumi_arm.yaml");
  const std::string q = " --q 0,-0.6,0,0.5,0,0.6,0 --tick-hz 4000 --host-cycle 0.001";
  CliRun r = run_ltp("model margin --robot " + yumi + q);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("yumi_joint_2"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("GROWS"), std::string::npos) << r.out;
  r = run_ltp("model margin --robot " + yumi + q + " --grip 1000,10");
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_NE(r.out.find("GROWS"), std::string::npos) << r.out;
  r = run_ltp("model margin --robot " + yumi + q + " --grip 1000,10 --dtilde 4");
  EXPECT_EQ(r.status, 0) << r.out;
  r = run_ltp("model margin --robot " + yumi + q + " --alpha 0.2");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("--alpha"), std::string::npos) << r.err;
  r = run_ltp("model margin --robot " + yumi);
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("--q is required"), std::string::npos) << r.err;
  r = run_ltp("model margin --robot " + yumi + " --q 1,2");
  EXPECT_EQ(r.status, 2);
}

TEST(CliModel, BadInputGivesClearErrorsAndExitStatuses) {
  const std::string yumi = test::model_path("yumi_arm/yumi_arm.yaml");
  CliRun r = run_ltp("model eval --robot " + yumi + " --q 1,2");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("need 7 entries"), std::string::npos) << r.err;
  EXPECT_TRUE(r.out.empty());
  r = run_ltp("model eval --robot " + yumi + " --q 1,2,3,4,5,6,nan");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("entry 7 'nan' is not a finite number"), std::string::npos) << r.err;
  r = run_ltp("model eval --robot " + yumi + " --q 1,,3");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("empty entry 2"), std::string::npos) << r.err;
  r = run_ltp("model eval --robot /nonexistent/robot.yaml --q 1");
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.err.find("/nonexistent/robot.yaml: cannot open"), std::string::npos) << r.err;
  r = run_ltp("model frobnicate --robot " + yumi);
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("unknown subcommand 'frobnicate'"), std::string::npos) << r.err;
  r = run_ltp("model summary");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("--robot FILE is required"), std::string::npos) << r.err;
  // A broken config: the loader's message names the file and line.
  const std::string broken =
      ::testing::TempDir() + "ltp_cli_broken_" + std::to_string(getpid()) + ".yaml";
  std::ofstream(broken) << "urdf: " << test::model_path("panda/panda.urdf")
                        << "\nbase: wobbly\njoints: {}\n";
  r = run_ltp("model summary --robot " + broken);
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.err.find(broken + ":2: base 'wobbly' is not one of fixed, planar, spatial"),
            std::string::npos)
      << r.err;
}

// A config with a payload (what identify gravity writes): the summary says what was added.
TEST(CliModel, TheSummaryNamesTheConfigsPayload) {
  std::ifstream in(test::model_path("yumi_arm/yumi_arm.yaml"));
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string rel = "urdf: yumi_arm.urdf";
  ASSERT_NE(text.find(rel), std::string::npos);
  text.replace(text.find(rel), rel.size(), "urdf: " + test::model_path("yumi_arm/yumi_arm.urdf"));
  const std::string file =
      ::testing::TempDir() + "ltp_cli_payload_" + std::to_string(getpid()) + ".yaml";
  std::ofstream(file) << text << "payload: {mass_kg: 0.5, com_m: [0.02, -0.01, 0.05]}\n";
  const CliRun r = run_ltp("model summary --robot " + file);
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_NE(
      r.out.find("payload        0.5000 kg at yumi_flange, centre of mass [0.02, -0.01, 0.05] m"),
      std::string::npos)
      << r.out;
  const CliRun bare =
      run_ltp("model summary --robot " + test::model_path("yumi_arm/yumi_arm.yaml"));
  EXPECT_EQ(bare.out.find("payload"), std::string::npos) << bare.out;
}

// The presliding block: loaded into the model, and refused whole when a value is missing or
// breakaway is below the sliding level, with the file and line.
TEST(ModelLoader, PreslidingFrictionIsLoadedAndCheckedAgainstTheSlidingLevel) {
  const std::string file =
      ::testing::TempDir() + "ltp_presliding_" + std::to_string(getpid()) + ".yaml";
  auto write = [&](const std::string& presliding) {
    std::ofstream(file) << "urdf: " << test::model_path("yumi_arm/yumi_arm.urdf")
                        << "\nbase: fixed\njoints:\n"
                        << "  yumi_joint_1:\n    can_node_id: 1\n"
                        << "    friction: {model: two_sigmoid, coulomb_min_nm: -1.0, "
                           "coulomb_max_nm: 1.2, sigmoid_slope_s_rad: 60,"
                        << " sigmoid_offset_rad_s: 0.01, viscous_nm_s_rad: 0.5" << presliding
                        << "}\n";
    int id = 2;
    for (const char* name : {"yumi_joint_2", "yumi_joint_7", "yumi_joint_3", "yumi_joint_4",
                             "yumi_joint_5", "yumi_joint_6"}) {
      std::ofstream(file, std::ios::app) << "  " << name << ": {can_node_id: " << id++ << "}\n";
    }
  };
  write(
      ", presliding: {stiffness_nm_rad: 2.0e4, breakaway_nm: 1.5, stribeck_velocity_rad_s: 0.02}");
  const LoadedRobot robot = load_robot(file);
  const FrictionModel& f = robot.model.actuated(0).actuator.friction;
  ASSERT_TRUE(f.presliding.has_value());
  EXPECT_DOUBLE_EQ(f.presliding->stiffness_nm_rad, 2.0e4);
  EXPECT_DOUBLE_EQ(f.presliding->breakaway_nm, 1.5);
  EXPECT_DOUBLE_EQ(f.sliding_half_band_nm(), 1.1);
  EXPECT_FALSE(robot.model.actuated(1).actuator.friction.presliding.has_value());
  auto error_of = [&](const std::string& presliding) {
    write(presliding);
    try {
      load_robot(file);
    } catch (const std::exception& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  std::string e = error_of(
      ", presliding: {stiffness_nm_rad: 2.0e4, breakaway_nm: 1.0, stribeck_velocity_rad_s: 0.02}");
  EXPECT_NE(e.find(file + ":"), std::string::npos) << e;
  EXPECT_NE(e.find("breakaway_nm 1.0"), std::string::npos) << e;
  EXPECT_NE(e.find("below the sliding Coulomb level 1.1"), std::string::npos) << e;
  e = error_of(", presliding: {stiffness_nm_rad: 2.0e4, breakaway_nm: 1.5}");
  EXPECT_NE(e.find("presliding.stribeck_velocity_rad_s is missing"), std::string::npos) << e;
  e = error_of(
      ", presliding: {stiffness_nm_rad: 0.1, breakaway_nm: 1.5, stribeck_velocity_rad_s: 0.02}");
  EXPECT_NE(e.find("presliding.stiffness_nm_rad = 0.1 is outside"), std::string::npos) << e;
  std::remove(file.c_str());
}

TEST(ModelLoader, DriveHardwareComesFromTheConfigOrIsNamedMissing) {
  const LoadedRobot yumi = load_robot(test::model_path("yumi_arm/yumi_arm.yaml"));
  const DriveHardware wrist = drive_hardware_from_config(yumi.model, 6);
  EXPECT_DOUBLE_EQ(wrist.current_limit_a, 1.0);
  EXPECT_EQ(wrist.encoder_counts_per_rev, 1638400);
  EXPECT_DOUBLE_EQ(wrist.torque_constant_nm_a, 0.04);
  const LoadedRobot panda = load_robot(test::model_path("panda/panda.yaml"));
  try {
    drive_hardware_from_config(panda.model, 0);
    ADD_FAILURE() << "no error";
  } catch (const BoardParameterError& e) {
    EXPECT_NE(std::string(e.what()).find(
                  "joint 0 (panda_joint1): the robot config gives no current_limit_a"),
              std::string::npos)
        << e.what();
  }
}

// A URDF that is not a tree (a link with two parent joints; a joint that is its own parent)
// made every program that loads a robot overflow its stack (issue 14). It is an error now,
// naming the joint and the link, or urdfdom's own refusal.
TEST(ModelLoader, AUrdfThatIsNotATreeIsRefusedNotACrash) {
  auto urdf = [](const std::string& joints) {
    return std::string("<robot name='bad'>") +
           "<link name='base'/><link name='a'><inertial><mass value='1'/><inertia ixx='0.01' "
           "iyy='0.01' izz='0.01' ixy='0' "
           "ixz='0' iyz='0'/></inertial></link>"
           "<link name='b'><inertial><mass value='1'/><inertia ixx='0.01' iyy='0.01' izz='0.01' "
           "ixy='0' ixz='0' "
           "iyz='0'/></inertial></link>" +
           joints + "</robot>";
  };
  const std::string revolute =
      "type='revolute'><axis xyz='0 0 1'/><limit lower='-1' upper='1' velocity='1' effort='1'/>";
  const std::string two_parents = urdf("<joint name='j1' " + revolute +
                                       "<parent link='base'/><child link='a'/></joint>"
                                       "<joint name='j2' " +
                                       revolute +
                                       "<parent link='base'/><child link='b'/></joint>"
                                       "<joint name='j3' " +
                                       revolute + "<parent link='b'/><child link='a'/></joint>");
  const std::string own_parent = urdf("<joint name='j1' " + revolute +
                                      "<parent link='base'/><child link='a'/></joint>"
                                      "<joint name='j2' " +
                                      revolute + "<parent link='b'/><child link='b'/></joint>");
  auto error_of = [](const std::string& text) {
    try {
      load_robot_from_urdf_text(text, "bad.urdf");
    } catch (const std::exception& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  const std::string e1 = error_of(two_parents);
  EXPECT_NE(e1.find("bad.urdf: joint 'j3' leads to link 'a' a second time: the URDF is not a tree"),
            std::string::npos)
      << e1;
  // A cycle (base -> a -> b -> a): the walk that overflowed the stack.
  const std::string cycle = urdf("<joint name='j1' " + revolute +
                                 "<parent link='base'/><child link='a'/></joint>"
                                 "<joint name='j2' " +
                                 revolute +
                                 "<parent link='a'/><child link='b'/></joint>"
                                 "<joint name='j3' " +
                                 revolute + "<parent link='b'/><child link='a'/></joint>");
  const std::string e3 = error_of(cycle);
  EXPECT_NE(e3.find("bad.urdf"), std::string::npos) << e3;
  EXPECT_NE(e3.find("not a tree"), std::string::npos) << e3;
  const std::string e2 = error_of(own_parent);
  EXPECT_NE(e2.find("bad.urdf: link 'b' is not connected to the root link 'base'"),
            std::string::npos)
      << e2;
}

// A revolute joint with lower == upper (not urdfdom's 0..0 for "none given") cannot move: it
// was loaded with no limits at all (issue 14). Refused, naming the joint.
TEST(ModelLoader, ARevoluteJointWithEqualLimitsIsRefused) {
  const std::string text =
      "<robot name='r'><link name='base'/><link name='a'><inertial><mass value='1'/><inertia "
      "ixx='0.01' iyy='0.01' "
      "izz='0.01' ixy='0' ixz='0' iyz='0'/></inertial></link><joint name='stuck' "
      "type='revolute'><axis xyz='0 0 1'/>"
      "<limit lower='0.5' upper='0.5' velocity='1' effort='1'/><parent link='base'/><child "
      "link='a'/></joint></robot>";
  try {
    load_robot_from_urdf_text(text, "eq.urdf");
    FAIL() << "equal limits loaded";
  } catch (const ModelError& e) {
    EXPECT_NE(std::string(e.what()).find("stuck"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("lower == upper"), std::string::npos) << e.what();
  }
}

// urdfdom goes on after an inertial it cannot parse (the link then had mass 0, exit 0) and
// prints its errors naming its own source line: refused now, the user's file named, urdfdom's
// words kept, for a mass that is not a number and an inertia entry that is nan (issue 14).
TEST(ModelLoader, AnInertialUrdfdomCannotParseRefusesTheFile) {
  auto urdf = [](const std::string& mass, const std::string& ixx) {
    return "<robot name='r'><link name='base'/><link name='a'><inertial><mass value='" + mass +
           "'/><inertia ixx='" + ixx +
           "' iyy='0.01' izz='0.01' ixy='0' ixz='0' iyz='0'/></inertial></link><joint name='j' "
           "type='revolute'>"
           "<axis xyz='0 0 1'/><limit lower='-1' upper='1' velocity='1' effort='1'/><parent "
           "link='base'/><child link='a'/>"
           "</joint></robot>";
  };
  for (const auto& [mass, ixx, words] : {std::tuple<std::string, std::string, std::string>{
                                             "abc", "0.01", "mass [abc] is not a float"},
                                         {"1", "nan", "ixx is not a valid double"}}) {
    try {
      load_robot_from_urdf_text(urdf(mass, ixx), "inertial.urdf");
      ADD_FAILURE() << "mass " << mass << ", ixx " << ixx << " loaded";
    } catch (const ModelError& e) {
      EXPECT_NE(std::string(e.what()).find("inertial.urdf: "), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(words), std::string::npos) << e.what();
      EXPECT_EQ(std::string(e.what()).find("link.cpp"), std::string::npos) << e.what();
    }
  }
  EXPECT_NO_THROW(load_robot_from_urdf_text(urdf("1", "0.01"), "inertial.urdf"));
}

// Found by fuzz_urdf_loader's 10^7 run (20 Dec, after 117,573 executions): urdfdom 3.0 hands
// its XML parser's error text to printf as the format, so a broken URDF with a '%' in it
// crashed every program that loaded it (SEGV in vfprintf). The loader refuses a '%' first,
// naming the file and line.
TEST(ModelLoader, APercentSignInTheUrdfIsRefusedNotACrash) {
  for (const std::string& text :
       {std::string("<robot name='r'><link name='base'/>\n<link name='a%n%n%n%n%s%s'></robot>"),
        std::string("<robot name='r'><link name='base'/>\n<%3]\n</robot>")}) {
    try {
      load_robot_from_urdf_text(text, "percent.urdf");
      ADD_FAILURE() << "loaded: " << text;
    } catch (const ModelError& e) {
      EXPECT_NE(std::string(e.what()).find("percent.urdf:2: "), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("'%'"), std::string::npos) << e.what();
    }
  }
}

// fuzz_urdf_loader, 20 Dec (after about 700,000 executions): 12 bytes cut from the YuMi URDF
// left name="" on a joint, and urdfdom loaded it.
TEST(ModelLoader, AJointOrLinkWithAnEmptyNameIsRefused) {
  auto urdf = [](const std::string& joint, const std::string& child) {
    return "<robot name='r'><link name='base'/><link name='" + child +
           "'><inertial><mass value='1'/><inertia ixx='0.01' "
           "iyy='0.01' izz='0.01' ixy='0' ixz='0' iyz='0'/></inertial></link><joint name='" +
           joint +
           "' type='revolute'>"
           "<axis xyz='0 0 1'/><limit lower='-1' upper='1' velocity='1' effort='1'/><parent "
           "link='base'/><child link='" +
           child + "'/></joint></robot>";
  };
  EXPECT_NO_THROW(load_robot_from_urdf_text(urdf("j", "a"), "named.urdf"));
  for (const auto& [joint, child] : {std::pair<std::string, std::string>{"", "a"}, {"j", ""}}) {
    try {
      load_robot_from_urdf_text(urdf(joint, child), "unnamed.urdf");
      ADD_FAILURE() << "joint '" << joint << "', link '" << child << "' loaded";
    } catch (const ModelError& e) {
      EXPECT_NE(std::string(e.what()).find("unnamed.urdf: "), std::string::npos) << e.what();
      // An empty link name urdfdom refuses itself (no child link); an empty joint name is ours.
      if (joint.empty()) {
        EXPECT_NE(std::string(e.what()).find("empty name"), std::string::npos) << e.what();
      }
    }
  }
}

}  // namespace
}  // namespace ltp::host
