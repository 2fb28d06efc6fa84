// Spatial algebra in one frame (the world, i.e. the base frame of a fixed-base robot) at one
// reference point (its origin). Every joint axis, twist, momentum and inertia of the dynamics
// is expressed there, so composite quantities of a subtree are plain sums and no per-joint
// frame transforms are needed in the backward passes.
//
//   Twist  (angular_rad_s, linear_m_s)    linear part: velocity of the point at the origin
//   Wrench (moment_nm, force_n)           moment about the origin
//   Inertia (mass, first moment m c, rotational inertia about the origin)
#pragma once

#include <Eigen/Core>

namespace ltp::host {

using Vector3 = Eigen::Vector3d;
using Matrix3 = Eigen::Matrix3d;
using Vector6 = Eigen::Matrix<double, 6, 1>;
using Matrix6 = Eigen::Matrix<double, 6, 6>;

struct Twist {
  Vector3 angular = Vector3::Zero();
  Vector3 linear = Vector3::Zero();

  Twist operator+(const Twist& o) const { return {angular + o.angular, linear + o.linear}; }
  Twist operator-(const Twist& o) const { return {angular - o.angular, linear - o.linear}; }
  Twist operator*(double s) const { return {angular * s, linear * s}; }
  Vector6 stacked() const { return (Vector6() << angular, linear).finished(); }
};

struct Wrench {
  Vector3 moment = Vector3::Zero();
  Vector3 force = Vector3::Zero();

  Wrench operator+(const Wrench& o) const { return {moment + o.moment, force + o.force}; }
  Wrench& operator+=(const Wrench& o) {
    moment += o.moment;
    force += o.force;
    return *this;
  }
  Vector6 stacked() const { return (Vector6() << moment, force).finished(); }
};

// Power of a wrench on a twist.
inline double dot(const Twist& t, const Wrench& w) {
  return t.angular.dot(w.moment) + t.linear.dot(w.force);
}

// Motion cross product a x b (the rate of change of twist b carried along by motion a).
inline Twist cross(const Twist& a, const Twist& b) {
  return {a.angular.cross(b.angular), a.angular.cross(b.linear) + a.linear.cross(b.angular)};
}

// Force cross product a x* f.
inline Wrench cross(const Twist& a, const Wrench& f) {
  return {a.angular.cross(f.moment) + a.linear.cross(f.force), a.angular.cross(f.force)};
}

inline Matrix3 skew(const Vector3& v) {
  Matrix3 m;
  m << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return m;
}

// 6x6 matrix of b -> a x b (motion cross product), in (angular, linear) ordering.
inline Matrix6 motion_cross_matrix(const Twist& a) {
  Matrix6 m = Matrix6::Zero();
  m.topLeftCorner<3, 3>() = skew(a.angular);
  m.bottomRightCorner<3, 3>() = skew(a.angular);
  m.bottomLeftCorner<3, 3>() = skew(a.linear);
  return m;
}

// 6x6 matrix of f -> a x* f; equal to -motion_cross_matrix(a)^T.
inline Matrix6 force_cross_matrix(const Twist& a) {
  return -motion_cross_matrix(a).transpose();
}

// 6x6 matrix of a -> a x* h for a fixed wrench h; skew-symmetric.
inline Matrix6 force_cross_of_fixed_wrench_matrix(const Wrench& h) {
  Matrix6 m = Matrix6::Zero();
  m.topLeftCorner<3, 3>() = -skew(h.moment);
  m.topRightCorner<3, 3>() = -skew(h.force);
  m.bottomLeftCorner<3, 3>() = -skew(h.force);
  return m;
}

// Rigid-body (or composite) inertia about the origin.
struct Inertia {
  double mass_kg = 0.0;
  Vector3 first_moment_kgm = Vector3::Zero();              // m c
  Matrix3 rotational_about_origin_kgm2 = Matrix3::Zero();  // I_com + m (|c|^2 1 - c c^T)

  // Inertia of a body of mass m, centre of mass c and rotational inertia I_com about the
  // centre of mass, all in world coordinates.
  static Inertia from_body(double mass_kg, const Vector3& com_m, const Matrix3& inertia_com_kgm2) {
    Inertia i;
    i.mass_kg = mass_kg;
    i.first_moment_kgm = mass_kg * com_m;
    i.rotational_about_origin_kgm2 =
        inertia_com_kgm2 +
        mass_kg * (com_m.squaredNorm() * Matrix3::Identity() - com_m * com_m.transpose());
    return i;
  }

  Inertia& operator+=(const Inertia& o) {
    mass_kg += o.mass_kg;
    first_moment_kgm += o.first_moment_kgm;
    rotational_about_origin_kgm2 += o.rotational_about_origin_kgm2;
    return *this;
  }

  // Momentum of the body moving with twist t.
  Wrench operator*(const Twist& t) const {
    return {rotational_about_origin_kgm2 * t.angular + first_moment_kgm.cross(t.linear),
            mass_kg * t.linear + t.angular.cross(first_moment_kgm)};
  }

  Matrix6 matrix() const {
    Matrix6 m;
    const Matrix3 h = skew(first_moment_kgm);
    m.topLeftCorner<3, 3>() = rotational_about_origin_kgm2;
    m.topRightCorner<3, 3>() = h;
    m.bottomLeftCorner<3, 3>() = h.transpose();
    m.bottomRightCorner<3, 3>() = mass_kg * Matrix3::Identity();
    return m;
  }
};

}  // namespace ltp::host
