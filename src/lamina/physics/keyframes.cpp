#include "lamina/physics/keyframes.hpp"

#include <algorithm>
#include <cmath>

#include "lamina/core/error.hpp"

namespace lamina {

Mat3 rotation_from_degrees(const Vec3& deg) {
  const Vec3 r = deg * (M_PI / 180.0);
  return (Eigen::AngleAxisd(r.z(), Vec3::UnitZ()) * Eigen::AngleAxisd(r.y(), Vec3::UnitY()) *
          Eigen::AngleAxisd(r.x(), Vec3::UnitX()))
      .toRotationMatrix();
}

RigidPose pose_at(const std::vector<Keyframe>& keys, double t, const Vec3& default_pivot) {
  RigidPose pose;
  if (keys.empty()) return pose;
  Vec3 translate, rotate, pivot;
  auto pivot_of = [&](const Keyframe& k) { return k.pivot ? *k.pivot : default_pivot; };
  if (t <= keys.front().t) {
    translate = keys.front().translate;
    rotate = keys.front().rotate_deg;
    pivot = pivot_of(keys.front());
  } else if (t >= keys.back().t) {
    translate = keys.back().translate;
    rotate = keys.back().rotate_deg;
    pivot = pivot_of(keys.back());
  } else {
    const auto hi = std::upper_bound(keys.begin(), keys.end(), t,
                                     [](double v, const Keyframe& k) { return v < k.t; });
    const Keyframe& b = *hi;
    const Keyframe& a = *(hi - 1);
    const double s = (t - a.t) / (b.t - a.t);
    translate = (1 - s) * a.translate + s * b.translate;
    rotate = (1 - s) * a.rotate_deg + s * b.rotate_deg;
    pivot = (1 - s) * pivot_of(a) + s * pivot_of(b);
  }
  pose.rotation = rotation_from_degrees(rotate);
  pose.translation = pivot - pose.rotation * pivot + translate;
  return pose;
}

Vec3 place(const Placement& placement, const Vec2& uv, double normal_offset) {
  const Mat3 R = rotation_from_degrees(placement.rotation_deg);
  return placement.origin + R * Vec3(uv.x(), uv.y(), normal_offset);
}

void check_keyframes(const std::vector<Keyframe>& keys, const std::string& where) {
  for (std::size_t k = 0; k < keys.size(); ++k) {
    const Keyframe& key = keys[k];
    const std::string which = where + ", keyframe " + std::to_string(k);
    if (!std::isfinite(key.t) || key.t < 0)
      throw Error(ErrorKind::Usage, which,
                  "time " + std::to_string(key.t) + ", expected a finite time ≥ 0");
    if (k > 0 && !(key.t > keys[k - 1].t))
      throw Error(ErrorKind::Usage, which,
                  "time " + std::to_string(key.t) + " after " + std::to_string(keys[k - 1].t) +
                      ", expected keyframe times strictly increasing");
    if (!key.translate.allFinite() || !key.rotate_deg.allFinite() ||
        (key.pivot && !key.pivot->allFinite()))
      throw Error(ErrorKind::Usage, which, "a value is not finite");
  }
}

}  // namespace lamina
