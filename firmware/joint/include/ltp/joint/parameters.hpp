// The joint module's parameter block: every tunable of one joint in one struct of fixed-point
// fields, its range checks, and a versioned little-endian byte form that the CAN protocol
// carries as an opaque (chunked, CRC-protected) block.
//
// Defaults: a wrist-class joint. From the papers: epsilon = 0.8, dither 15 Hz at 20 % of the
// Coulomb friction (seed 000); the motor's torque constant 0.01121 Nm/A (seed 001's Maxon
// EC-max22: its Kn = 0.213 Nm/A is measured behind the 19:1 gear), Coulomb 0.02 Nm with a
// linear zone below 1 deg/s, viscous 1.50e-3 Nm s/rad (seed 001). The gear is a 100:1
// harmonic drive, not seed 001's 19:1, so that the motor reaches the wrist's 4 Nm at 3.6 A. Seed
// 000 publishes the shape
// of its two-sigmoid model but no numbers: the sigmoid values below are plausible choices for
// a harmonic-drive wrist, and so are the limits, PD gains and estimator bandwidths (each is
// commented). The Kalman gains are the closed-form stationary gains of the 2-state filter for
// the noise intensities given next to them (docs/firmware.md); the host designs real ones.
#pragma once

#include <cstddef>
#include <cstdint>

#include "ltp/fx/q.hpp"
#include "ltp/joint/observer_kind.hpp"

namespace ltp::joint {

using fx::Q;
using fx::Q16;
using fx::Q24;
using fx::Q30;
using Q20 = fx::Q<20>;  // velocities [rad/s] (+-2048, step 9.5e-7), inertias [kg m^2]
using Q12 = fx::Q<12>;  // observer gains [1/s], [1/s^2] (+-524288, step 2.4e-4)
using Q8 = fx::Q<8>;    // stiffnesses [Nm/rad] (+-8388608, step 0.0039)

enum class FrictionModel : uint32_t {
  kNone = 0,
  kTwoSigmoid = 1,      // seed 000, section II-B
  kCoulombViscous = 2,  // seed 001, section 2.3: Coulomb with a linear zone, plus viscous
};

// Whether the friction model (friction_model) is used as it is, a function of velocity, or
// with a presliding state. The one estimate serves the feedforward and the observer.
enum class FrictionDynamics : uint32_t {
  kStatic = 0,      // the static model's mean (seed 000: zero at rest, whatever holds the joint)
  kPresliding = 1,  // the static model's sliding band with a bristle state (friction.hpp)
};

// X-macro of the fields in serialization order, by name: the struct's byte form, the
// ParameterError of each field (k_<name>) and the field count are all generated from this one
// list, so they cannot disagree.
#define LTP_JOINT_PARAMETER_FIELDS(X) \
  X(tick_rate_hz)                     \
  X(encoder_counts_per_rev)           \
  X(encoder_zero_counts)              \
  X(torque_constant_nm_a)             \
  X(gear_ratio)                       \
  X(torque_limit_nm)                  \
  X(current_limit_a)                  \
  X(current_fault_a)                  \
  X(velocity_limit_rad_s)             \
  X(position_min_rad)                 \
  X(position_max_rad)                 \
  X(velocity_bandwidth_rad_s)         \
  X(friction_model)                   \
  X(sigmoid_coulomb_min_nm)           \
  X(sigmoid_coulomb_max_nm)           \
  X(sigmoid_slope_s_rad)              \
  X(sigmoid_width_rad_s)              \
  X(sigmoid_viscous_nms_rad)          \
  X(coulomb_nm)                       \
  X(coulomb_linear_zone_rad_s)        \
  X(viscous_nms_rad)                  \
  X(friction_dynamics)                \
  X(presliding_stiffness_nm_rad)      \
  X(stiction_excess_nm)               \
  X(stribeck_velocity_rad_s)          \
  X(friction_feedforward_fraction)    \
  X(motion_on_velocity_rad_s)         \
  X(motion_off_velocity_rad_s)        \
  X(dither_frequency_mhz)             \
  X(dither_fraction)                  \
  X(observer)                         \
  X(kalman_k1_low_speed_per_s)        \
  X(kalman_k2_low_speed_per_s2)       \
  X(kalman_k1_high_speed_per_s)       \
  X(kalman_k2_high_speed_per_s2)      \
  X(kalman_switch_velocity_rad_s)     \
  X(rfob_cutoff_rad_s)                \
  X(kp_nm_rad)                        \
  X(kd_nms_rad)                       \
  X(watchdog_timeout_us)              \
  X(safe_stop_damping_nms_rad)        \
  X(safe_stop_torque_limit_nm)        \
  X(wire_torque_lsb_exponent)         \
  X(wire_momentum_lsb_exponent)       \
  X(wire_inertia_min_exponent)

struct JointParameters {
  uint32_t tick_rate_hz = 4000;  // 1000 .. 20000
  uint32_t encoder_counts_per_rev =
      16384 * 100;  // joint-side counts per joint turn: 4096-line quadrature on the motor, 100:1
  int32_t encoder_zero_counts = 0;                          // counts at q = 0
  Q24 torque_constant_nm_a = Q24::from_real(0.213 / 19.0);  // motor side: 0.01121 Nm/A (seed 001)
  Q16 gear_ratio = Q16::from_real(100.0);           // harmonic drive (plausible for a wrist)
  Q16 torque_limit_nm = Q16::from_real(4.0);        // joint side (plausible); 1.121 Nm/A x 3.57 A
  Q16 current_limit_a = Q16::from_real(4.0);        // command saturation: 4.48 Nm at the joint
  Q16 current_fault_a = Q16::from_real(6.0);        // measured current above this latches a fault
  Q20 velocity_limit_rad_s = Q20::from_real(6.98);  // 400 deg/s (YuMi wrist)
  Q24 position_min_rad = Q24::from_real(-2.94);     // -168.5 deg (YuMi joint 1)
  Q24 position_max_rad = Q24::from_real(2.94);
  Q16 velocity_bandwidth_rad_s = Q16::from_real(200.0);  // tracking velocity estimator (plausible)
  FrictionModel friction_model = FrictionModel::kTwoSigmoid;
  Q16 sigmoid_coulomb_min_nm = Q16::from_real(-0.30);                    // tau_C,min (plausible)
  Q16 sigmoid_coulomb_max_nm = Q16::from_real(0.30);                     // tau_C,max
  Q16 sigmoid_slope_s_rad = Q16::from_real(150.0);                       // A
  Q20 sigmoid_width_rad_s = Q20::from_real(0.01);                        // B
  Q24 sigmoid_viscous_nms_rad = Q24::from_real(0.05);                    // c
  Q16 coulomb_nm = Q16::from_real(0.02);                                 // seed 001
  Q20 coulomb_linear_zone_rad_s = Q20::from_real(0.017453292519943295);  // 1 deg/s, seed 001
  Q24 viscous_nms_rad = Q24::from_real(1.50e-3);  // 2.62e-5 Nm/(deg/s), seed 001
  // Presliding extension of the static model (friction.hpp): the
  // bristle stiffness sigma0 (a harmonic drive's presliding: the Coulomb level reached within
  // about 1e-4 rad, plausible), the breakaway torque's excess over the sliding level and the
  // speed over which it fades (Stribeck; 1.4 x Coulomb within 0.015 rad/s, facts.md's range).
  FrictionDynamics friction_dynamics = FrictionDynamics::kStatic;
  Q8 presliding_stiffness_nm_rad = Q8::from_real(3000.0);
  Q16 stiction_excess_nm = Q16::from_real(0.12);
  Q20 stribeck_velocity_rad_s = Q20::from_real(0.015);
  Q30 friction_feedforward_fraction = Q30::from_real(0.8);  // epsilon, seed 000
  Q20 motion_on_velocity_rad_s = Q20::from_real(0.02);      // "moving" above this ...
  Q20 motion_off_velocity_rad_s = Q20::from_real(0.01);     // ... until below this (hysteresis)
  uint32_t dither_frequency_mhz = 15000;                    // 15 Hz, seed 000
  Q30 dither_fraction = Q30::from_real(0.2);  // of the modelled Coulomb friction, seed 000
  ObserverKind observer = ObserverKind::kKalman;
  // Stationary gains of the ARE (19) in closed form (docs/firmware.md): k2 = sqrt(Q_tau / R),
  // k1 = sqrt(Q_p / R + 2 k2), with R = 1e-6 (Nms)^2 s, Q_tau = 1 Nm^2/s, and Q_p = 1e-3 Nm^2 s
  // below the switch velocity (friction most uncertain), 1e-4 above: k2 = 1000 1/s^2 (observer
  // natural frequency 31.6 rad/s), k1 = sqrt(3000) and sqrt(2100) 1/s (damping 0.87 and 0.72).
  Q12 kalman_k1_low_speed_per_s = Q12::from_real(54.772);
  Q12 kalman_k2_low_speed_per_s2 = Q12::from_real(1000.0);
  Q12 kalman_k1_high_speed_per_s = Q12::from_real(45.826);
  Q12 kalman_k2_high_speed_per_s2 = Q12::from_real(1000.0);
  Q20 kalman_switch_velocity_rad_s = Q20::from_real(0.05);
  Q16 rfob_cutoff_rad_s = Q16::from_real(50.0);  // g of seed 001's filter (plausible)
  Q16 kp_nm_rad = Q16::from_real(40.0);          // plausible for this joint
  Q16 kd_nms_rad = Q16::from_real(0.8);
  uint32_t watchdog_timeout_us = 20000;  // 20 ms
  Q16 safe_stop_damping_nms_rad = Q16::from_real(1.0);
  Q16 safe_stop_torque_limit_nm = Q16::from_real(2.0);
  // How this joint's values are scaled on the CAN wire (protocol::WireScales; the node
  // checks their ranges, the module does not use them): torque 2^-10 Nm for the 4 Nm limit
  // (<= 1/4000 of it), coupled momentum 2^-18 N m s, inertia 4.9e-4 .. 0.125 kg m^2.
  // int8 in RAM (the module's 512 bytes), 4 bytes in the block like every field.
  int8_t wire_torque_lsb_exponent = -10;
  int8_t wire_momentum_lsb_exponent = -18;
  int8_t wire_inertia_min_exponent = -11;
};

// Ranges of the wire_* fields (validate()).
inline constexpr int8_t kWireTorqueLsbExponentMin = -16, kWireTorqueLsbExponentMax = 0;
inline constexpr int8_t kWireMomentumLsbExponentMin = -24, kWireMomentumLsbExponentMax = -7;
inline constexpr int8_t kWireInertiaMinExponentMin = -17, kWireInertiaMinExponentMax = -3;

// The result of validation or loading: kOk, or the first bad field, or a problem of the
// byte form or of the moment of loading.
enum class ParameterError : uint8_t {
  kOk = 0,
#define LTP_JOINT_PARAMETER_ERROR(name) k_##name,
  LTP_JOINT_PARAMETER_FIELDS(LTP_JOINT_PARAMETER_ERROR)
#undef LTP_JOINT_PARAMETER_ERROR
      kWrongVersion,  // byte form of another version
  kWrongLength,       // byte form shorter or longer than this version's
  kJointActive,       // parameters load only while the joint is off or in safe stop
  kNotRepresentable,  // a derived constant does not fit its format (validate()'s ranges exclude
                      // it; the check stays so that a future range change cannot load garbage)
};

// "ok", the field's name ("tick_rate_hz", ...), or what is wrong with the block.
const char* parameter_error_name(ParameterError error);

// Range-checks every field, in order; returns the first bad one. Ranges are in
// docs/firmware.md and next to each check.
ParameterError validate(const JointParameters& p);

// Byte form: [version u8][field count u8][reserved u16 = 0] then each field as 4 bytes,
// little-endian (a Q field's raw int32, an unsigned or enum field as uint32).
inline constexpr uint8_t kParameterFormatVersion =
    3;  // 2: the presliding friction fields; 3: wire scales
inline constexpr size_t kParameterFieldCount = 0
#define LTP_JOINT_PARAMETER_COUNT(name) +1
    LTP_JOINT_PARAMETER_FIELDS(LTP_JOINT_PARAMETER_COUNT);
#undef LTP_JOINT_PARAMETER_COUNT
inline constexpr size_t kParameterBlockBytes = 4 + 4 * kParameterFieldCount;
static_assert(kParameterBlockBytes <= 256, "the parameter block must fit the protocol's 256 bytes");

// Writes the block into out (capacity at least kParameterBlockBytes); returns the bytes written,
// or 0 if out is too small.
size_t serialize(const JointParameters& p, uint8_t* out, size_t capacity);

// Parses and validates; on success writes *out and returns kOk, otherwise leaves *out untouched.
ParameterError deserialize(const uint8_t* bytes, size_t length, JointParameters* out);

}  // namespace ltp::joint
