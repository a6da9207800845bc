#pragma once
/// Steering a handle or a kinematic obstacle between frames (interactive control, as the
/// Python module offers it): the motion becomes keyframes again, so the scene records it.
/// Keyframes interpolate linearly (physics/keyframes.hpp), so the motion up to now is kept by
/// the keyframes before now and one at now; steering every frame, each target reached at the
/// end of the next frame, needs no keyframe at now but the last target, and a run of the
/// recorded scene repeats the steered run bit for bit.
#include <vector>

#include "lamina/core/types.hpp"
#include "lamina/scene/scene.hpp"

namespace lamina {

/// The parameters (translate, rotate_deg, pivot) of the motion `keys` at time t, at time t:
/// the keyframe pose_at interpolates there. A pivot is given only where a keyframe gives one;
/// `default_pivot` stands for the others. No keyframes ⇒ the rest pose.
Keyframe keyframe_at(const std::vector<Keyframe>& keys, double t, const Vec3& default_pivot);

/// The keyframes that keep `keys`' motion up to `now`, then move linearly from there to
/// `target` (reached at target.t) and hold it: the keyframes after `now` are dropped and one
/// at `now` is added unless one is there. Throws Error(Usage) unless target.t > now.
std::vector<Keyframe> steer_keyframes(const std::vector<Keyframe>& keys, double now,
                                      const Keyframe& target, const Vec3& default_pivot);

}  // namespace lamina
