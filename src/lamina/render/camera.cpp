#include "lamina/render/camera.hpp"

#include <algorithm>
#include <cmath>

namespace lamina::render {
namespace {
constexpr double kPi = 3.14159265358979323846;
}

View::View(const Camera& camera, int width, int height) : eye_(camera.eye) {
  forward_ = camera.target - camera.eye;
  if (!(forward_.norm() > 0)) forward_ = Vec3(0, 1, 0);
  forward_.normalize();
  // An up vector parallel to the view direction leaves the roll undefined; pick another.
  Vec3 up = camera.up;
  if (up.cross(forward_).norm() < 1e-9 * std::max(1.0, up.norm()))
    up = std::abs(forward_.z()) < 0.9 ? Vec3(0, 0, 1) : Vec3(0, 1, 0);
  right_ = forward_.cross(up).normalized();
  up_ = right_.cross(forward_);
  const double fov = std::clamp(camera.fov_deg, 1.0, 170.0) * kPi / 180.0;
  focal_ = 0.5 * height / std::tan(0.5 * fov);
  cx_ = 0.5 * width;
  cy_ = 0.5 * height;
  near_ = 1e-3 * std::max(1e-6, (camera.target - camera.eye).norm());
}

Vec3 View::to_camera(const Vec3& world) const {
  const Vec3 d = world - eye_;
  return {d.dot(right_), d.dot(up_), d.dot(forward_)};
}

Eigen::Vector3d View::project_camera(const Vec3& c) const {
  const double w = 1.0 / c.z();
  return {cx_ + focal_ * c.x() * w, cy_ - focal_ * c.y() * w, w};
}

Camera frame_box(const Eigen::AlignedBox3d& box_in, int width, int height, double fov_deg,
                 const Vec3& from, double margin) {
  Eigen::AlignedBox3d box = box_in;
  if (box.isEmpty()) box = Eigen::AlignedBox3d(Vec3(-0.5, -0.5, 0), Vec3(0.5, 0.5, 0));
  const double diag = std::max(box.diagonal().norm(), 1e-3);
  Camera cam;
  cam.target = box.center();
  cam.fov_deg = fov_deg;
  const Vec3 dir = from.norm() > 0 ? from.normalized() : Vec3(0, -1, 0);
  cam.up = std::abs(dir.z()) > 0.999 ? Vec3(0, 1, 0) : Vec3(0, 0, 1);

  // Every corner inside the shrunk image ⇒ the whole (convex) box is inside.
  const double limit = 1.0 - margin;
  auto fits = [&](double dist) {
    cam.eye = cam.target + dist * dir;
    const View view(cam, width, height);
    for (int k = 0; k < 8; ++k) {
      const Vec3 c = view.to_camera(box.corner(static_cast<Eigen::AlignedBox3d::CornerType>(k)));
      if (c.z() <= view.near_plane()) return false;
      const Eigen::Vector3d p = view.project_camera(c);
      if (std::abs(p.x() - 0.5 * width) > limit * 0.5 * width) return false;
      if (std::abs(p.y() - 0.5 * height) > limit * 0.5 * height) return false;
    }
    return true;
  };
  // Bisect between a distance that fits (the bounding sphere) and one that does not.
  const double half_fov =
      0.5 * std::min(fov_deg * kPi / 180.0, 2 * std::atan(std::tan(0.5 * fov_deg * kPi / 180.0) *
                                                          width / std::max(1, height)));
  double hi = 0.5 * diag / (limit * std::sin(half_fov)) + diag;
  while (!fits(hi)) hi *= 2;
  double lo = 0.0;
  for (int it = 0; it < 60; ++it) {
    const double mid = 0.5 * (lo + hi);
    (fits(mid) ? hi : lo) = mid;
  }
  cam.eye = cam.target + hi * dir;
  return cam;
}

}  // namespace lamina::render
