#pragma once
/// Rigid keyframed motion of handles and kinematic obstacles (DESIGN §6.2): translation and
/// Euler angles interpolate linearly between keyframes and hold before the first and after
/// the last.
#include <string>
#include <vector>

#include "lamina/physics/rigid_pose.hpp"
#include "lamina/scene/scene.hpp"

namespace lamina {

/// Rotation by rx about x, then ry about y, then rz about z (degrees): R = Rz·Ry·Rx.
Mat3 rotation_from_degrees(const Vec3& deg);

/// The pose at time t: world = pivot + R(t)·(p − pivot) + translate(t). A keyframe's own
/// pivot overrides `default_pivot`. No keyframes ⇒ identity.
RigidPose pose_at(const std::vector<Keyframe>& keys, double t, const Vec3& default_pivot);

/// The t = 0 world position of material point uv, offset by `normal_offset` along the
/// sheet's normal (layers below the top one sit Δ lower).
Vec3 place(const Placement& placement, const Vec2& uv, double normal_offset = 0.0);

/// Checks keyframes set between frames as the scene file requires them (scene_checks):
/// finite, times from 0 and strictly increasing. Throws Error(Usage) at `where`, keyframe k.
void check_keyframes(const std::vector<Keyframe>& keys, const std::string& where);

}  // namespace lamina
