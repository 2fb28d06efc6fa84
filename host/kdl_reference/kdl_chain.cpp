#include "kdl_chain.hpp"

#include <stdexcept>

namespace ltp::host::reference {
namespace {

KDL::Vector vec(const Vector3& v) {
  return {v.x(), v.y(), v.z()};
}
KDL::Rotation rot(const Matrix3& r) {
  return {r(0, 0), r(0, 1), r(0, 2), r(1, 0), r(1, 1), r(1, 2), r(2, 0), r(2, 1), r(2, 2)};
}

}  // namespace

KDL::Chain kdl_chain_to_frame(const Model& model, int frame) {
  if (model.base_coordinates != 0) throw std::invalid_argument("KDL has no floating base");
  const int last = model.frames[static_cast<std::size_t>(frame)].joint;
  for (int j = 0; j < model.coordinates(); ++j) {
    if (model.joints[static_cast<std::size_t>(j)].parent != j - 1 || !model.supports(j, last)) {
      throw std::invalid_argument("the model is not one chain of all its joints up to the frame");
    }
  }
  KDL::Chain chain;
  for (const Joint& j : model.joints) {
    // KDL: the segment's joint acts at the segment root, about an axis through `origin`; the
    // tip is placed by f_tip after the joint's motion, so joint(q) * f_tip equals
    // placement * motion(q) when the axis is the placement-rotated one.
    const KDL::Vector origin = vec(j.placement_translation_m);
    const KDL::Vector axis = vec(j.placement_rotation * j.axis);
    // KDL's joint inertia is the armature: ChainDynParam adds it to M's diagonal.
    const KDL::Joint joint(
        j.name, origin, axis,
        j.kind == JointKind::revolute ? KDL::Joint::RotAxis : KDL::Joint::TransAxis, 1.0, 0.0,
        j.actuator.armature_kgm2());
    const Matrix3& i = j.body.inertia_com_kgm2;
    const KDL::RigidBodyInertia inertia(
        j.body.mass_kg, vec(j.body.com_m),
        KDL::RotationalInertia(i(0, 0), i(1, 1), i(2, 2), i(0, 1), i(0, 2), i(1, 2)));
    chain.addSegment(
        KDL::Segment(j.name, joint, KDL::Frame(rot(j.placement_rotation), origin), inertia));
  }
  const Frame& f = model.frames[static_cast<std::size_t>(frame)];
  chain.addSegment(KDL::Segment(f.name, KDL::Joint(KDL::Joint::Fixed),
                                KDL::Frame(rot(f.rotation), vec(f.translation_m))));
  return chain;
}

}  // namespace ltp::host::reference
