#pragma once
/// A pinhole camera: look-at placement, perspective projection to pixels, and a default
/// placement that frames a bounding box.
#include <Eigen/Geometry>
#include <optional>

#include "lamina/core/types.hpp"

namespace lamina::render {

/// Where the camera is and where it looks; `fov_deg` is the vertical field of view.
struct Camera {
  Vec3 eye{0.0, -2.0, 1.0};
  Vec3 target{0.0, 0.0, 0.0};
  Vec3 up{0.0, 0.0, 1.0};
  double fov_deg = 40.0;
};

/// A camera bound to an image size: world → camera space → pixels.
class View {
 public:
  View(const Camera& camera, int width, int height);

  /// Camera-space coordinates: x right, y up, z the depth in front of the eye.
  Vec3 to_camera(const Vec3& world) const;
  /// Pixel coordinates (x right, y down from the top-left corner) of a camera-space point
  /// with z > 0, and w = 1/z in the third component.
  Eigen::Vector3d project_camera(const Vec3& cam) const;
  /// to_camera then project_camera; only meaningful in front of the eye.
  Eigen::Vector3d project(const Vec3& world) const { return project_camera(to_camera(world)); }

  const Vec3& eye() const { return eye_; }
  const Vec3& right() const { return right_; }
  const Vec3& up() const { return up_; }
  const Vec3& forward() const { return forward_; }
  /// The distance of the near clipping plane in front of the eye.
  double near_plane() const { return near_; }

 private:
  Vec3 eye_, right_, up_, forward_;
  double focal_;  // pixels per unit of x/z
  double cx_, cy_;
  double near_;
};

/// A camera looking at `box` from direction `from` (eye − target, any length) with the
/// given vertical field of view, placed as close as it can be while every corner of the box
/// projects inside the image with `margin` (a fraction of the half-size) to spare. A box
/// that is empty or a single point gets a small size so the camera stays well defined.
Camera frame_box(const Eigen::AlignedBox3d& box, int width, int height, double fov_deg = 35.0,
                 const Vec3& from = Vec3(0.55, -1.0, 0.75), double margin = 0.08);

}  // namespace lamina::render
