// Instructions per joint-module tick on the Cortex-M4 (QEMU, -icount shift=0), in total and per
// feature. Inputs come from tables filled before measuring, every result goes through an empty
// asm so it is really computed, and each figure is the average over many calls with the cost
// of the empty loop subtracted (ltp::board::instructions_per_call_x100).
//
// Full tick: active lead-through (gravity, friction feedforward or dither, observer, PD: every
// feature on), measured while the joint creeps (dither on) and while it moves (feedforward on),
// with the Kalman observer (the figure: at most 600, aim 300) and with the reaction
// force observer. Also the cost of the fixed-point building blocks the tick is made of.
#include "ltp/board/instruction_counter.hpp"
#include "ltp/joint/joint_module.hpp"
#include "support/report.hpp"

namespace {

using namespace ltp::joint;
using ltp::board::instructions_per_call_x100;
using ltp::fx::Q16;
using ltp::fx::Q24;

constexpr uint32_t kTable = 64;
constexpr uint32_t kCalls = 4000;
int32_t g_raw[kTable];
// Encoder speed of a full-tick run, in counts per 16 ticks.
// (default encoder: 1638400 counts per turn, 4 kHz ticks: 1 count per 16 ticks = 9.6e-4 rad/s)
constexpr int32_t kCreepingCountsPer16 = 5;  // 0.0048 rad/s: still, dither on
constexpr int32_t kMovingCountsPer16 = 250;  // 0.24 rad/s: moving, friction feedforward on

HostCommand host_command() {
  HostCommand c;
  c.position_ref_rad = Q24::from_real(0.001);
  c.velocity_ref_rad_s = Q20::from_real(0.01);
  c.gravity_torque_nm = Q16::from_real(0.7);
  c.inertia_kgm2 = ltp::fx::Q<26>::from_real(0.02);
  c.coupled_momentum_nms = ltp::fx::Q24::from_real(0.001);
  c.model_torque_nm = Q16::from_real(-0.7);
  return c;
}

// Average instructions of JointModule::tick over `batches` batches of kCalls ticks, the host
// command refreshed between batches (outside the measurement) so the watchdog stays quiet.
uint64_t full_tick_x100(ltp::test::Report& report, ObserverKind observer, int32_t counts_per_16,
                        uint32_t batches, FrictionDynamics friction = FrictionDynamics::kStatic) {
  JointParameters p;
  p.observer = observer;
  p.friction_dynamics = friction;
  p.watchdog_timeout_us = 1000000;  // 4000 ticks: one batch
  JointModule joint;
  LTP_CHECK(report, joint.load_parameters(p) == ParameterError::kOk);
  static uint32_t tick = 0;
  static uint32_t n = 0;
  static int32_t speed = 0;
  static JointModule* j = nullptr;
  n = 0;
  speed = counts_per_16;
  j = &joint;
  joint.accept_host_command(host_command(), tick);
  joint.tick({0, Q16::zero(), ++tick});
  LTP_CHECK(report, joint.request_mode(Mode::kActiveLeadThrough) == ModeError::kOk);
  uint64_t sum = 0;
  for (uint32_t b = 0; b < batches; ++b) {
    joint.accept_host_command(host_command(), tick);
    sum += instructions_per_call_x100(
        [](uint32_t i) {
          ++n;
          ltp::test::keep(j->tick({static_cast<int32_t>(n) * speed / 16,
                                   Q16::from_raw(g_raw[i % kTable] >> 14), ++tick})
                              .raw());
        },
        kCalls);
  }
  LTP_CHECK(report, joint.state().mode == Mode::kActiveLeadThrough);
  LTP_CHECK(report, joint.state().fault_flags == 0);
  return (sum + batches / 2) / batches;
}

}  // namespace

int main() {
  ltp::test::Report report;
  ltp::test::SplitMix64 rng(7);
  for (uint32_t i = 0; i < kTable; ++i) {
    g_raw[i] = static_cast<int32_t>(rng.next_u32() >> 1) - (1 << 30);
  }
  ltp::board::instruction_counter_start();
  constexpr uint32_t kCalibrationIterations = 100000;
  const uint64_t measured = ltp::board::instruction_counter_calibrate(kCalibrationIterations);
  report.info_value("calibration_measured_instructions", static_cast<int64_t>(measured));
  LTP_CHECK(report, measured + 80 >= 2 * kCalibrationIterations &&
                        measured <= 2 * kCalibrationIterations + 80);

  // RAM per joint instance (bound 512 B, also a static_assert).
  report.info_value("sizeof_JointModule_bytes", static_cast<int64_t>(sizeof(JointModule)));

  // Full ticks.
  const uint64_t kalman_still =
      full_tick_x100(report, ObserverKind::kKalman, kCreepingCountsPer16, 4);
  const uint64_t kalman_moving =
      full_tick_x100(report, ObserverKind::kKalman, kMovingCountsPer16, 4);
  ltp::test::print_bench("tick_kalman_still", kalman_still);
  ltp::test::print_bench("tick_kalman_moving", kalman_moving);
  ltp::test::print_bench("tick_rfob_still", full_tick_x100(report, ObserverKind::kReactionForce,
                                                           kCreepingCountsPer16, 4));
  ltp::test::print_bench("tick_rfob_moving", full_tick_x100(report, ObserverKind::kReactionForce,
                                                            kMovingCountsPer16, 4));
  // The observer on the presliding friction model (the bundled robot configs' setting).
  const uint64_t presliding_still = full_tick_x100(
      report, ObserverKind::kKalman, kCreepingCountsPer16, 4, FrictionDynamics::kPresliding);
  const uint64_t presliding_moving = full_tick_x100(
      report, ObserverKind::kKalman, kMovingCountsPer16, 4, FrictionDynamics::kPresliding);
  ltp::test::print_bench("tick_kalman_presliding_still", presliding_still);
  ltp::test::print_bench("tick_kalman_presliding_moving", presliding_moving);
  LTP_CHECK(report, presliding_still <= 600 * 100 && presliding_moving <= 600 * 100);
  // Issue 3 asks for at most 600 instructions per full tick (aim 300). Measured 579 (still) and
  // 550 (moving) at the time of writing (docs/firmware.md has the breakdown): the bound is met,
  // the aim is not. The check is the bound itself (the measured figure plus 10 % would
  // be looser), so a tick that grows past it fails.
  report.info_value("issue_bound_instructions_per_tick", 600);
  LTP_CHECK(report, kalman_still <= 600 * 100 && kalman_moving <= 600 * 100);

  // Features, each on its own with the default parameters.
  static JointParameters p;
  static DerivedConstants k;
  LTP_CHECK(report, derive_constants(p, &k));
  static VelocityEstimator velocity;
  ltp::test::print_bench(
      "velocity_estimate",
      instructions_per_call_x100(
          [](uint32_t i) {
            ltp::test::keep(
                velocity.update(Q24::from_raw(g_raw[i % kTable] >> 8), k, p.tick_rate_hz).raw());
          },
          kCalls));
  ltp::test::print_bench("friction_two_sigmoid",
                         instructions_per_call_x100(
                             [](uint32_t i) {
                               const FrictionEstimate f = two_sigmoid_friction(
                                   p, k, Q20::from_raw(g_raw[i % kTable] >> 8));
                               ltp::test::keep(f.mean_nm.raw());
                               ltp::test::keep(f.uncertainty_nm.raw());
                             },
                             kCalls));
  ltp::test::print_bench(
      "friction_coulomb_viscous",
      instructions_per_call_x100(
          [](uint32_t i) {
            ltp::test::keep(coulomb_viscous_friction(p, k, Q20::from_raw(g_raw[i % kTable] >> 8))
                                .mean_nm.raw());
          },
          kCalls));
  static PreslidingFriction presliding;
  ltp::test::print_bench(
      "friction_presliding",
      instructions_per_call_x100(
          [](uint32_t i) {
            // A step of -2..+1 counts per tick (creeping, reversing) and a velocity from the table.
            ltp::test::keep(presliding
                                .update(static_cast<int32_t>(i & 3u) - 2,
                                        Q20::from_raw(g_raw[i % kTable] >> 8), p, k)
                                .raw());
          },
          kCalls));
  static DitherGenerator dither;
  dither.reset(k);
  ltp::test::print_bench("dither", instructions_per_call_x100(
                                       [](uint32_t) { ltp::test::keep(dither.step(k)); }, kCalls));
  static KalmanObserver kalman;
  ltp::test::print_bench(
      "observer_kalman",
      instructions_per_call_x100(
          [](uint32_t i) {
            ltp::test::keep(kalman
                                .update(Q24::from_raw(g_raw[i % kTable] >> 10),
                                        Q16::from_raw(g_raw[(i + 1) % kTable] >> 12), (i & 1) != 0,
                                        k)
                                .raw());
          },
          kCalls));
  static ReactionForceObserver rfob;
  ltp::test::print_bench(
      "observer_rfob",
      instructions_per_call_x100(
          [](uint32_t i) {
            ltp::test::keep(rfob.update(Q24::from_raw(g_raw[i % kTable] >> 10),
                                        Q16::from_raw(g_raw[(i + 1) % kTable] >> 12),
                                        p.rfob_cutoff_rad_s, k)
                                .raw());
          },
          kCalls));
  static ltp::fx::ScaleFactor factor = k.velocity_ki_per_tick2;
  ltp::test::print_bench("scale_factor_apply_wide",
                         instructions_per_call_x100(
                             [](uint32_t i) {
                               const int64_t v = factor.apply_wide(g_raw[i % kTable]);
                               ltp::test::keep(static_cast<int32_t>(v));
                               ltp::test::keep(static_cast<int32_t>(v >> 32));
                             },
                             kCalls));
  ltp::test::print_bench(
      "scale_factor_apply",
      instructions_per_call_x100(
          [](uint32_t i) { ltp::test::keep(factor.apply(g_raw[i % kTable])); }, kCalls));
  ltp::test::print_bench(
      "sigmoid",
      instructions_per_call_x100(
          [](uint32_t i) {
            ltp::test::keep(ltp::fx::sigmoid(Q16::from_raw(g_raw[i % kTable] >> 10)).raw());
          },
          kCalls));
  ltp::test::print_bench(
      "pd", instructions_per_call_x100(
                [](uint32_t i) {
                  ltp::test::keep(pd_torque(p, Q24::from_raw(g_raw[i % kTable] >> 6),
                                            Q24::from_raw(g_raw[(i + 1) % kTable] >> 6),
                                            Q20::from_raw(g_raw[(i + 2) % kTable] >> 8),
                                            Q20::from_raw(g_raw[(i + 3) % kTable] >> 8))
                                      .raw());
                },
                kCalls));
  return report.finish();
}
