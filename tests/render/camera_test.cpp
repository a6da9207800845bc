#include <gtest/gtest.h>

#include <sstream>

#include "lamina/core/atomic_file.hpp"
#include "lamina/core/error.hpp"
#include "lamina/io/ply.hpp"
#include "lamina/render/camera.hpp"
#include "lamina/render/frame_scene.hpp"
#include "lamina/render/render_run.hpp"
#include "lamina/render/run_data.hpp"
#include "render/fixture.hpp"
#include "support/test_support.hpp"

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

// A 0.3 m square sheet on z = 0 (a 6×6 grid) in frames 0–2, and in frames 1 and 2 a scrap of
// two triangles torn off it falling 2 m and 4 m below, and a 4 cm ball that starts just above
// the sheet and flies 3 m away. Neither may shrink the sheet in the default camera.
std::filesystem::path write_scrap_run(const std::string& name) {
  const auto dir = test::fresh_dir(name);
  std::filesystem::create_directories(dir / "frames");
  write_file_atomic(dir / "scene.resolved.json", R"({
  "version": 1, "name": "scrap", "time": {"fps": 24, "substeps": 10, "frames": 2},
  "materials": {"paper": {}},
  "sheet": {"size": [0.3, 0.3], "layers": [{"material": "paper"}]},
  "obstacles": [{"type": "sphere", "center": [0.15, 0.15, 0.05], "radius": 0.04}],
  "output": {"every": 1, "formats": ["ply"]}
})");
  const MaterialMesh m = test::fixture_material(false);
  std::ostringstream stats;
  for (int f = 0; f <= 2; ++f) {
    LayerFrame fr;
    const Eigen::Index n = m.X.rows(), extra = f > 0 ? 4 : 0;
    fr.x.resize(n + extra, 3);
    fr.uv.resize(n + extra, 2);
    for (Eigen::Index i = 0; i < n; ++i) {
      fr.x.row(i) = Vec3(m.X(i, 0), m.X(i, 1), 0.0).transpose();
      fr.uv.row(i) = m.X.row(i);
    }
    fr.faces = m.F;
    if (extra) {
      const double z = -2.0 * f;
      fr.x.bottomRows(4) << 0.1, 0.1, z, 0.12, 0.1, z, 0.12, 0.12, z, 0.1, 0.12, z;
      fr.uv.bottomRows(4).setZero();
      fr.faces.conservativeResize(m.F.rows() + 2, 3);
      fr.faces.bottomRows(2) << n, n + 1, n + 2, n, n + 2, n + 3;
    }
    fr.v = Points3::Zero(fr.x.rows(), 3);
    fr.stress = Points3::Zero(fr.faces.rows(), 3);
    write_file_atomic(dir / "frames" / ("layer0_0000" + std::to_string(f) + ".ply"),
                      encode_layer_ply(fr, {"scrap"}));
    if (f > 0)
      stats << R"({"frame": )" << f << R"(, "obstacles": [{"position": [0.15, )" << 1.5 * f
            << R"(, 0.05]}]})"
            << "\n";
  }
  write_file_atomic(dir / "stats.jsonl", stats.str());
  return dir;
}

TEST(Camera, DefaultCameraFramesTheSheetNotAFallingScrapOrABallThatLeft) {
  const RunData run = load_run(write_scrap_run("camera_scrap"));
  ASSERT_EQ(run.frames.size(), 3u);
  RenderOptions opt;
  opt.width = 320;
  opt.height = 180;
  const Camera cam = frame_camera(run, opt, run_bounds(run));
  const View view(cam, opt.width, opt.height);
  double ymin = opt.height, ymax = 0;
  for (const Vec3& corner : {Vec3(0, 0, 0), Vec3(0.3, 0, 0), Vec3(0.3, 0.3, 0), Vec3(0, 0.3, 0)}) {
    const Eigen::Vector3d p = view.project(corner);
    ymin = std::min(ymin, p.y()), ymax = std::max(ymax, p.y());
  }
  // The sheet spans at least a third of the picture's height (with the scrap and the ball's
  // path in the box it was a few per cent).
  EXPECT_GT((ymax - ymin) / opt.height, 1.0 / 3.0) << ymin << " " << ymax;
  // The ball at frame 0, on the sheet, is still in the box.
  const FrameData f0 = load_frame(run, 0);
  EXPECT_TRUE(frame_bounds(run, f0).contains(Vec3(0.15, 0.15, 0.09)));
  // A scrap is left out of its layer's box only below 5 % of the faces.
  const FrameData f2 = load_frame(run, 2);
  const LayerFrame& scrapped = f2.layers[0];
  EXPECT_GT(sheet_bounds(scrapped, 0.0).min().z(), -4.0 - 1e-9);
  EXPECT_LT(sheet_bounds(scrapped, 0.0).min().z(), -3.9);
  EXPECT_EQ(sheet_bounds(scrapped, 0.05).min().z(), 0.0);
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
