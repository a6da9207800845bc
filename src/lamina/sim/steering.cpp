#include "lamina/sim/steering.hpp"

#include <algorithm>
#include <string>

#include "lamina/core/error.hpp"

namespace lamina {

Keyframe keyframe_at(const std::vector<Keyframe>& keys, double t, const Vec3& default_pivot) {
  Keyframe key;
  key.t = t;
  if (keys.empty()) return key;
  // Before the first keyframe and after the last the motion holds.
  const Keyframe* held = nullptr;
  if (t <= keys.front().t) held = &keys.front();
  if (t >= keys.back().t) held = &keys.back();
  if (held) {
    key.translate = held->translate;
    key.rotate_deg = held->rotate_deg;
    key.pivot = held->pivot;
    return key;
  }
  // Between two keyframes: the same weights as pose_at.
  const auto hi = std::upper_bound(keys.begin(), keys.end(), t,
                                   [](double v, const Keyframe& k) { return v < k.t; });
  const Keyframe& b = *hi;
  const Keyframe& a = *(hi - 1);
  const double s = (t - a.t) / (b.t - a.t);
  key.translate = (1 - s) * a.translate + s * b.translate;
  key.rotate_deg = (1 - s) * a.rotate_deg + s * b.rotate_deg;
  if (a.pivot || b.pivot)
    key.pivot = (1 - s) * a.pivot.value_or(default_pivot) + s * b.pivot.value_or(default_pivot);
  return key;
}

std::vector<Keyframe> steer_keyframes(const std::vector<Keyframe>& keys, double now,
                                      const Keyframe& target, const Vec3& default_pivot) {
  if (!(target.t > now))
    throw Error(ErrorKind::Usage, "steering",
                "target time " + std::to_string(target.t) + " s, expected one after now (" +
                    std::to_string(now) + " s)");
  std::vector<Keyframe> out;
  for (const Keyframe& k : keys)
    if (k.t <= now) out.push_back(k);
  // The pose now, unless a keyframe already gives it.
  if (out.empty() || out.back().t != now) out.push_back(keyframe_at(keys, now, default_pivot));
  out.push_back(target);
  return out;
}

}  // namespace lamina
