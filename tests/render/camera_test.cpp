#include <gtest/gtest.h>

#include "lamina/core/error.hpp"
#include "lamina/render/camera.hpp"
#include "lamina/render/frame_scene.hpp"
#include "lamina/render/render_run.hpp"
#include "lamina/render/run_data.hpp"
#include "render/fixture.hpp"

namespace lamina::render {
namespace {

TEST(Camera, ProjectsTheTargetToTheImageCentre) {
  Camera cam;
  cam.eye = Vec3(1, -3, 2);
  cam.target = Vec3(0.2, 0.1, 0.3);
  const View view(cam, 200, 100);
  const Eigen::Vector3d p = view.project(cam.target);
  EXPECT_NEAR(p.x(), 100, 1e-9);
  EXPECT_NEAR(p.y(), 50, 1e-9);
  EXPECT_NEAR(1.0 / p.z(), (cam.eye - cam.target).norm(), 1e-9);
  // +z up in the world is up on screen (smaller y).
  EXPECT_LT(view.project(cam.target + Vec3(0, 0, 0.1)).y(), 50);
}

TEST(Camera, FrameBoxKeepsEveryCornerInsideAndIsTight) {
  const Eigen::AlignedBox3d box(Vec3(-0.3, 0.1, 0.0), Vec3(0.5, 0.4, 0.05));
  for (const auto& [w, h] : {std::pair{960, 540}, std::pair{120, 160}, std::pair{100, 100}}) {
    const Camera cam = frame_box(box, w, h);
    const View view(cam, w, h);
    double xmin = w, xmax = 0, ymin = h, ymax = 0;
    for (int k = 0; k < 8; ++k) {
      const Eigen::Vector3d p =
          view.project(box.corner(static_cast<Eigen::AlignedBox3d::CornerType>(k)));
      EXPECT_GT(p.z(), 0);
      xmin = std::min(xmin, p.x()), xmax = std::max(xmax, p.x());
      ymin = std::min(ymin, p.y()), ymax = std::max(ymax, p.y());
    }
    EXPECT_GE(xmin, 0);
    EXPECT_LE(xmax, w);
    EXPECT_GE(ymin, 0);
    EXPECT_LE(ymax, h);
    // Tight: the box fills the image to the margin in one direction.
    EXPECT_GT(std::max((xmax - xmin) / w, (ymax - ymin) / h), 0.8) << w << "x" << h;
  }
}

TEST(Camera, DefaultCameraFramesEveryVertexOfEveryFrame) {
  const auto dir = test::write_fixture_run("camera_frames");
  const RunData run = load_run(dir);
  ASSERT_EQ(run.frames.size(), 3u);
  ASSERT_FALSE(run.camera) << "the fixture's camera has set = false";
  RenderOptions opt;
  opt.width = 160;
  opt.height = 120;
  const Camera cam = frame_camera(run, opt, run_bounds(run));
  const View view(cam, opt.width, opt.height);
  int checked = 0;
  for (int f : run.frames) {
    const FrameData fd = load_frame(run, f);
    for (const LayerFrame& l : fd.layers)
      for (Eigen::Index i = 0; i < l.x.rows(); ++i) {
        const Eigen::Vector3d p = view.project(l.x.row(i).transpose());
        ASSERT_GT(p.z(), 0);
        EXPECT_GE(p.x(), 0);
        EXPECT_LE(p.x(), opt.width);
        EXPECT_GE(p.y(), 0);
        EXPECT_LE(p.y(), opt.height);
        ++checked;
      }
  }
  EXPECT_EQ(checked, 3 * 2 * 49);
}

TEST(Camera, SceneCameraAndCommandLineCameraOverrideTheFraming) {
  RunData run;
  RenderOptions opt;
  const Eigen::AlignedBox3d box(Vec3(0, 0, 0), Vec3(1, 1, 1));
  Camera scene_cam;
  scene_cam.eye = Vec3(5, 5, 5);
  run.camera = scene_cam;
  EXPECT_EQ(frame_camera(run, opt, box).eye, Vec3(5, 5, 5));
  opt.camera = parse_camera("1,2,3:0,0,0:25");
  EXPECT_EQ(frame_camera(run, opt, box).eye, Vec3(1, 2, 3));
  EXPECT_EQ(frame_camera(run, opt, box).fov_deg, 25);
}

TEST(Camera, ParseCameraAcceptsEyeTargetAndOptionalFov) {
  const Camera c = parse_camera("0.5,-2,1:0,0,0.1");
  EXPECT_EQ(c.eye, Vec3(0.5, -2, 1));
  EXPECT_EQ(c.target, Vec3(0, 0, 0.1));
  EXPECT_EQ(c.fov_deg, 40);
  for (const char* bad : {"", "1,2:0,0,0", "1,2,3", "1,2,3:0,0,0:", "1,2,3:0,0,0:200",
                          "a,b,c:0,0,0", "1,2,3:1,2,3", "1,2,3:0,0,0:30:4"}) {
    try {
      parse_camera(bad);
      ADD_FAILURE() << "accepted '" << bad << "'";
    } catch (const Error& e) {
      EXPECT_EQ(e.kind(), ErrorKind::Usage) << bad;
    }
  }
}

}  // namespace
}  // namespace lamina::render
