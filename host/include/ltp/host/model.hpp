// The robot model: an immutable description of a kinematic tree of 1-DOF joints, loaded once
// (see model_loader.hpp) and shared by every algorithm. Per-state results live in a separate,
// preallocated Data (dynamics.hpp), Pinocchio-style: algo(model, data, q, qd).
//
// Coordinates. A fixed-base robot has one coordinate per actuated joint. A floating base adds
// virtual coordinates in front of them, in this order:
//   planar  (3): x [m], y [m], yaw [rad] of the base in the world's x-y plane
//   spatial (6): x, y, z [m], then yaw, pitch, roll [rad] (z-y'-x'' Euler angles), singular at
//                pitch = +-pi/2: the base must stay away from that attitude
// The base body's inertia sits on the last virtual coordinate; the arm's joints follow.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "ltp/host/spatial.hpp"
#include "ltp/joint/observer_kind.hpp"

namespace ltp::host {

// Largest number of coordinates any model may have: a dual-arm robot (14 joints) on a spatial
// floating base (6) with room to spare. Data and the per-cycle algorithms use it as the fixed
// capacity of every vector and matrix so that nothing is allocated per cycle.
inline constexpr int kMaxCoordinates = 24;

enum class BaseKind { fixed, planar, spatial };
enum class JointKind { revolute, prismatic };

// The friction model of one joint, as identified for it. The board evaluates it; the host keeps
// it for the observer design, the simulator and the parameter download.
struct FrictionModel {
  enum class Kind {
    none,
    // seed 001: Coulomb torque with a linear zone |qd| < linear_zone_rad_s, plus viscous
    coulomb_viscous,
    // seed 000 eqs. (6)-(7): mean of two sigmoids between coulomb_min and coulomb_max, slope
    // sigmoid_slope_s_rad (A), half width sigmoid_offset_rad_s (B), plus viscous (c)
    two_sigmoid,
    // Gaz et al. 2019: phi1 / (1 + exp(-phi2 (qd + phi3))) - phi1 / (1 + exp(-phi2 phi3))
    gaz_sigmoid,
  };
  Kind kind = Kind::none;
  double coulomb_nm = 0.0;
  double linear_zone_rad_s = 0.0;
  double viscous_nm_s_rad = 0.0;
  double coulomb_min_nm = 0.0;
  double coulomb_max_nm = 0.0;
  double sigmoid_slope_s_rad = 0.0;
  double sigmoid_offset_rad_s = 0.0;
  double phi1_nm = 0.0;
  double phi2_s_rad = 0.0;
  double phi3_rad_s = 0.0;
  // Presliding (optional, coulomb_viscous and two_sigmoid only): the bristle the boards'
  // observers model while a joint sticks (firmware/joint friction.hpp). stiffness_nm_rad is
  // the presliding stiffness sigma0 (torque per radian of deflection before sliding),
  // breakaway_nm the static friction (at least the sliding Coulomb level), stribeck_velocity
  // the speed over which it falls to the sliding level.
  struct Presliding {
    double stiffness_nm_rad = 0.0;
    double breakaway_nm = 0.0;
    double stribeck_velocity_rad_s = 0.0;
  };
  std::optional<Presliding> presliding;

  // Half the sliding band: the Coulomb level of coulomb_viscous, (max - min) / 2 of two_sigmoid.
  double sliding_half_band_nm() const;

  // Mean friction torque [Nm] at velocity qd (opposing motion is positive for qd > 0).
  double torque_nm(double velocity_rad_s) const;
  // What a board running this model estimates in steady motion at qd (qd != 0): torque_nm
  // without presliding; with it, the bristle at the band's edge in the direction of motion
  // plus the breakaway excess as the boards fade it (linearly, gone at twice the Stribeck
  // velocity: firmware/joint friction.hpp) plus viscous. The friction identification through
  // ltpd adds the boards' estimate of tau_ext to this (docs/identification.md).
  double steady_torque_nm(double velocity_rad_s) const;
};

// Which estimator of tau_ext the joint's board runs: the board's own enum (the value the
// parameter block carries), not a host copy of it.
using ObserverKind = joint::ObserverKind;

// Noise intensities of the seed 000 Kalman filter (continuous time), for the two velocity
// levels of the friction uncertainty, and the reaction force observer's cut-off.
struct ObserverDesign {
  ObserverKind kind = ObserverKind::kKalman;
  double process_noise_still = 1.0;   // Q_p [Nm^2 s] below moving_threshold_rad_s
  double process_noise_moving = 0.1;  // Q_p [Nm^2 s] above it
  double torque_noise = 10.0;         // Q_tau [Nm^2 / s]: how fast tau_ext may wander
  double measurement_noise = 1e-4;    // R [(Nm s)^2 s] of the momentum measurement
  double moving_threshold_rad_s = 0.02;
  double cutoff_rad_s = 50.0;  // g of the reaction force observer
};

// What URDF does not hold about an actuated joint.
struct ActuatorConfig {
  int can_node_id = 0;
  double torque_constant_nm_per_a = 0.1;  // motor side
  double gear_ratio = 100.0;              // motor turns per joint turn
  // The motor's rotor (and first gear stage) inertia about its own axis, motor side. Its
  // reflection N^2 J_rotor, the armature, is added to M's diagonal (see dynamics.hpp): on a
  // 100:1 harmonic drive a 2e-7 kg m^2 rotor reflects 0.002 kg m^2, 20 times a small wrist
  // link's own inertia. URDF has no field for it; motor datasheets give it.
  double rotor_inertia_kgm2 = 0.0;
  // The drive's current limit and the encoder's counts per joint turn: what a board's
  // parameter block needs besides the models (board_parameters.hpp). Optional: the simulators
  // read them off their plant; ltpd refuses to configure a board without them.
  std::optional<double> current_limit_a;
  std::optional<int64_t> encoder_counts_per_rev;
  FrictionModel friction;
  ObserverDesign observer;

  double armature_kgm2() const { return gear_ratio * gear_ratio * rotor_inertia_kgm2; }
};

struct JointLimits {
  double position_min_rad = -std::numeric_limits<double>::infinity();
  double position_max_rad = std::numeric_limits<double>::infinity();
  double velocity_max_rad_s = std::numeric_limits<double>::infinity();
  double torque_max_nm = std::numeric_limits<double>::infinity();
};

// Rigid body carried by a joint (its child link with every link fixed to it), in the joint's
// own frame.
struct Body {
  double mass_kg = 0.0;
  Vector3 com_m = Vector3::Zero();
  Matrix3 inertia_com_kgm2 = Matrix3::Zero();
};

struct Joint {
  std::string name;
  JointKind kind = JointKind::revolute;
  int parent = -1;  // index of the parent joint, -1 for the root (world or fixed base)
  // Placement of this joint's frame in its parent joint's frame at zero displacement.
  Matrix3 placement_rotation = Matrix3::Identity();
  Vector3 placement_translation_m = Vector3::Zero();
  Vector3 axis = Vector3::UnitZ();  // unit, in this joint's frame
  Body body;
  JointLimits limits;
  bool is_base_coordinate = false;  // a floating base's virtual coordinate
  ActuatorConfig actuator;          // meaningful for actuated joints only
};

// A named frame (every URDF link) rigidly attached to a joint's body.
struct Frame {
  std::string name;
  int joint = -1;                          // -1: attached to the world (the fixed base's root link)
  Matrix3 rotation = Matrix3::Identity();  // in the joint's frame
  Vector3 translation_m = Vector3::Zero();
  int depth = 0;  // number of URDF joints (fixed ones included) from the root link
};

// How the joint boards are tuned (the robot config's optional `board:` section): what
// host::board_parameters() turns, with each joint's drive hardware and identified models, into
// the parameter block the board runs. The tick rate is the config's board_tick_s.
struct BoardTuning {
  uint32_t tick_rate_hz = 4000;
  // PD on (q_ref, qd_ref): kp = M w^2, kd = 2 zeta w M with M the joint's inertia at the
  // posture the blocks are sized at plus the reflected rotor inertia (plausible; seed 000 gives
  // no gains).
  double pd_bandwidth_rad_s = 30.0;
  double pd_damping_ratio = 1.0;
  // Explicit PD gains for every joint instead of the bandwidth rule (a paper's published gains,
  // e.g. seed 001's Figure 8 experiment). Both or neither; board_parameters() checks.
  std::optional<double> kp_nm_rad;
  std::optional<double> kd_nms_rad;
  // Bandwidth of the board's velocity estimator (a type-2 tracking loop, group delay 2 / w).
  // The observer compares the momentum formed from this velocity with the integral of the
  // torques, which have no such delay: the lag turns every fast change of the motor torque
  // into estimate error, about (2 / w) d(tau_motor)/dt (docs/results.md measures it). Empty:
  // default_velocity_bandwidth_rad_s(tick_rate_hz).
  std::optional<double> velocity_bandwidth_rad_s;
  double dither_fraction = 0.2;                // of the modelled Coulomb friction (seed 000)
  double friction_feedforward_fraction = 0.8;  // epsilon (seed 000)
  // The board's host watchdog: no valid reference for this long and the joint stops (safe
  // stop). 20 ms is the firmware's default; a slow host (an emulated VM) needs more.
  double watchdog_timeout_ms = 20.0;
  // The posture (actuated joints) at which ltpd sizes the PD gains (kp = M_ii w^2); empty: every
  // joint at 0, clamped into its limits. The gains are then right near this posture and stiffer
  // or softer elsewhere as M_ii changes, so give the working posture.
  std::vector<double> sizing_posture_rad;
};

// The velocity estimator's bandwidth when the config gives none: a quarter of the tick rate
// (per-tick loop gain 2 w / f = 0.5, inside the discrete loop's stable range; the firmware
// accepts up to f / 2), at most 1000 rad/s (2 ms of delay; beyond it the estimate's error no
// longer falls, docs/results.md "Velocity lag").
double default_velocity_bandwidth_rad_s(uint32_t tick_rate_hz);

// A tool carried by the arm, as a point mass (what `identify gravity` measures).
struct Payload {
  double mass_kg = 0.0;
  Vector3 com_m = Vector3::Zero();  // in the frame below
  int frame = -1;                   // index into Model::frames
};

struct Model {
  std::string name;
  std::string source;  // the file it was loaded from
  BaseKind base = BaseKind::fixed;
  int base_coordinates = 0;   // 0, 3 or 6: the first coordinates of q
  std::vector<Joint> joints;  // topological order: parent index < own index
  std::vector<Frame> frames;
  int end_effector_frame = -1;  // the deepest frame (fixed children included)
  Vector3 gravity_m_s2{0.0, 0.0, -9.81};
  double board_tick_s = 1e-3;  // the joints' control and observer tick
  double host_cycle_s = 1e-3;  // the host's admittance cycle
  BoardTuning board;           // a loaded config sets tick_rate_hz = 1 / board_tick_s
  // The tool at the flange (the config's `payload:`), already added to its frame's body; kept
  // to say what was added. Empty: none configured.
  std::optional<Payload> payload;

  int coordinates() const { return static_cast<int>(joints.size()); }
  int actuated_joints() const { return coordinates() - base_coordinates; }
  const Joint& actuated(int i) const {
    return joints[static_cast<std::size_t>(base_coordinates + i)];
  }
  // Index of the frame called name, or -1.
  int find_frame(const std::string& frame_name) const;
  // True if joint a is joint b or one of its ancestors.
  bool supports(int a, int b) const;
  double total_mass_kg() const;
};

// The same model with every rotor inertia set to zero: the links alone (for a plant whose
// motors carry the rotors, and for measuring what the armature term does).
Model without_rotor_inertia(Model model);

// The model with a point mass of mass_kg at com_m (in frame `frame`) added to the body that
// frame is attached to: the body's mass, centre of mass and inertia (parallel axis) change, and
// every dynamics term follows. Throws std::invalid_argument for a frame fixed to the world, a
// mass that is not positive and finite or a centre of mass that is not finite.
Model with_point_mass(Model model, int frame, double mass_kg, const Vector3& com_m);

}  // namespace ltp::host
