// Parameters shared by the plant tests: a harmonic-drive-like joint (facts.md: Fs/Fc of 1.4,
// vs of 0.015 rad/s) and a small motor behind a 100:1 gear.
#pragma once

#include <memory>
#include <optional>

#include "ltp/sim/plant/plant.hpp"
#include "planar_chain_model.hpp"

namespace ltp::sim::test {

inline LuGreParameters harmonic_drive_friction() {
  LuGreParameters p;
  p.bristle_stiffness_nm_rad = 1.0e4;
  p.bristle_damping_nms_rad = 40.0;
  p.viscous_nms_rad = 0.5;
  p.coulomb_nm = 1.0;
  p.stiction_nm = 1.4;
  p.stribeck_velocity_rad_s = 0.015;
  return p;
}

inline PlantJoint test_joint(std::optional<LuGreParameters> friction) {
  PlantJoint j;
  j.name = "test";
  j.friction = friction;
  j.motor = MotorParameters{0.05, 100.0, 5.0, 0.0, 0.0};  // 5 Nm/A at the joint
  j.current_sensor = CurrentSensorParameters{1.0e-3, 0.0, 8191};
  j.encoder = EncoderParameters{int64_t{1} << 20};
  return j;
}

inline PlantParameters plant_with_joints(std::size_t joints,
                                         std::optional<LuGreParameters> friction) {
  PlantParameters p;
  for (std::size_t j = 0; j < joints; ++j) p.joints.push_back(test_joint(friction));
  return p;
}

}  // namespace ltp::sim::test
