#include "ltp/host/dynamics.hpp"

#include <cmath>

#include <Eigen/Cholesky>
#include <Eigen/Geometry>

namespace ltp::host {
namespace {

std::size_t u(int i) {
  return static_cast<std::size_t>(i);
}

// Rotation by angle about a unit axis (Rodrigues).
Matrix3 axis_rotation(const Vector3& axis, double angle_rad) {
  return Eigen::AngleAxisd(angle_rad, axis).toRotationMatrix();
}

}  // namespace

Data::Data(const Model& model) {
  const int n = model.coordinates();
  const int nb = model.base_coordinates;
  const int nm = n - nb;
  qd.setZero(n);
  M.setZero(n, n);
  CT_qd.setZero(n);
  C_qd.setZero(n);
  G.setZero(n);
  C.setZero(n, n);
  J.setZero(6, n);
  Hg.setZero(nm, nm);
  cg.setZero(nm);
  Jg.setZero(6, nm);
  base_inertia.setZero(nb, nb);
  base_solve.setZero(nb, nm);
  base_bias_solve.setZero(nb);
}

void forward_kinematics(const Model& model, Data& data, const VectorX& q) {
  const int n = model.coordinates();
  for (int i = 0; i < n; ++i) {
    const Joint& joint = model.joints[u(i)];
    Matrix3 rotation;
    Vector3 position;
    if (joint.parent < 0) {
      rotation = joint.placement_rotation;
      position = joint.placement_translation_m;
    } else {
      const Matrix3& parent_rotation = data.rotation[u(joint.parent)];
      rotation = parent_rotation * joint.placement_rotation;
      position = data.position_m[u(joint.parent)] + parent_rotation * joint.placement_translation_m;
    }
    const Vector3 axis_world = rotation * joint.axis;
    if (joint.kind == JointKind::revolute) {
      rotation = rotation * axis_rotation(joint.axis, q[i]);
      data.axis[u(i)] = Twist{axis_world, position.cross(axis_world)};
    } else {
      position += axis_world * q[i];
      data.axis[u(i)] = Twist{Vector3::Zero(), axis_world};
    }
    data.rotation[u(i)] = rotation;
    data.position_m[u(i)] = position;
    const Body& body = joint.body;
    data.body_inertia[u(i)] =
        Inertia::from_body(body.mass_kg, position + rotation * body.com_m,
                           rotation * body.inertia_com_kgm2 * rotation.transpose());
  }
}

void velocities(const Model& model, Data& data, const VectorX& qd) {
  const int n = model.coordinates();
  data.qd = qd;
  for (int i = 0; i < n; ++i) {
    const int parent = model.joints[u(i)].parent;
    const Twist parent_velocity = parent < 0 ? Twist{} : data.velocity[u(parent)];
    data.velocity[u(i)] = parent_velocity + data.axis[u(i)] * qd[i];
    data.momentum[u(i)] = data.body_inertia[u(i)] * data.velocity[u(i)];
  }
}

// Implements seed 000 eq. (1) (docs/equations.md).
void mass_matrix(const Model& model, Data& data) {
  const int n = model.coordinates();
  for (int i = 0; i < n; ++i) data.composite_inertia[u(i)] = data.body_inertia[u(i)];
  for (int i = n - 1; i >= 0; --i) {
    const int parent = model.joints[u(i)].parent;
    if (parent >= 0) data.composite_inertia[u(parent)] += data.composite_inertia[u(i)];
  }
  for (int i = 0; i < n; ++i) {
    const Wrench f = data.composite_inertia[u(i)] * data.axis[u(i)];
    data.M(i, i) = dot(data.axis[u(i)], f);
    for (int j = model.joints[u(i)].parent; j >= 0; j = model.joints[u(j)].parent) {
      const double m = dot(data.axis[u(j)], f);
      data.M(i, j) = m;
      data.M(j, i) = m;
    }
  }
  for (int i = 0; i < model.actuated_joints(); ++i) {
    const int c = model.base_coordinates + i;
    data.M(c, c) += model.actuated(i).actuator.armature_kgm2();
  }
}

void gravity(const Model& model, Data& data) {
  const int n = model.coordinates();
  const Vector3& g = model.gravity_m_s2;
  for (int i = 0; i < n; ++i) {
    // Gravity wrench on the subtree of i about the origin: (m c x g, m g); G_i = -S_i . wrench.
    const Inertia& c = data.composite_inertia[u(i)];
    const Wrench w{c.first_moment_kgm.cross(g), c.mass_kg * g};
    data.G[i] = -dot(data.axis[u(i)], w);
  }
}

void coriolis_transpose_times_velocity(const Model& model, Data& data) {
  const int n = model.coordinates();
  for (int i = 0; i < n; ++i) data.subtree_momentum[u(i)] = data.momentum[u(i)];
  for (int i = n - 1; i >= 0; --i) {
    const int parent = model.joints[u(i)].parent;
    if (parent >= 0) {
      data.subtree_momentum[u(parent)] += data.subtree_momentum[u(i)];
      data.CT_qd[i] =
          -dot(cross(data.axis[u(i)], data.velocity[u(parent)]), data.subtree_momentum[u(i)]);
    } else {
      data.CT_qd[i] = 0.0;  // the world does not move
    }
  }
}

void coriolis_times_velocity(const Model& model, Data& data) {
  const int n = model.coordinates();
  // Forces f_i = I_i a_i + v_i x* I_i v_i with a_i the velocity-product acceleration, summed
  // over subtrees.
  std::array<Twist, kMaxCoordinates> acceleration;
  std::array<Wrench, kMaxCoordinates> force;
  for (int i = 0; i < n; ++i) {
    const int parent = model.joints[u(i)].parent;
    const Twist parent_acceleration = parent < 0 ? Twist{} : acceleration[u(parent)];
    // v_i x (S_i qd_i) = v_i x (v_i - v_parent) = -v_i x v_parent
    const Twist parent_velocity = parent < 0 ? Twist{} : data.velocity[u(parent)];
    acceleration[u(i)] = parent_acceleration - cross(data.velocity[u(i)], parent_velocity);
    force[u(i)] = data.body_inertia[u(i)] * acceleration[u(i)] +
                  cross(data.velocity[u(i)], data.momentum[u(i)]);
  }
  for (int i = n - 1; i >= 0; --i) {
    data.C_qd[i] = dot(data.axis[u(i)], force[u(i)]);
    const int parent = model.joints[u(i)].parent;
    if (parent >= 0) force[u(parent)] += force[u(i)];
  }
}

void coriolis_matrix(const Model& model, Data& data) {
  const int n = model.coordinates();
  // C = sum_k J_k^T (I_k Jdot_k + B_k J_k) with B_k = (v_k x* I_k - I_k v_k x + (. x* I_k v_k)) /
  // 2:
  // B_k + B_k^T = d(I_k)/dt gives Mdot = C + C^T, and B_k v_k = v_k x* I_k v_k makes C qd the
  // Coriolis/centrifugal torque. Composite sums over subtrees turn the sum over bodies into
  // C_ij = S_i^T (Ic_d Sdot_j + Bc_d S_j), d the deeper of i and j.
  std::array<Matrix6, kMaxCoordinates> composite_inertia;
  std::array<Matrix6, kMaxCoordinates> composite_b;
  std::array<Vector6, kMaxCoordinates> axis_rate;  // Sdot_j = v_j x S_j
  for (int k = 0; k < n; ++k) {
    const Matrix6 inertia = data.body_inertia[u(k)].matrix();
    const Twist& v = data.velocity[u(k)];
    composite_inertia[u(k)] = inertia;
    composite_b[u(k)] = 0.5 * (force_cross_matrix(v) * inertia - inertia * motion_cross_matrix(v) +
                               force_cross_of_fixed_wrench_matrix(data.momentum[u(k)]));
    axis_rate[u(k)] = cross(v, data.axis[u(k)]).stacked();
  }
  for (int k = n - 1; k >= 0; --k) {
    const int parent = model.joints[u(k)].parent;
    if (parent >= 0) {
      composite_inertia[u(parent)] += composite_inertia[u(k)];
      composite_b[u(parent)] += composite_b[u(k)];
    }
  }
  data.C.setZero(n, n);
  for (int d = 0; d < n; ++d) {
    const Vector6 s_d = data.axis[u(d)].stacked();
    const Vector6 column_d = composite_inertia[u(d)] * axis_rate[u(d)] + composite_b[u(d)] * s_d;
    for (int j = d; j >= 0; j = model.joints[u(j)].parent) {
      const Vector6 s_j = data.axis[u(j)].stacked();
      // Row d, column j (j an ancestor of d or d itself).
      data.C(d, j) = s_d.dot(composite_inertia[u(d)] * axis_rate[u(j)] + composite_b[u(d)] * s_j);
      // Row j, column d (j a strict ancestor).
      if (j != d) data.C(j, d) = s_j.dot(column_d);
    }
  }
}

void frame_jacobian(const Model& model, Data& data, int frame) {
  const int n = model.coordinates();
  data.J.setZero(6, n);
  const Vector3 point = frame_position_m(model, data, frame);
  for (int j = model.frames[u(frame)].joint; j >= 0; j = model.joints[u(j)].parent) {
    const Twist& s = data.axis[u(j)];
    data.J.col(j).head<3>() = s.linear + s.angular.cross(point);
    data.J.col(j).tail<3>() = s.angular;
  }
}

// Implements seed 001 eq. (1)-(5) (docs/equations.md).
void floating_base_terms(const Model& model, Data& data) {
  const int nb = model.base_coordinates;
  if (nb == 0) return;
  const int n = model.coordinates();
  const int nm = n - nb;
  data.base_inertia = data.M.topLeftCorner(nb, nb);
  const Eigen::LLT<BaseMatrix> hb(data.base_inertia);
  data.base_solve = hb.solve(data.M.topRightCorner(nb, nm));
  data.base_bias_solve = hb.solve(data.C_qd.head(nb));
  data.Hg.noalias() = data.M.bottomRightCorner(nm, nm);
  data.Hg.noalias() -= data.M.topRightCorner(nb, nm).transpose() * data.base_solve;
  data.cg.noalias() = data.C_qd.tail(nm);
  data.cg.noalias() -= data.M.topRightCorner(nb, nm).transpose() * data.base_bias_solve;
  data.Jg.noalias() = data.J.rightCols(nm);
  data.Jg.noalias() -= data.J.leftCols(nb) * data.base_solve;
}

Vector3 frame_position_m(const Model& model, const Data& data, int frame) {
  const Frame& f = model.frames[u(frame)];
  if (f.joint < 0) return f.translation_m;
  return data.position_m[u(f.joint)] + data.rotation[u(f.joint)] * f.translation_m;
}

Matrix3 frame_rotation(const Model& model, const Data& data, int frame) {
  const Frame& f = model.frames[u(frame)];
  if (f.joint < 0) return f.rotation;
  return data.rotation[u(f.joint)] * f.rotation;
}

double kinetic_energy_j(const Model& model, const Data& data) {
  double energy = 0.0;
  for (int i = 0; i < model.coordinates(); ++i)
    energy += 0.5 * dot(data.velocity[u(i)], data.momentum[u(i)]);
  for (int i = 0; i < model.actuated_joints(); ++i) {
    const double qd = data.qd[model.base_coordinates + i];
    energy += 0.5 * model.actuated(i).actuator.armature_kgm2() * qd * qd;
  }
  return energy;
}

double potential_energy_j(const Model& model, const Data& data) {
  double energy = 0.0;
  for (int i = 0; i < model.coordinates(); ++i) {
    energy -= data.body_inertia[u(i)].first_moment_kgm.dot(model.gravity_m_s2);
  }
  return energy;
}

Wrench total_momentum(const Model& model, const Data& data) {
  Wrench sum;
  for (int i = 0; i < model.coordinates(); ++i) sum += data.momentum[u(i)];
  return sum;
}

// Implements seed 000 eq. (1), eq. (8)-(11) (docs/equations.md).
void cycle_terms(const Model& model, Data& data, const VectorX& q, const VectorX& qd) {
  bool needs_bias = model.base_coordinates > 0;
  for (int i = 0; i < model.actuated_joints(); ++i) {
    needs_bias =
        needs_bias || model.actuated(i).actuator.observer.kind == ObserverKind::kReactionForce;
  }
  forward_kinematics(model, data, q);
  velocities(model, data, qd);
  mass_matrix(model, data);
  gravity(model, data);
  coriolis_transpose_times_velocity(model, data);
  frame_jacobian(model, data, model.end_effector_frame);
  if (needs_bias) coriolis_times_velocity(model, data);
  floating_base_terms(model, data);

  const int nb = model.base_coordinates;
  const bool floating = nb > 0;
  for (int i = 0; i < model.actuated_joints(); ++i) {
    const int c = nb + i;
    JointCycleTerms& t = data.cycle[u(i)];
    t.gravity_torque_nm = data.G[c];
    double coupled = 0.0;
    if (floating) {
      t.inertia_kgm2 = data.Hg(i, i);
      for (int j = 0; j < model.actuated_joints(); ++j) {
        if (j != i) coupled += data.Hg(i, j) * qd[nb + j];
      }
    } else {
      t.inertia_kgm2 = data.M(c, c);
      for (int j = 0; j < model.coordinates(); ++j) {
        if (j != c) coupled += data.M(c, j) * qd[j];
      }
    }
    t.coupled_momentum_nms = coupled;
    if (model.actuated(i).actuator.observer.kind == ObserverKind::kKalman) {
      t.model_torque_nm = data.CT_qd[c] - data.G[c];
    } else {
      t.model_torque_nm = -(floating ? data.cg[i] : data.C_qd[c]) - data.G[c];
    }
  }
}

VectorX forward_dynamics(const Model& model, const Data& data, const VectorX& tau) {
  (void)model;
  const Eigen::LLT<MatrixX> llt(data.M);
  return llt.solve(tau - data.C_qd - data.G);
}

}  // namespace ltp::host
