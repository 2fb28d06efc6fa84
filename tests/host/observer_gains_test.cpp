// Observer gain design: the numerical Riccati solutions against the 2-state closed form, the
// discrete design's Riccati residual, optimality and limit T -> 0, and the conversion into the
// firmware's fixed-point block, run through the firmware's own Kalman observer.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include <Eigen/Eigenvalues>

#include "ltp/host/observer_gains.hpp"
#include "ltp/joint/derived_constants.hpp"
#include "ltp/joint/observers.hpp"
#include "test_support.hpp"

namespace ltp::host {
namespace {

const std::vector<KalmanNoise> kNoiseSets = {
    {1.0, 10.0, 1e-4},  // the model config's defaults, low speed
    {0.1, 10.0, 1e-4},  // ... high speed
    {1e-3, 1.0, 1e-6},  // the firmware's default block (k2 = 1000, k1 = sqrt(3000))
    {1e-4, 1.0, 1e-6}, {5.0, 1e-2, 1e-3},  // slow torque, large friction uncertainty
    {1e-6, 1e3, 1e-2},                     // fast torque, very small momentum noise
};

double rel(double a, double b) {
  return std::abs(a - b) / std::max(std::abs(b), 1e-300);
}

TEST(ContinuousGains, NumericalRiccatiMatchesTheClosedForm) {
  for (const KalmanNoise& n : kNoiseSets) {
    const KalmanGains numeric = continuous_kalman_gains(n);
    const KalmanGains closed = continuous_kalman_gains_closed_form(n);
    EXPECT_LT(rel(numeric.k1_per_s, closed.k1_per_s), 1e-9)
        << n.process_noise << " " << n.torque_noise;
    EXPECT_LT(rel(numeric.k2_per_s2, closed.k2_per_s2), 1e-9);
    EXPECT_LT((numeric.covariance - closed.covariance).norm() / closed.covariance.norm(), 1e-9);
    EXPECT_LT(continuous_riccati_residual(n, numeric.covariance), 1e-9);
    EXPECT_LT(continuous_riccati_residual(n, closed.covariance), 1e-12);
    EXPECT_GT(Eigen::SelfAdjointEigenSolver<Matrix2>(closed.covariance).eigenvalues().minCoeff(),
              0.0);
    EXPECT_LT(closed.poles_per_s.real().maxCoeff(), 0.0);
  }
  // The firmware's default block quotes these (parameters.hpp).
  const KalmanGains fw = continuous_kalman_gains_closed_form({1e-3, 1.0, 1e-6});
  EXPECT_NEAR(fw.k2_per_s2, 1000.0, 1e-9);
  EXPECT_NEAR(fw.k1_per_s, std::sqrt(3000.0), 1e-9);
}

TEST(ContinuousGains, RejectsNonPositiveNoiseNamingTheField) {
  try {
    continuous_kalman_gains({1.0, 0.0, 1e-4});
    FAIL();
  } catch (const GainDesignError& e) {
    EXPECT_NE(std::string(e.what()).find("torque_noise"), std::string::npos) << e.what();
  }
  EXPECT_THROW(discrete_kalman_gains({1.0, 1.0, 1e-4}, 0.0), GainDesignError);
}

// The discrete design solves its Riccati equation, is stable, and is optimal: any other
// predictor gain L gives a larger stationary error covariance (discrete Lyapunov equation).
TEST(DiscreteGains, SolveTheRiccatiEquationAndAreOptimal) {
  for (const double tick : {1e-3, 2.5e-4, 5e-5}) {
    for (const KalmanNoise& n : kNoiseSets) {
      const KalmanGains d = discrete_kalman_gains(n, tick);
      EXPECT_LT(discrete_riccati_residual(n, tick, d.covariance), 1e-8) << tick;
      EXPECT_LT(d.poles_per_s.real().maxCoeff(), 0.0);
      const Matrix2 ad = (Matrix2() << 1, tick, 0, 1).finished();
      const Eigen::RowVector2d c(1, 0);
      const double qp = n.process_noise, qt = n.torque_noise, t = tick;
      const Matrix2 qd =
          (Matrix2() << qp * t + qt * t * t * t / 3, qt * t * t / 2, qt * t * t / 2, qt * t)
              .finished();
      const double rd = n.measurement_noise / tick;
      // Stationary a-priori covariance of the predictor with gain L (Joseph form), by solving
      // the 4 x 4 Kronecker system of P = F P F^T + Q_d + L R_d L^T, F = A_d - L C.
      auto trace_of_error = [&](const Vector2& l) {
        const Matrix2 f = ad - l * c;
        Eigen::Matrix4d kron;
        for (int i = 0; i < 2; ++i)
          for (int j = 0; j < 2; ++j) kron.block<2, 2>(2 * i, 2 * j) = f(i, j) * f;
        const Matrix2 w = qd + rd * l * l.transpose();
        const Eigen::Vector4d vec_p = (Eigen::Matrix4d::Identity() - kron)
                                          .lu()
                                          .solve(Eigen::Map<const Eigen::Vector4d>(w.data()));
        return vec_p[0] + vec_p[3];
      };
      const Vector2 l_opt(d.k1_per_s * tick, d.k2_per_s2 * tick);
      const double best = trace_of_error(l_opt);
      EXPECT_LT(std::abs(best - d.covariance.trace()) / best, 1e-6);
      for (const Vector2& delta :
           {Vector2(0.02, 0), Vector2(-0.02, 0), Vector2(0, 0.02), Vector2(0, -0.02)}) {
        EXPECT_GT(trace_of_error(l_opt.cwiseProduct(Vector2::Ones() + delta)), best);
      }
    }
  }
}

// k = L / T tends to the continuous gain as the tick shrinks, at first order in T.
TEST(DiscreteGains, TendToTheContinuousGainsAsTheTickShrinks) {
  for (const KalmanNoise& n : kNoiseSets) {
    const KalmanGains c = continuous_kalman_gains_closed_form(n);
    double previous = 1.0;
    for (const double tick : {1e-3, 1e-4, 1e-5, 1e-6}) {
      const KalmanGains d = discrete_kalman_gains(n, tick);
      const double err = std::max(rel(d.k1_per_s, c.k1_per_s), rel(d.k2_per_s2, c.k2_per_s2));
      // O(k1 T): the error falls about tenfold per decade of T.
      EXPECT_LT(err, std::max(4.0 * c.k1_per_s * tick, 1e-7)) << tick;
      if (previous > 1e-5) {
        EXPECT_LT(err, previous / 5.0) << tick;
      }
      previous = err;
    }
  }
}

TEST(Design, EveryJointBothLevelsOfTheBundledRobots) {
  for (const char* file : {"yumi_arm/yumi_arm.yaml", "panda/panda.yaml",
                           "air_floating_planar/air_floating_planar.yaml"}) {
    const Model model = test::load(file);
    const std::vector<JointObserverDesign> designs = design_observers(model);
    ASSERT_EQ(static_cast<int>(designs.size()), model.actuated_joints());
    for (std::size_t i = 0; i < designs.size(); ++i) {
      const JointObserverDesign& d = designs[i];
      EXPECT_EQ(d.joint, model.actuated(static_cast<int>(i)).name);
      EXPECT_EQ(d.tick_s, model.board_tick_s);
      // More friction uncertainty at low speed: a faster momentum correction there.
      if (d.noise[0].process_noise > d.noise[1].process_noise) {
        EXPECT_GT(d.discrete[0].k1_per_s, d.discrete[1].k1_per_s);
      }
      for (int level = 0; level < 2; ++level) {
        EXPECT_LT(rel(d.continuous[level].k1_per_s,
                      continuous_kalman_gains_closed_form(d.noise[level]).k1_per_s),
                  1e-9);
      }
      const joint::JointParameters p = to_joint_parameters(d);
      EXPECT_EQ(joint::validate(p), joint::ParameterError::kOk);
    }
  }
}

// The YuMi config asks for 70.7 rad/s (torque_noise 25, R 1e-6). Boards at 4 kHz estimate the
// velocity at 1000 rad/s and get it; boards at 1 kHz (250 rad/s) get 50 rad/s, 5x below their
// velocity estimate, with the cap named in the design.
TEST(Design, TheObserverStaysFiveTimesBelowTheBoardsVelocityEstimate) {
  const Model model = test::load("yumi_arm/yumi_arm.yaml");
  auto natural_frequency = [](const JointObserverDesign& d) {
    return std::pow(d.discrete[1].k2_per_s2, 0.5);
  };
  const JointObserverDesign fast = design_observer(model, 0, 2.5e-4);
  EXPECT_FALSE(fast.natural_frequency_capped);
  EXPECT_DOUBLE_EQ(fast.velocity_bandwidth_rad_s, 1000.0);
  EXPECT_NEAR(fast.configured_natural_frequency_rad_s, 70.71, 0.01);
  EXPECT_NEAR(natural_frequency(fast), 70.7, 2.0);
  const JointObserverDesign slow = design_observer(model, 0, 1e-3);
  EXPECT_TRUE(slow.natural_frequency_capped);
  EXPECT_DOUBLE_EQ(slow.velocity_bandwidth_rad_s, 250.0);
  EXPECT_NEAR(slow.noise[0].torque_noise, 6.25, 1e-9);
  EXPECT_NEAR(natural_frequency(slow), 50.0, 2.0);
  // A velocity estimate the user set faster lifts the cap.
  const JointObserverDesign wide = design_observer(model, 0, 1e-3, 400.0);
  EXPECT_FALSE(wide.natural_frequency_capped);
  const JointObserverDesign narrow = design_observer(model, 0, 2.5e-4, 100.0);
  EXPECT_TRUE(narrow.natural_frequency_capped);
  EXPECT_NEAR(natural_frequency(narrow), 20.0, 1.0);
  EXPECT_THROW(design_observer(model, 0, 1e-3, 0.0), GainDesignError);
}

TEST(Conversion, QuantizesToTheNearestStepAndKeepsOtherFields) {
  JointObserverDesign d;
  d.joint = "j";
  d.kind = ObserverKind::kReactionForce;
  d.tick_s = 2.5e-4;
  d.switch_velocity_rad_s = 0.03;
  d.rfob_cutoff_rad_s = 80.0;
  for (int level = 0; level < 2; ++level) {
    d.noise[level] = kNoiseSets[static_cast<std::size_t>(2 + level)];
    d.continuous[level] = continuous_kalman_gains(d.noise[level]);
    d.discrete[level] = discrete_kalman_gains(d.noise[level], d.tick_s);
  }
  joint::JointParameters base;
  base.kp_nm_rad = joint::Q16::from_real(12.5);
  const joint::JointParameters p = to_joint_parameters(d, base);
  const double lsb12 = 1.0 / 4096.0;
  EXPECT_EQ(p.tick_rate_hz, 4000u);
  EXPECT_EQ(p.observer, joint::ObserverKind::kReactionForce);
  EXPECT_LE(std::abs(p.kalman_k1_low_speed_per_s.to_double() - d.discrete[0].k1_per_s), lsb12 / 2);
  EXPECT_LE(std::abs(p.kalman_k2_low_speed_per_s2.to_double() - d.discrete[0].k2_per_s2),
            lsb12 / 2);
  EXPECT_LE(std::abs(p.kalman_k1_high_speed_per_s.to_double() - d.discrete[1].k1_per_s), lsb12 / 2);
  EXPECT_LE(std::abs(p.kalman_k2_high_speed_per_s2.to_double() - d.discrete[1].k2_per_s2),
            lsb12 / 2);
  EXPECT_NEAR(p.kalman_switch_velocity_rad_s.to_double(), 0.03, 1e-6);
  EXPECT_NEAR(p.rfob_cutoff_rad_s.to_double(), 80.0, 1e-4);
  EXPECT_EQ(p.kp_nm_rad.raw(), base.kp_nm_rad.raw());
}

TEST(Conversion, RejectsGainsTheFirmwareCannotRunNamingTheField) {
  JointObserverDesign d;
  d.joint = "wrist";
  d.tick_s = 1e-3;
  for (int level = 0; level < 2; ++level) {
    d.noise[level] = {1.0, 10.0, 1e-4};
    d.discrete[level] = discrete_kalman_gains(d.noise[level], d.tick_s);
  }
  d.rfob_cutoff_rad_s = 50.0;
  // The discrete design keeps k1 T below 1 by construction (k1 T = K_f1 + T K_f2 with the
  // filter gain K_f1 < 1) even where the continuous gain is far above the tick rate...
  const KalmanNoise fast{1e3, 10.0, 1e-6};
  EXPECT_GT(continuous_kalman_gains_closed_form(fast).k1_per_s, 3e4);
  EXPECT_LT(discrete_kalman_gains(fast, d.tick_s).k1_per_s, 1000.0);
  // ... so a gain above the tick rate (k1 / f > 1) comes only from elsewhere, e.g. the
  // continuous design used at the tick: the firmware's validate() refuses it.
  d.discrete[0].k1_per_s = continuous_kalman_gains_closed_form(fast).k1_per_s / 20.0;
  ASSERT_GT(d.discrete[0].k1_per_s, 1000.0);
  try {
    to_joint_parameters(d);
    FAIL();
  } catch (const GainDesignError& e) {
    EXPECT_NE(std::string(e.what()).find("joint 'wrist'"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("kalman_k1_low_speed_per_s"), std::string::npos)
        << e.what();
  }
  // Beyond the Q12 format altogether.
  d.discrete[0].k1_per_s = 1e6;
  try {
    to_joint_parameters(d);
    FAIL();
  } catch (const GainDesignError& e) {
    EXPECT_NE(std::string(e.what()).find("does not fit its fixed-point format"), std::string::npos)
        << e.what();
  }
  d.discrete[0] = discrete_kalman_gains({1.0, 10.0, 1e-4}, d.tick_s);
  d.tick_s = 1.0 / 3333.3;
  EXPECT_THROW(to_joint_parameters(d), GainDesignError);
}

// End to end: the converted block, run through the firmware's own fixed-point Kalman observer,
// estimates a torque step as the double-precision predictor with the designed gains does.
TEST(Conversion, FirmwareObserverFollowsTheDesignedPredictor) {
  const KalmanNoise noise{1e-3, 1.0, 1e-6};
  JointObserverDesign d;
  d.joint = "j";
  d.tick_s = 2.5e-4;
  d.switch_velocity_rad_s = 0.05;
  d.rfob_cutoff_rad_s = 50.0;
  for (int level = 0; level < 2; ++level) {
    d.noise[level] = noise;
    d.discrete[level] = discrete_kalman_gains(noise, d.tick_s);
  }
  const joint::JointParameters p = to_joint_parameters(d);
  joint::DerivedConstants k{};
  ASSERT_TRUE(joint::derive_constants(p, &k));
  joint::KalmanObserver fw;
  const double tau_ext = 0.7, t = d.tick_s;
  const double l1 = d.discrete[0].k1_per_s * t, l2 = d.discrete[0].k2_per_s2 * t;
  double p_true = 0.0, p_hat = 0.0, tau_hat = 0.0, worst = 0.0;
  for (int step = 0; step < 4000; ++step) {  // 1 s, about 30 observer time constants
    const double e = p_true - p_hat;
    const double estimate =
        fw.update(joint::Q24::from_double_saturating(p_true), joint::Q16::zero(), false, k)
            .to_double();
    p_hat += t * tau_hat + l1 * e;
    tau_hat += l2 * e;
    worst = std::max(worst, std::abs(estimate - tau_hat));
    p_true += t * tau_ext;  // the operator's torque drives the momentum
  }
  EXPECT_LT(worst, 2e-3 * tau_ext);  // fixed-point rounding only
  EXPECT_NEAR(tau_hat, tau_ext, 1e-6);
}

}  // namespace
}  // namespace ltp::host
