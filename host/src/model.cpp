#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "ltp/host/model.hpp"

namespace ltp::host {
namespace {

double sigmoid(double x) {
  return 1.0 / (1.0 + std::exp(-x));
}

}  // namespace

double FrictionModel::sliding_half_band_nm() const {
  switch (kind) {
    case Kind::coulomb_viscous:
      return coulomb_nm;
    case Kind::two_sigmoid:
      return 0.5 * (coulomb_max_nm - coulomb_min_nm);
    case Kind::none:
    case Kind::gaz_sigmoid:
      break;
  }
  return 0.0;
}

double FrictionModel::torque_nm(double velocity_rad_s) const {
  const double qd = velocity_rad_s;
  switch (kind) {
    case Kind::none:
      return 0.0;
    case Kind::coulomb_viscous: {
      const double coulomb = std::abs(qd) >= linear_zone_rad_s || linear_zone_rad_s <= 0.0
                                 ? std::copysign(coulomb_nm, qd)
                                 : coulomb_nm * qd / linear_zone_rad_s;
      return coulomb + viscous_nm_s_rad * qd;
    }
    case Kind::two_sigmoid: {
      const double span = coulomb_max_nm - coulomb_min_nm;
      const double upper =
          coulomb_min_nm + span * sigmoid(sigmoid_slope_s_rad * (qd + sigmoid_offset_rad_s));
      const double lower =
          coulomb_min_nm + span * sigmoid(sigmoid_slope_s_rad * (qd - sigmoid_offset_rad_s));
      return 0.5 * (upper + lower) + viscous_nm_s_rad * qd;
    }
    case Kind::gaz_sigmoid:
      return phi1_nm * sigmoid(phi2_s_rad * (qd + phi3_rad_s)) -
             phi1_nm * sigmoid(phi2_s_rad * phi3_rad_s);
  }
  return 0.0;
}

double FrictionModel::steady_torque_nm(double velocity_rad_s) const {
  if (!presliding || (kind != Kind::two_sigmoid && kind != Kind::coulomb_viscous))
    return torque_nm(velocity_rad_s);
  const double speed = std::abs(velocity_rad_s);
  const double half_band = sliding_half_band_nm();
  const double excess_at_rest = presliding->breakaway_nm - half_band;
  const double fade_end = 2.0 * presliding->stribeck_velocity_rad_s;
  const double excess = speed >= fade_end ? 0.0 : excess_at_rest * (1.0 - speed / fade_end);
  const double centre = kind == Kind::two_sigmoid ? 0.5 * (coulomb_max_nm + coulomb_min_nm) : 0.0;
  return centre + std::copysign(half_band + excess, velocity_rad_s) +
         viscous_nm_s_rad * velocity_rad_s;
}

int Model::find_frame(const std::string& frame_name) const {
  for (std::size_t i = 0; i < frames.size(); ++i) {
    if (frames[i].name == frame_name) return static_cast<int>(i);
  }
  return -1;
}

bool Model::supports(int a, int b) const {
  for (int j = b; j >= 0; j = joints[static_cast<std::size_t>(j)].parent) {
    if (j == a) return true;
  }
  return false;
}

double Model::total_mass_kg() const {
  double mass = 0.0;
  for (const Joint& j : joints) mass += j.body.mass_kg;
  return mass;
}

double default_velocity_bandwidth_rad_s(uint32_t tick_rate_hz) {
  return std::min(1000.0, static_cast<double>(tick_rate_hz) / 4.0);
}

Model without_rotor_inertia(Model model) {
  for (Joint& joint : model.joints) joint.actuator.rotor_inertia_kgm2 = 0.0;
  return model;
}

Model with_point_mass(Model model, int frame, double mass_kg, const Vector3& com_m) {
  if (frame < 0 || frame >= static_cast<int>(model.frames.size()))
    throw std::invalid_argument("payload: the robot has no frame " + std::to_string(frame));
  if (!(std::isfinite(mass_kg) && mass_kg > 0.0) || !com_m.allFinite())
    throw std::invalid_argument(
        "payload: the mass must be positive and finite and the centre of mass finite");
  const Frame& f = model.frames[static_cast<std::size_t>(frame)];
  if (f.joint < 0)
    throw std::invalid_argument("payload: frame '" + f.name +
                                "' is fixed to the world, not carried by the arm");
  Body& body = model.joints[static_cast<std::size_t>(f.joint)].body;
  const Vector3 at = f.translation_m + f.rotation * com_m;  // in the body's joint frame
  const double total = body.mass_kg + mass_kg;
  const Vector3 com = (body.mass_kg * body.com_m + mass_kg * at) / total;
  // Parallel axis: the body's inertia moved to the new centre of mass, plus the point mass's.
  auto shifted = [](double m, const Vector3& d) {
    return Matrix3(m * (d.squaredNorm() * Matrix3::Identity() - d * d.transpose()));
  };
  body.inertia_com_kgm2 =
      body.inertia_com_kgm2 + shifted(body.mass_kg, body.com_m - com) + shifted(mass_kg, at - com);
  body.mass_kg = total;
  body.com_m = com;
  return model;
}

}  // namespace ltp::host
