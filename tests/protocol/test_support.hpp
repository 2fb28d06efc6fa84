// Helpers shared by the protocol tests.
#pragma once

#include <cstring>

#include "ltp/protocol/frame.hpp"
#include "ltp/protocol/messages.hpp"

namespace ltp::protocol::test {

inline constexpr Profile kProfiles[] = {Profile::classic, Profile::fd};

inline const char* name(Profile p) {
  return p == Profile::fd ? "fd" : "classic";
}

// A reference whose values exercise every signal (within range, on the signals' grids).
inline JointReference sample_reference(int joint) {
  JointReference r;
  r.q_ref_rad = fx::Q16::from_raw(-123457 + joint * 1001);       // ~ -1.88 rad, 2^-16 grid
  r.qd_ref_rad_s = fx::Q16::from_raw((1500 - joint * 37) << 6);  // 2^-10 grid
  r.gravity_torque_nm = fx::Q16::from_raw((-900 + joint * 11) << 8);
  r.model_torque_nm = fx::Q16::from_raw((77 * joint) << 8);
  // On the default scales' grids: inertia a minifloat code (octave 3 above 2^-11 kg m^2,
  // mantissa 13 joint: about 0.005 kg m^2), momentum a multiple of 2^-18 N m s.
  r.inertia_kgm2 = fx::Q<26>::from_raw((512 + joint * 13) << (-11 + 26 + 3 - 9));
  r.coupled_momentum_nms = fx::Q24::from_raw((-20 * joint) << 6);
  return r;
}

inline bool same(const JointReference& a, const JointReference& b) {
  return a.q_ref_rad == b.q_ref_rad && a.qd_ref_rad_s == b.qd_ref_rad_s &&
         a.gravity_torque_nm == b.gravity_torque_nm && a.model_torque_nm == b.model_torque_nm &&
         a.inertia_kgm2 == b.inertia_kgm2 && a.coupled_momentum_nms == b.coupled_momentum_nms;
}

// Byte-wise equality of plain structs filled with a pattern first (used to show that a
// rejected decode leaves its output untouched).
template <typename T>
void fill_pattern(T& value) {
  std::memset(static_cast<void*>(&value), 0x5C, sizeof value);
}
template <typename T>
bool still_pattern(const T& value) {
  T pattern;
  fill_pattern(pattern);
  return std::memcmp(static_cast<const void*>(&value), static_cast<const void*>(&pattern),
                     sizeof value) == 0;
}

}  // namespace ltp::protocol::test
