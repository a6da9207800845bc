#pragma once
/// The pose of a rigid obstacle: where its t = 0 frame (its "local" frame) sits at a time.
#include "lamina/core/types.hpp"

namespace lamina {

/// world = rotation · local + translation; rotation is orthonormal with determinant 1.
struct RigidPose {
  Mat3 rotation = Mat3::Identity();
  Vec3 translation = Vec3::Zero();

  /// A local point in world coordinates.
  Vec3 apply(const Vec3& local) const { return rotation * local + translation; }
  /// A world point in local coordinates.
  Vec3 apply_inverse(const Vec3& world) const {
    return rotation.transpose() * (world - translation);
  }
  /// A local direction (normal, velocity) in world coordinates.
  Vec3 rotate(const Vec3& local) const { return rotation * local; }
  /// A world direction in local coordinates.
  Vec3 rotate_inverse(const Vec3& world) const { return rotation.transpose() * world; }
  /// The pose that maps world coordinates back to local ones.
  RigidPose inverse() const {
    RigidPose p;
    p.rotation = rotation.transpose();
    p.translation = -(p.rotation * translation);
    return p;
  }
  /// This pose after `first`: (this ∘ first)(x) = this(first(x)).
  RigidPose operator*(const RigidPose& first) const {
    RigidPose p;
    p.rotation = rotation * first.rotation;
    p.translation = rotation * first.translation + translation;
    return p;
  }
};

}  // namespace lamina
