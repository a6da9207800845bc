// Keyframed rigid motion against poses worked by hand: the Euler order (x, then y, then z),
// the pivot, linear interpolation, holding outside the keys, and the sheet's placement.
#include "lamina/physics/keyframes.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace lamina {
namespace {

Keyframe key(double t, const Vec3& translate, const Vec3& rotate_deg) {
  Keyframe k;
  k.t = t;
  k.translate = translate;
  k.rotate_deg = rotate_deg;
  return k;
}

TEST(Keyframes, EulerAnglesTurnAboutXThenYThenZ) {
  // 90° about x, then 90° about y: x̂ stays, then goes to −ẑ; ŷ goes to ẑ, then to x̂.
  // The other order (z, y, x) would send x̂ to ŷ.
  const Mat3 R = rotation_from_degrees(Vec3(90, 90, 0));
  EXPECT_LT((R * Vec3::UnitX() - Vec3(0, 0, -1)).norm(), 1e-15);
  EXPECT_LT((R * Vec3::UnitY() - Vec3(1, 0, 0)).norm(), 1e-15);
  // 90° about y, then 90° about z: x̂ → −ẑ → −ẑ; ẑ → x̂ → ŷ.
  const Mat3 S = rotation_from_degrees(Vec3(0, 90, 90));
  EXPECT_LT((S * Vec3::UnitX() - Vec3(0, 0, -1)).norm(), 1e-15);
  EXPECT_LT((S * Vec3::UnitZ() - Vec3(0, 1, 0)).norm(), 1e-15);
}

TEST(Keyframes, TurnAboutThePivotInterpolateLinearlyAndHoldOutside) {
  // From rest at t = 1 to 90° about z and 0.2 m up at t = 3, about the pivot (1, 0, 0).
  const std::vector<Keyframe> keys = {key(1, Vec3::Zero(), Vec3::Zero()),
                                      key(3, Vec3(0, 0, 0.2), Vec3(0, 0, 90))};
  const Vec3 pivot(1, 0, 0), p(2, 0, 0);
  // Halfway: 45° and 0.1 m: pivot + Rz(45°)(p − pivot) + translate.
  const Vec3 half = pose_at(keys, 2.0, pivot).apply(p);
  EXPECT_LT((half - Vec3(1 + std::sqrt(0.5), std::sqrt(0.5), 0.1)).norm(), 1e-12);
  const Vec3 end = pose_at(keys, 3.0, pivot).apply(p);
  EXPECT_LT((end - Vec3(1, 1, 0.2)).norm(), 1e-12);
  // The pivot itself only translates.
  EXPECT_LT((pose_at(keys, 2.5, pivot).apply(pivot) - Vec3(1, 0, 0.15)).norm(), 1e-12);
  // Before the first key the first pose holds, after the last the last.
  EXPECT_LT((pose_at(keys, 0.0, pivot).apply(p) - p).norm(), 1e-15);
  EXPECT_LT((pose_at(keys, 9.0, pivot).apply(p) - Vec3(1, 1, 0.2)).norm(), 1e-12);
  // No keys: identity.
  EXPECT_EQ((pose_at({}, 1.0, pivot).apply(p) - p).norm(), 0.0);
}

TEST(Keyframes, AKeyframesOwnPivotOverridesTheDefault) {
  std::vector<Keyframe> keys = {key(0, Vec3::Zero(), Vec3::Zero()),
                                key(1, Vec3::Zero(), Vec3(0, 0, 180))};
  keys[0].pivot = Vec3(0, 0, 0);
  keys[1].pivot = Vec3(0, 0, 0);
  // 180° about z through the origin, not through the default pivot (5, 5, 0).
  const Vec3 q = pose_at(keys, 1.0, Vec3(5, 5, 0)).apply(Vec3(1, 2, 3));
  EXPECT_LT((q - Vec3(-1, -2, 3)).norm(), 1e-12);
}

TEST(Keyframes, PlacementRotatesThenMovesTheSheet) {
  // Material point (u, v) sits at origin + R·(u, v, 0): rotated 90° about x, v goes up.
  Placement pl;
  pl.origin = Vec3(-0.3, 0, 0.6);
  pl.rotation_deg = Vec3(90, 0, 0);
  EXPECT_LT((place(pl, Vec2(0.2, 0.4)) - Vec3(-0.1, 0, 1.0)).norm(), 1e-12);
  // A layer offset goes along the sheet's normal R·ẑ = −ŷ.
  EXPECT_LT((place(pl, Vec2(0.2, 0.4), 0.01) - Vec3(-0.1, -0.01, 1.0)).norm(), 1e-12);
}

}  // namespace
}  // namespace lamina
