// Rigid-body dynamics: against Orocos KDL on the bundled fixed-base robots, and the properties
// that hold for any model (Mdot = C + C^T, energy balance, momentum conservation, Hg).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

#include <kdl/chaindynparam.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainjnttojacsolver.hpp>

#include "kdl_chain.hpp"
#include "test_support.hpp"

namespace ltp::host {
namespace {

using test::random_positions;
using test::random_vector;
using test::relative_error;

constexpr int kStates = 50;

class FixedBaseRobot : public ::testing::TestWithParam<const char*> {
 protected:
  Model model = test::load(GetParam());
};

TEST_P(FixedBaseRobot, MatchesKdlOnRandomStates) {
  const KDL::Chain chain = reference::kdl_chain_to_frame(model, model.end_effector_frame);
  const int n = model.coordinates();
  ASSERT_EQ(static_cast<int>(chain.getNrOfJoints()), n);
  const Vector3& g = model.gravity_m_s2;
  KDL::ChainDynParam kdl_dynamics(chain, KDL::Vector(g.x(), g.y(), g.z()));
  KDL::ChainJntToJacSolver kdl_jacobian(chain);
  KDL::ChainFkSolverPos_recursive kdl_fk(chain);
  Data data(model);
  std::mt19937 rng(42);
  double worst_m = 0, worst_cqd = 0, worst_g = 0, worst_j = 0;
  for (int s = 0; s < kStates; ++s) {
    const VectorX q = random_positions(model, rng);
    const VectorX qd = random_vector(n, 2.0, rng);
    KDL::JntArray kq(static_cast<unsigned>(n)), kqd(static_cast<unsigned>(n)),
        kc(static_cast<unsigned>(n)), kg(static_cast<unsigned>(n));
    kq.data = q;
    kqd.data = qd;
    KDL::JntSpaceInertiaMatrix km(static_cast<unsigned>(n));
    KDL::Jacobian kj(static_cast<unsigned>(n));
    ASSERT_GE(kdl_dynamics.JntToMass(kq, km), 0);
    ASSERT_GE(kdl_dynamics.JntToCoriolis(kq, kqd, kc), 0);
    ASSERT_GE(kdl_dynamics.JntToGravity(kq, kg), 0);
    ASSERT_GE(kdl_jacobian.JntToJac(kq, kj), 0);

    forward_kinematics(model, data, q);
    velocities(model, data, qd);
    mass_matrix(model, data);
    gravity(model, data);
    coriolis_times_velocity(model, data);
    frame_jacobian(model, data, model.end_effector_frame);

    worst_m = std::max(worst_m, relative_error(data.M, km.data));
    worst_cqd = std::max(worst_cqd, relative_error(data.C_qd, kc.data));
    worst_g = std::max(worst_g, relative_error(data.G, kg.data));
    // KDL's Jacobian: reference point at the tip, base-frame coordinates, linear rows first.
    worst_j = std::max(worst_j, relative_error(data.J, kj.data));
    KDL::Frame tip;
    kdl_fk.JntToCart(kq, tip);
    const Vector3 p = frame_position_m(model, data, model.end_effector_frame);
    EXPECT_NEAR((p - Vector3(tip.p.x(), tip.p.y(), tip.p.z())).norm(), 0.0, 1e-12);
  }
  EXPECT_LT(worst_m, 1e-9);
  EXPECT_LT(worst_cqd, 1e-9);
  EXPECT_LT(worst_g, 1e-9);
  EXPECT_LT(worst_j, 1e-9);
}

// Central finite difference of M along qd: Mdot = sum_k dM/dq_k qd_k.
MatrixX mass_matrix_rate(const Model& model, const VectorX& q, const VectorX& qd) {
  Data d(model);
  const double h = 1e-6;
  forward_kinematics(model, d, q + h * qd);
  mass_matrix(model, d);
  const MatrixX plus = d.M;
  forward_kinematics(model, d, q - h * qd);
  mass_matrix(model, d);
  return (plus - d.M) / (2 * h);
}

TEST_P(FixedBaseRobot, CoriolisMatrixSatisfiesMdotEqualsCPlusCTranspose) {
  const int n = model.coordinates();
  Data data(model);
  std::mt19937 rng(7);
  for (int s = 0; s < 20; ++s) {
    const VectorX q = random_positions(model, rng);
    const VectorX qd = random_vector(n, 2.0, rng);
    forward_kinematics(model, data, q);
    velocities(model, data, qd);
    mass_matrix(model, data);
    coriolis_matrix(model, data);
    coriolis_times_velocity(model, data);
    coriolis_transpose_times_velocity(model, data);
    const MatrixX mdot = mass_matrix_rate(model, q, qd);
    const MatrixX n_matrix = mdot - 2 * data.C;
    EXPECT_LT((n_matrix + n_matrix.transpose()).norm(), 1e-6 * std::max(1.0, mdot.norm()));
    EXPECT_LT(relative_error(MatrixX(data.C + data.C.transpose()), mdot), 1e-6);
    // C qd from the matrix equals the Newton-Euler one; C^T qd from the recursion equals C^T qd.
    EXPECT_LT(relative_error(VectorX(data.C * qd), data.C_qd), 1e-10);
    EXPECT_LT(relative_error(VectorX(data.C.transpose() * qd), data.CT_qd), 1e-10);
  }
}

TEST_P(FixedBaseRobot, CoriolisTransposeIsTheKineticEnergyGradient) {
  const int n = model.coordinates();
  Data data(model);
  std::mt19937 rng(9);
  const VectorX q = random_positions(model, rng);
  const VectorX qd = random_vector(n, 2.0, rng);
  forward_kinematics(model, data, q);
  velocities(model, data, qd);
  coriolis_transpose_times_velocity(model, data);
  VectorX gradient(n);
  Data d(model);
  const double h = 1e-6;
  for (int i = 0; i < n; ++i) {
    VectorX dq = VectorX::Zero(n);
    dq[i] = h;
    forward_kinematics(model, d, q + dq);
    velocities(model, d, qd);
    const double plus = kinetic_energy_j(model, d);
    forward_kinematics(model, d, q - dq);
    velocities(model, d, qd);
    gradient[i] = (plus - kinetic_energy_j(model, d)) / (2 * h);
  }
  EXPECT_LT(relative_error(data.CT_qd, gradient), 1e-7);
}

// Classic RK4 of free motion (no motor torque) from (q, qd) for steps of dt.
void integrate_free_motion(const Model& model, VectorX& q, VectorX& qd, double dt, int steps) {
  Data d(model);
  const VectorX zero = VectorX::Zero(model.coordinates());
  auto accel = [&](const VectorX& qq, const VectorX& vv) {
    forward_kinematics(model, d, qq);
    velocities(model, d, vv);
    mass_matrix(model, d);
    gravity(model, d);
    coriolis_times_velocity(model, d);
    return forward_dynamics(model, d, zero);
  };
  for (int s = 0; s < steps; ++s) {
    const VectorX a1 = accel(q, qd);
    const VectorX v1 = qd;
    const VectorX a2 = accel(q + 0.5 * dt * v1, qd + 0.5 * dt * a1);
    const VectorX v2 = qd + 0.5 * dt * a1;
    const VectorX a3 = accel(q + 0.5 * dt * v2, qd + 0.5 * dt * a2);
    const VectorX v3 = qd + 0.5 * dt * a2;
    const VectorX a4 = accel(q + dt * v3, qd + dt * a3);
    const VectorX v4 = qd + dt * a3;
    q += dt / 6 * (v1 + 2 * v2 + 2 * v3 + v4);
    qd += dt / 6 * (a1 + 2 * a2 + 2 * a3 + a4);
  }
}

double total_energy(const Model& model, const VectorX& q, const VectorX& qd) {
  Data d(model);
  forward_kinematics(model, d, q);
  velocities(model, d, qd);
  return kinetic_energy_j(model, d) + potential_energy_j(model, d);
}

TEST_P(FixedBaseRobot, FreeMotionConservesEnergy) {
  std::mt19937 rng(3);
  VectorX q = random_positions(model, rng);
  VectorX qd = random_vector(model.coordinates(), 1.0, rng);
  const double e0 = total_energy(model, q, qd);
  integrate_free_motion(model, q, qd, 1e-4, 2000);  // 0.2 s of falling and swinging
  const double e1 = total_energy(model, q, qd);
  EXPECT_NEAR(e1, e0, 1e-7 * std::max(1.0, std::abs(e0)));
  // The motion was real: the arm fell.
  EXPECT_GT(qd.norm(), 0.1);
}

INSTANTIATE_TEST_SUITE_P(BundledRobots, FixedBaseRobot,
                         ::testing::Values("yumi_arm/yumi_arm.yaml", "panda/panda.yaml",
                                           "panda/panda.urdf"));

// ---- floating bases --------------------------------------------------------------------------

// The Panda's URDF with panda_link0 turned into a satellite body (10 kg, centre of mass 0.1 m
// below the arm's mounting point, principal moments 0.15 / 0.20 / 0.25 kg m^2), on a spatial
// floating base without gravity: a free-flying arm in orbit. The bundled panda.urdf gives
// panda_link0 no <inertial> (it is bolted to the world), and a massless floating base makes
// M(q) and H_g singular, which the loader rejects (see MasslessFloatingBaseIsRejected).
std::string satellite_panda_urdf() {
  std::ifstream in(test::model_path("panda/panda.urdf"));
  std::ostringstream text;
  text << in.rdbuf();
  std::string urdf = text.str();
  const std::string bare = "<link name=\"panda_link0\"/>";
  const std::size_t at = urdf.find(bare);
  EXPECT_NE(at, std::string::npos);
  if (at != std::string::npos) {
    urdf.replace(
        at, bare.size(),
        "<link name=\"panda_link0\"><inertial><origin xyz=\"0 0 -0.1\" rpy=\"0 0 0\"/>"
        "<mass value=\"10.0\"/><inertia ixx=\"0.15\" ixy=\"0\" ixz=\"0\" iyy=\"0.20\" iyz=\"0\" "
        "izz=\"0.25\"/></inertial></link>");
  }
  return urdf;
}

std::string spatial_panda_config(const std::string& urdf_name) {
  std::string yaml = "urdf: " + urdf_name + "\nbase: spatial\ngravity_m_s2: [0, 0, 0]\njoints:\n";
  for (int i = 1; i <= 7; ++i) {
    yaml += "  panda_joint" + std::to_string(i) + ": {can_node_id: " + std::to_string(i) +
            ", observer: {kind: reaction_force}}\n";
  }
  return yaml;
}

Model spatial_panda() {
  const std::filesystem::path dir =
      std::filesystem::path(::testing::TempDir()) / "ltp_spatial_panda";
  std::filesystem::create_directories(dir);
  std::ofstream(dir / "satellite_panda.urdf") << satellite_panda_urdf();
  return load_robot_from_config_text(spatial_panda_config("satellite_panda.urdf"),
                                     "spatial_panda.yaml", dir.string())
      .model;
}

TEST(FloatingBase, MasslessFloatingBaseIsRejected) {
  try {
    load_robot_from_config_text(spatial_panda_config("panda.urdf"), "spatial_panda.yaml",
                                test::model_path("panda"));
    FAIL() << "a floating base without mass loaded";
  } catch (const ModelError& e) {
    EXPECT_NE(std::string(e.what()).find("root link 'panda_link0'"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("mass is 0 kg"), std::string::npos) << e.what();
  }
}

class FloatingBaseRobot : public ::testing::TestWithParam<int> {
 protected:
  Model model = GetParam() == 0 ? test::load("air_floating_planar/air_floating_planar.yaml")
                                : spatial_panda();
};

TEST_P(FloatingBaseRobot, FreeMotionConservesMomentumAndEnergy) {
  std::mt19937 rng(5);
  VectorX q = random_positions(model, rng);
  if (model.base == BaseKind::spatial) q[4] = 0.3;  // pitch well away from the Euler singularity
  VectorX qd = random_vector(model.coordinates(), 1.0, rng);
  Data d(model);
  forward_kinematics(model, d, q);
  velocities(model, d, qd);
  const Wrench p0 = total_momentum(model, d);
  const double e0 = total_energy(model, q, qd);
  integrate_free_motion(model, q, qd, 1e-4, 2000);
  forward_kinematics(model, d, q);
  velocities(model, d, qd);
  const Wrench p1 = total_momentum(model, d);
  const double scale = std::max(1.0, p0.stacked().norm());
  EXPECT_LT((p1.stacked() - p0.stacked()).norm(), 1e-8 * scale);
  EXPECT_NEAR(total_energy(model, q, qd), e0, 1e-8 * std::max(1.0, e0));
  EXPECT_GT(p0.stacked().norm(), 0.01);  // there was momentum to conserve
}

TEST_P(FloatingBaseRobot, GeneralizedInertiaIsSymmetricPositiveDefinite) {
  std::mt19937 rng(11);
  Data d(model);
  const int nm = model.actuated_joints();
  for (int s = 0; s < 20; ++s) {
    VectorX q = random_positions(model, rng);
    if (model.base == BaseKind::spatial) q[4] = 0.3;
    cycle_terms(model, d, q, random_vector(model.coordinates(), 1.0, rng));
    EXPECT_LT((d.Hg - d.Hg.transpose()).norm(), 1e-12 * d.Hg.norm());
    const Eigen::SelfAdjointEigenSolver<MatrixX> eig(d.Hg);
    EXPECT_GT(eig.eigenvalues().minCoeff(), 0.0);
    // Removing the base's reaction can only lower the arm's apparent inertia.
    const Eigen::SelfAdjointEigenSolver<MatrixX> diff(
        MatrixX(d.M.bottomRightCorner(nm, nm) - d.Hg));
    EXPECT_GT(diff.eigenvalues().minCoeff(), -1e-12);
  }
}

// With zero total momentum the base velocity follows the arm's, qd_b = -Hb^-1 Hbm qd_m, and the
// end point's twist is Jg qd_m: the defining property of the generalized Jacobian.
TEST_P(FloatingBaseRobot, GeneralizedJacobianGivesEndPointTwistAtZeroMomentum) {
  std::mt19937 rng(13);
  Data d(model);
  const int nb = model.base_coordinates;
  const int nm = model.actuated_joints();
  VectorX q = random_positions(model, rng);
  if (model.base == BaseKind::spatial) q[4] = 0.3;
  VectorX qd = VectorX::Zero(model.coordinates());
  qd.tail(nm) = random_vector(nm, 1.0, rng);
  cycle_terms(model, d, q, qd);
  qd.head(nb) = -MatrixX(d.M.topLeftCorner(nb, nb))
                     .llt()
                     .solve(MatrixX(d.M.topRightCorner(nb, nm)) * qd.tail(nm));
  cycle_terms(model, d, q, qd);
  EXPECT_LT(relative_error(VectorX(d.J * qd), VectorX(d.Jg * qd.tail(nm))), 1e-12);
  EXPECT_LT((d.M.topRows(nb) * qd).norm(), 1e-12);  // the base coordinates' momentum is zero
}

INSTANTIATE_TEST_SUITE_P(PlanarAndSpatial, FloatingBaseRobot, ::testing::Values(0, 1),
                         [](const ::testing::TestParamInfo<int>& param_info) {
                           return param_info.param == 0 ? std::string("AirFloatingPlanar")
                                                        : std::string("SpatialPanda");
                         });

// ---- armature (rotor inertia reflected through the gear) ---------------------------------------

// The bundled YuMi config gives every joint a 2e-7 kg m^2 rotor behind a 100:1 gear: 0.002
// kg m^2 on M's diagonal, on the actuated coordinates only, and in the energy and cycle terms.
TEST(Armature, AddsTheReflectedRotorInertiaToTheActuatedDiagonal) {
  const Model model = test::load("yumi_arm/yumi_arm.yaml");
  const Model links = without_rotor_inertia(model);
  for (int i = 0; i < model.actuated_joints(); ++i) {
    EXPECT_DOUBLE_EQ(model.actuated(i).actuator.rotor_inertia_kgm2, 2.0e-7);
    EXPECT_NEAR(model.actuated(i).actuator.armature_kgm2(), 0.002, 1e-15);
  }
  std::mt19937 rng(17);
  Data with(model), without(links);
  for (int s = 0; s < 10; ++s) {
    const VectorX q = random_positions(model, rng);
    const VectorX qd = random_vector(model.coordinates(), 1.0, rng);
    cycle_terms(model, with, q, qd);
    cycle_terms(links, without, q, qd);
    const MatrixX difference = with.M - without.M;
    EXPECT_LT(
        (difference - MatrixX(VectorX::Constant(model.coordinates(), 0.002).asDiagonal())).norm(),
        1e-15);
    // C and G are the links' alone.
    EXPECT_LT((with.CT_qd - without.CT_qd).norm(), 1e-15);
    EXPECT_LT((with.G - without.G).norm(), 1e-15);
    EXPECT_NEAR(kinetic_energy_j(model, with), 0.5 * qd.dot(with.M * qd), 1e-12);
    for (int i = 0; i < model.actuated_joints(); ++i) {
      EXPECT_NEAR(with.cycle[static_cast<std::size_t>(i)].inertia_kgm2,
                  without.cycle[static_cast<std::size_t>(i)].inertia_kgm2 + 0.002, 1e-15);
      EXPECT_NEAR(with.cycle[static_cast<std::size_t>(i)].coupled_momentum_nms,
                  without.cycle[static_cast<std::size_t>(i)].coupled_momentum_nms, 1e-15);
    }
  }
}

// On a floating base the armature sits on the arm's joints, not on the base coordinates, and
// H_g = H_m - H_bm^T H_b^-1 H_bm takes it unchanged.
TEST(Armature, OnAFloatingBaseGoesToTheArmJointsAndIntoTheGeneralizedInertia) {
  const Model model = test::load("air_floating_planar/air_floating_planar.yaml");
  const Model links = without_rotor_inertia(model);
  const int nb = model.base_coordinates;
  const int nm = model.actuated_joints();
  const double armature = 19.0 * 19.0 * 4.0e-7;
  std::mt19937 rng(19);
  Data with(model), without(links);
  const VectorX q = random_positions(model, rng);
  const VectorX qd = random_vector(model.coordinates(), 1.0, rng);
  cycle_terms(model, with, q, qd);
  cycle_terms(links, without, q, qd);
  EXPECT_LT((with.M.topRows(nb) - without.M.topRows(nb)).norm(), 1e-15);
  const MatrixX hg_difference = with.Hg - without.Hg;
  EXPECT_LT((hg_difference - MatrixX(VectorX::Constant(nm, armature).asDiagonal())).norm(), 1e-12);
}

// The loader reads rotor_inertia_kgm2 per joint and rejects a negative or non-numeric one,
// naming the file, line and field.
TEST(Armature, TheLoaderRejectsABadRotorInertia) {
  const auto config = [](const std::string& value) {
    return "urdf: wrist_bench.urdf\njoints:\n  wrist:\n    can_node_id: 1\n    "
           "rotor_inertia_kgm2: " +
           value + "\n";
  };
  const std::string bench = test::model_path("../sim/config");  // the one-joint wrist bench
  const Model ok = load_robot_from_config_text(config("3.0e-6"), "rotor.yaml", bench).model;
  EXPECT_DOUBLE_EQ(ok.actuated(0).actuator.rotor_inertia_kgm2, 3.0e-6);
  EXPECT_DOUBLE_EQ(ok.actuated(0).actuator.armature_kgm2(),
                   100.0 * 100.0 * 3.0e-6);            // the default gear
  const Model panda = test::load("panda/panda.yaml");  // gives none: no rotor
  for (int i = 0; i < panda.actuated_joints(); ++i)
    EXPECT_EQ(panda.actuated(i).actuator.armature_kgm2(), 0.0);
  for (const auto& [value, message] :
       {std::pair<std::string, std::string>{"-1e-7",
                                            "rotor_inertia_kgm2 = -1e-07 is outside [0, 1]"},
        {"heavy", "rotor_inertia_kgm2 must be a number"}}) {
    try {
      load_robot_from_config_text(config(value), "rotor.yaml", bench);
      FAIL() << "rotor_inertia_kgm2: " << value << " loaded";
    } catch (const ModelError& e) {
      EXPECT_NE(std::string(e.what()).find("rotor.yaml:5"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(message), std::string::npos) << e.what();
    }
  }
}

// The robot config's board section: what ltpd downloads to each board (watchdog, PD, dither,
// feedforward), its tick from board_tick_s; bad values named with file:line.
TEST(ConfigBoardSection, IsReadIntoTheModelAndBadValuesAreNamed) {
  const std::string head =
      "urdf: wrist_bench.urdf\nboard_tick_s: 0.0005\njoints:\n  wrist:\n    can_node_id: 1\n";
  const std::string bench = test::model_path("../sim/config");
  const Model plain = load_robot_from_config_text(head, "board.yaml", bench).model;
  EXPECT_EQ(plain.board.tick_rate_hz, 2000u);
  EXPECT_DOUBLE_EQ(plain.board.watchdog_timeout_ms, 20.0);
  const Model tuned =
      load_robot_from_config_text(
          head + "board: {pd_bandwidth_rad_s: 80, watchdog_ms: 500, dither_fraction: 0.1}\n",
          "board.yaml", bench)
          .model;
  EXPECT_DOUBLE_EQ(tuned.board.pd_bandwidth_rad_s, 80.0);
  EXPECT_DOUBLE_EQ(tuned.board.watchdog_timeout_ms, 500.0);
  EXPECT_DOUBLE_EQ(tuned.board.dither_fraction, 0.1);
  for (const auto& [section, message] :
       {std::pair<std::string, std::string>{"board: {watchdog_ms: 5000}",
                                            "board.watchdog_ms = 5000 is outside [1, 1000]"},
        {"board: {kp_nm_rad: 10}", "kp_nm_rad and kd_nms_rad go together"},
        {"board: {tick_rate_hz: 1000}", "unknown key 'tick_rate_hz' in board"},
        // Found by fuzz_config_loader: a map where a key belongs used to escape as yaml-cpp's
        // own "bad conversion", with no file name.
        {"board: {dither_fraction: 0.1, {pd_bandwidth_rad_s: 30}}",
         "a key in board must be a plain name"},
        {"board: {[1, 2]: 3}", "a key in board must be a plain name"},
        {"board: {sizing_posture_rad: {a: 1}}", "board.sizing_posture_rad must be a list"}}) {
    try {
      load_robot_from_config_text(head + section + "\n", "board.yaml", bench);
      FAIL() << section << " loaded";
    } catch (const ModelError& e) {
      EXPECT_NE(std::string(e.what()).find("board.yaml:6"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(message), std::string::npos) << e.what();
    }
  }
}

// A key given twice (yaml-cpp would keep one silently) is an error naming both lines.
TEST(ConfigBoardSection, AKeyGivenTwiceIsAnError) {
  const std::string text =
      "urdf: wrist_bench.urdf\nbase: fixed\nbase: planar\njoints:\n  wrist:\n    can_node_id: 1\n";
  try {
    load_robot_from_config_text(text, "twice.yaml", test::model_path("../sim/config"));
    FAIL() << "a duplicate key loaded";
  } catch (const ModelError& e) {
    EXPECT_NE(std::string(e.what()).find("twice.yaml:3: key 'base' is given twice (lines 2 and 3)"),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace ltp::host
