// The per-joint module of the motor board: one instance per joint owns all of that joint's
// state (nothing static, nothing shared between joints). Each control tick the board calls
// tick() with its fast signals and gets the motor current command; between ticks the CAN side
// hands in the latest host command with the tick at which it arrived, mode requests, re-arm
// and parameter blocks, and reads the state report. Independent of the CAN codec.
//
// Per tick (docs/firmware.md): time base check, encoder unwrap, velocity estimate, limits and
// watchdog, friction model, dither, observer of tau_ext, PD, torque composition by mode,
// saturation, conversion to current. All fixed point, constant work per tick: the same
// branches run whatever the values (only the mode and model selectors choose code paths).
#pragma once

#include <cstdint>

#include "ltp/joint/derived_constants.hpp"
#include "ltp/joint/dither.hpp"
#include "ltp/joint/friction.hpp"
#include "ltp/joint/observers.hpp"
#include "ltp/joint/parameters.hpp"
#include "ltp/joint/pd.hpp"
#include "ltp/joint/velocity_estimator.hpp"

namespace ltp::joint {

enum class Mode : uint8_t {
  kOff = 0,                 // zero current
  kPassiveLeadThrough = 1,  // gravity + friction feedforward + dither, no PD
  kActiveLeadThrough = 2,   // passive + PD on the host's admittance references
  kPositionHold = 3,        // gravity + friction feedforward + PD on references
  kTrajectoryReplay = 4,    // same torque law as hold; references move
  kSafeStop =
      5,  // gravity (agreeing host terms only) minus damping, torque-limited; left only by rearm()
};

// Latched fault flags (cleared only by rearm()). Every flag but kBadHostCommand puts the joint
// into safe stop when it is raised.
namespace fault {
inline constexpr uint16_t kWatchdog = 1u << 0;     // host data older than the timeout
inline constexpr uint16_t kTimeBase = 1u << 1;     // board tick counter stalled or jumped
inline constexpr uint16_t kOvercurrent = 1u << 2;  // measured |current| above current_fault_a
inline constexpr uint16_t kOverspeed = 1u << 3;    // |velocity| above velocity_limit_rad_s
inline constexpr uint16_t kPositionLimit =
    1u << 4;  // position outside the soft limits in a torque mode
inline constexpr uint16_t kBadHostCommand = 1u << 5;  // a host command was rejected (reported only)
// The encoder moved more in one tick than twice the velocity limit allows: no motion of the
// joint does that (a glitched or slipped encoder, a wiring fault). Stops the joint in that
// tick, before the PD acts on the false position.
inline constexpr uint16_t kEncoderJump = 1u << 6;
// The measured current stayed frozen (the same raw value tick after tick) while the current
// command moved by more than a fraction of the limit: a stuck or disconnected sensor. The
// observer would take the frozen value for the motor's torque. Detected outside the tick, by
// the board's node (node/joint_node.hpp), and latched with latch_fault().
inline constexpr uint16_t kCurrentSensor = 1u << 7;
inline constexpr uint16_t kStopMask = kWatchdog | kTimeBase | kOvercurrent | kOverspeed |
                                      kPositionLimit | kEncoderJump | kCurrentSensor;
}  // namespace fault

// Status flags of the last tick (not latched).
namespace status {
inline constexpr uint8_t kMoving = 1u << 0;  // velocity above the motion threshold (hysteresis)
inline constexpr uint8_t kDitherActive = 1u << 1;    // dither added this tick
inline constexpr uint8_t kTorqueLimited = 1u << 2;   // torque command saturated at the limit
inline constexpr uint8_t kCurrentLimited = 1u << 3;  // current command saturated at the limit
inline constexpr uint8_t kHighSpeedGains = 1u << 4;  // Kalman high-speed gain set in use
}  // namespace status

// What the board measures, once per tick.
struct BoardInputs {
  int32_t encoder_counts = 0;  // joint-side counter; may wrap modulo 2^32 (unwrapped here)
  Q16 motor_current_a{};       // measured motor current
  uint32_t tick_count = 0;     // board time base: +1 per control tick, wraps modulo 2^32
};

// The host's per-cycle content (the contract between firmware, protocol and host). The most
// negative raw value of any field (INT32_MIN) means "no value": the command is rejected.
struct HostCommand {
  Q24 position_ref_rad{};
  Q20 velocity_ref_rad_s{};
  Q16 gravity_torque_nm{};     // G_i(q)
  Q<26> inertia_kgm2{};        // M_ii(q), > 0 (+-32 kg m^2, step 1.5e-8: a light wrist keeps 0.1 %)
  Q24 coupled_momentum_nms{};  // sum_{j != i} M_ij qd_j (+-128 N m s, step 6e-8)
  Q16 model_torque_nm{};       // Kalman: (C^T qd)_i - G_i; RFOB: -(c_g)_i - G_i
  uint16_t sequence = 0;
};

// In safe stop a joint takes a new gravity term only from a reference whose position is within
// this of the position it measures: the host's reference in safe stop is the position it heard
// from the joint (coordinator.cpp), so one further off was computed from another state (spoofed,
// implausible, stale) or is not the host's. 0.05 rad: a joint falling or pushed at 1 rad/s moves
// 0.03 rad in the host's cycle and latency (30 ms).
inline constexpr Q24 kSafeStopGravityAgreementRad = Q24::from_real(0.05);

// The joint's report to the host.
struct JointState {
  Q24 position_rad{};
  Q20 velocity_rad_s{};
  Q16 motor_torque_nm{};     // measured current times Kt and gear ratio, joint side
  Q16 external_torque_nm{};  // estimated tau_ext
  Mode mode = Mode::kOff;
  uint16_t fault_flags = 0;
  uint8_t status_flags = 0;
  uint16_t host_sequence = 0;  // sequence of the last accepted host command
  uint32_t joint_counter = 0;  // ticks run since construction
};

// The torque terms of the last tick, for tests, benchmarks and tuning.
struct TickTerms {
  Q16 gravity_nm{};
  Q16 friction_mean_nm{};
  Q16 friction_uncertainty_nm{};
  Q16 friction_feedforward_nm{};
  Q16 dither_nm{};
  Q16 pd_nm{};
  Q16 torque_command_nm{};      // after saturation
  Q16 current_command_a{};      // after saturation
  bool dither_positive = true;  // level of the free-running dither wave
};

enum class CommandError : uint8_t {
  kOk = 0,
  kMissingValue,         // a field holds the "no value" sentinel
  kPositionOutOfLimits,  // position_ref outside the soft limits
  kVelocityOutOfLimits,  // |velocity_ref| above the velocity limit
  kGravityOutOfLimits,   // |gravity| above the torque limit
  kInertiaNotPositive,   // inertia <= 0
};

enum class ModeError : uint8_t {
  kOk = 0,
  kInSafeStop,          // only rearm() leaves safe stop
  kNoFreshHostCommand,  // the requested mode needs host data younger than the watchdog timeout
  kNotInSafeStopOrOff,  // rearm() is for safe stop (or off, to clear reported faults)
  kFaultPersists,       // rearm(): a limit is still exceeded
  kUnknownMode,
  kOutsidePositionLimits,  // a torque mode was requested while the joint is beyond its soft limits
};

class JointModule {
 public:
  JointModule();  // default parameters, mode off

  // Validates, derives and activates a block; on any error the active block stays. Loading
  // resets the estimators (a new tick rate or gain set starts from the next sample).
  ParameterError load_parameters(const JointParameters& p);
  const JointParameters& parameters() const { return params_; }
  // A fault detected outside the tick (the node's sensor checks): latched like the tick's own,
  // and a stopping one puts the joint in safe stop at once. A rearm clears it.
  void latch_fault(uint16_t flags);

  // The newest host command and the board tick at which it arrived. A rejected command changes
  // nothing but the kBadHostCommand flag: the previous one stays, and so does its age.
  CommandError accept_host_command(const HostCommand& command, uint32_t arrival_tick);

  ModeError request_mode(Mode mode);
  // Leaves safe stop (to off) and clears the latched faults, if the host data is fresh and
  // neither the current nor the velocity limit is exceeded now. A joint beyond its soft position
  // limits may be re-armed (to off, where it applies no torque and can be moved back by hand);
  // no torque mode can be requested until it is back inside (kOutsidePositionLimits).
  ModeError rearm();

  // One control tick: returns the motor current command [A].
  Q16 tick(const BoardInputs& in);

  JointState state() const { return state_; }
  const TickTerms& terms() const { return terms_; }

 private:
  bool host_fresh() const;
  uint16_t limit_faults(Q24 position, Q20 velocity, Q16 current, bool check_position) const;
  bool inside_position_limits(Q24 position) const;
  void enter_safe_stop() { state_.mode = Mode::kSafeStop; }

  JointParameters params_;
  DerivedConstants k_{};
  VelocityEstimator velocity_;
  DitherGenerator dither_;
  KalmanObserver kalman_;
  PreslidingFriction presliding_;  // used when friction_dynamics is kPresliding
  ReactionForceObserver rfob_;

  HostCommand command_{};
  bool have_command_ = false;
  uint32_t command_tick_ = 0;

  bool started_ = false;
  uint32_t last_tick_count_ = 0;
  int32_t last_encoder_counts_ = 0;
  int64_t encoder_counts_ = 0;  // unwrapped
  Q16 last_measured_current_{};

  JointState state_{};
  TickTerms terms_{};
};

// RAM per joint instance: at most 512 bytes, so that a board runs several joints in its RAM
// budget (docs/firmware.md, footprint).
static_assert(sizeof(JointModule) <= 512, "a joint module instance must fit in 512 bytes of RAM");

}  // namespace ltp::joint
