// The joint module on fixed scripted inputs, built for the host and for the Cortex-M4 target:
// each configuration's stream of outputs (current and torque commands, tau_ext estimate,
// position, velocity, friction terms, dither level, mode, fault and status flags) goes into one
// OUT digest, and ctest requires the host's and the target's digests to be identical.
//
// The inputs are generated in integers only (SplitMix64 and integer trajectories), so both
// platforms feed the module exactly the same bits.
#include "ltp/joint/joint_module.hpp"
#include "support/report.hpp"

namespace {

using namespace ltp::joint;
using ltp::fx::Q16;
using ltp::fx::Q24;
using ltp::test::Digest;
using ltp::test::Report;
using ltp::test::SplitMix64;

struct Config {
  const char* label;
  uint32_t tick_rate_hz;
  ObserverKind observer;
  FrictionModel friction;
  uint32_t ticks;
};

// Signed random in [-range, range].
int32_t uniform(SplitMix64& rng, int32_t range) {
  return static_cast<int32_t>(rng.next_u32() % (2u * static_cast<uint32_t>(range) + 1u)) - range;
}

void run(Report& report, const Config& c) {
  JointParameters p;
  p.tick_rate_hz = c.tick_rate_hz;
  p.observer = c.observer;
  p.friction_model = c.friction;
  JointModule joint;
  LTP_CHECK(report, joint.load_parameters(p) == ParameterError::kOk);
  SplitMix64 rng(c.tick_rate_hz * 31u + static_cast<uint32_t>(c.observer) * 7u +
                 static_cast<uint32_t>(c.friction));
  Digest digest;
  // Position in counts as a Q16 fixed-point accumulator (counts * 2^16), velocity in counts per
  // tick * 2^16: phases of rest, creep, a triangle-wave velocity and noise.
  int64_t position_q16 = 1000 << 16;
  int64_t velocity_q16 = 0;
  const uint32_t host_period = c.tick_rate_hz / 1000u;
  uint32_t tick = 0xFFFFF000u;  // the board counter wraps during the run
  bool limits_ok = true;
  uint32_t modes_seen = 0;
  uint16_t faults_seen = 0;
  for (uint32_t k = 1; k <= c.ticks; ++k) {
    ++tick;
    const uint32_t phase = k % 20000u;
    if (phase < 3000u) {
      velocity_q16 = 0;
    } else if (phase < 6000u) {
      velocity_q16 = 1 << 12;  // 1/16 count per tick: deep in the stiction range
    } else if (phase < 14000u) {
      const int64_t ramp = static_cast<int64_t>(phase - 6000u);
      velocity_q16 = (ramp < 4000 ? ramp : 8000 - ramp) * 40;  // up to 2.4 counts per tick
    } else {
      velocity_q16 = -(int64_t{1} << 15);
    }
    position_q16 += velocity_q16 + uniform(rng, 1 << 13);
    const auto counts = static_cast<int32_t>(position_q16 >> 16);
    const Q16 current =
        Q16::from_raw(uniform(rng, 1 << 15) + ((k % 9973u) == 5000u ? (7 << 16) : 0));

    if (k % host_period == 0 && (k % 37000u) > 1000u) {  // a host lapse (1000 ticks) every 37000
      HostCommand h;
      h.position_ref_rad = Q24::from_raw(
          ltp::fx::saturate_i32(int64_t{joint.state().position_rad.raw()} + uniform(rng, 1 << 17)));
      h.velocity_ref_rad_s = Q20::from_raw(uniform(rng, 1 << 18));
      h.gravity_torque_nm = Q16::from_raw(uniform(rng, 3 << 16));
      // The values of the Q20/Q16 formats these vectors were made with, in today's Q26/Q24.
      h.inertia_kgm2 = ltp::fx::convert<26>(Q20::from_raw((1 << 14) + uniform(rng, 1 << 12)));
      h.coupled_momentum_nms = ltp::fx::convert<24>(Q16::from_raw(uniform(rng, 1 << 7)));
      h.model_torque_nm = Q16::from_raw(uniform(rng, 3 << 16));
      h.sequence = static_cast<uint16_t>(k);
      const CommandError e = joint.accept_host_command(h, tick);
      digest.add_u32(static_cast<uint32_t>(e));
      const uint32_t dice = rng.next_u32() % 1000u;
      if (dice < 8) {
        digest.add_u32(static_cast<uint32_t>(joint.request_mode(static_cast<Mode>(1 + dice % 4))));
      } else if (dice < 9) {
        digest.add_u32(static_cast<uint32_t>(joint.request_mode(Mode::kSafeStop)));
      } else if (dice < 14) {
        digest.add_u32(static_cast<uint32_t>(joint.rearm()));
      }
    }
    const Q16 out = joint.tick({counts, current, tick});
    const JointState s = joint.state();
    const TickTerms& t = joint.terms();
    digest.add_i32(out.raw());
    digest.add_i32(t.torque_command_nm.raw());
    digest.add_i32(s.external_torque_nm.raw());
    digest.add_i32(s.position_rad.raw());
    digest.add_i32(s.velocity_rad_s.raw());
    digest.add_i32(t.friction_mean_nm.raw());
    digest.add_i32(t.friction_uncertainty_nm.raw());
    digest.add_i32(t.dither_nm.raw());
    digest.add_i32(t.pd_nm.raw());
    digest.add_u32((uint32_t{static_cast<uint8_t>(s.mode)} << 24) | (uint32_t{s.fault_flags} << 8) |
                   s.status_flags);
    modes_seen |= 1u << static_cast<uint8_t>(s.mode);
    faults_seen = static_cast<uint16_t>(faults_seen | s.fault_flags);
    limits_ok = limits_ok && out <= p.current_limit_a && out >= ltp::fx::neg(p.current_limit_a);
  }
  LTP_CHECK(report, limits_ok);
  // The script reaches every mode and the watchdog and overcurrent faults.
  LTP_CHECK(report, modes_seen == 0x3Fu);
  LTP_CHECK(report,
            (faults_seen & fault::kWatchdog) != 0 && (faults_seen & fault::kOvercurrent) != 0);
  report.out(c.label, digest);
}

}  // namespace

int main() {
  Report report;
  const Config configs[] = {
      {"kalman_sigmoid_4k", 4000, ObserverKind::kKalman, FrictionModel::kTwoSigmoid, 80000},
      {"rfob_sigmoid_4k", 4000, ObserverKind::kReactionForce, FrictionModel::kTwoSigmoid, 80000},
      {"kalman_coulomb_1k", 1000, ObserverKind::kKalman, FrictionModel::kCoulombViscous, 40000},
      {"rfob_coulomb_20k", 20000, ObserverKind::kReactionForce, FrictionModel::kCoulombViscous,
       80000},
      {"kalman_none_20k", 20000, ObserverKind::kKalman, FrictionModel::kNone, 80000},
  };
  for (const Config& c : configs) run(report, c);
  return report.finish();
}
