// What a rendered frame must show, checked where the camera math puts it rather than
// against a golden: each layer's colour on its own sheet, the sphere's silhouette around
// its projected centre, and the cut strokes on the layers the cuts belong to.
#include <gtest/gtest.h>

#include <cmath>
#include <sstream>

#include "lamina/core/atomic_file.hpp"
#include "lamina/io/image.hpp"
#include "lamina/io/ply.hpp"
#include "lamina/render/camera.hpp"
#include "lamina/render/color.hpp"
#include "lamina/render/render_run.hpp"
#include "render/fixture.hpp"
#include "support/test_support.hpp"

namespace lamina::render {
namespace {

namespace fs = std::filesystem;

// Two flat layers side by side on z = 0, seen from above: layer 0 over [0, 0.3]², layer 1
// the same sheet moved 0.4 m along x. A sphere stands above layer 0's far half.
const Vec3 kShift(0.4, 0.0, 0.0);
const Vec3 kSphere(0.15, 0.25, 0.08);
constexpr double kRadius = 0.04;
constexpr int kWidth = 720, kHeight = 540;  // at 540 rows a cut stroke is 2.5 px wide

Camera top_camera() {
  Camera cam;
  cam.eye = Vec3(0.35, -0.45, 1.1);
  cam.target = Vec3(0.35, 0.15, 0.0);
  cam.fov_deg = 40;
  return cam;
}

/// The fixture's material mesh with its cuts (notch [0, 0.05] in both layers, layer 0 only
/// over [0.05, 0.15], both over [0.15, 0.2], all along v = 0.15), laid flat.
fs::path write_flat_run(const std::string& name) {
  const fs::path dir = test::fresh_dir(name);
  fs::create_directories(dir / "frames");
  fs::create_directories(dir / "material");
  write_file_atomic(dir / "scene.resolved.json", R"({
  "version": 1, "name": "flat", "time": {"fps": 24, "substeps": 10, "frames": 0},
  "materials": {"paper": {}},
  "sheet": {"size": [0.3, 0.3],
            "layers": [{"material": "paper", "color": [0.9, 0.45, 0.1]},
                       {"material": "paper", "color": "#3366e6"}]},
  "obstacles": [{"type": "sphere", "center": [0.15, 0.25, 0.08], "radius": 0.04}],
  "output": {"every": 1, "formats": ["ply"]}
})");
  const MaterialMesh m = test::fixture_material(true);
  for (int layer = 0; layer < 2; ++layer) {
    LayerFrame fr;
    const Eigen::Index n = m.X.rows();
    fr.x.resize(n, 3);
    for (Eigen::Index i = 0; i < n; ++i)
      fr.x.row(i) = Vec3(m.X(i, 0), m.X(i, 1), 0.0) + layer * kShift;
    fr.uv = m.X;
    fr.v = Points3::Zero(n, 3);
    fr.faces = m.F;
    fr.stress = Points3::Zero(m.F.rows(), 3);
    write_file_atomic(dir / "frames" / ("layer" + std::to_string(layer) + "_00000.ply"),
                      encode_layer_ply(fr, {"flat"}));
  }
  write_file_atomic(dir / "material" / "00000.ply", encode_material_ply(m, {}));
  return dir;
}

Image render_flat(const std::string& name, bool cuts = true) {
  const fs::path dir = write_flat_run(name);
  RenderOptions opt;
  opt.width = kWidth;
  opt.height = kHeight;
  opt.camera = top_camera();
  opt.cuts = cuts;
  std::ostringstream progress;
  render_run(dir, opt, progress);
  return read_png(dir / "render" / "frame_00000.png");
}

using test::hue_distance;
using test::linear_at;

TEST(RenderFeatures, EachLayerShowsItsOwnColourWhereTheCameraPutsIt) {
  const Image img = render_flat("features_layers");
  const View view(top_camera(), kWidth, kHeight);
  const Color orange = test::kLayer0Color, blue = test::layer1_color();
  // Cell centres away from the cut line v = 0.15 and from the sphere, on each layer.
  int checked = 0;
  for (const Vec2& uv : {Vec2(0.075, 0.075), Vec2(0.275, 0.025), Vec2(0.225, 0.125),
                         Vec2(0.025, 0.275), Vec2(0.275, 0.275)}) {
    for (int layer = 0; layer < 2; ++layer) {
      const Vec3 world = Vec3(uv.x(), uv.y(), 0.0) + layer * kShift;
      const Color c = linear_at(img, view.project(world));
      const Color& own = layer == 0 ? orange : blue;
      const Color& other = layer == 0 ? blue : orange;
      // Measured 0.0014 (orange) and 0.0010 (blue) from the own colour, 0.96 from the other.
      EXPECT_LT(hue_distance(c, own), 0.02) << "layer " << layer << " at " << uv.transpose();
      EXPECT_GT(hue_distance(c, other), 0.5) << "layer " << layer << " at " << uv.transpose();
      // Lit, not black: the face is seen from its front.
      EXPECT_GT(c.maxCoeff(), 0.3f * own.maxCoeff());
      ++checked;
    }
  }
  EXPECT_EQ(checked, 10);
}

TEST(RenderFeatures, SphereSilhouetteIsWhereTheCameraProjectsIt) {
  const Image img = render_flat("features_sphere");
  const View view(top_camera(), kWidth, kHeight);
  const Color sphere = srgb8(150, 162, 184);
  const Eigen::Vector3d centre = view.project(kSphere);
  // The silhouette's radius in pixels: the sphere's angular radius asin(r / distance) on the
  // focal length that maps the view's vertical half-angle to half the image height.
  const double distance = (kSphere - top_camera().eye).norm();
  const double focal = 0.5 * kHeight / std::tan(0.5 * top_camera().fov_deg * M_PI / 180.0);
  const double radius_px = focal * std::tan(std::asin(kRadius / distance));
  ASSERT_GT(radius_px, 15.0);
  // Along 16 directions: sphere-coloured inside 0.8 of the radius (measured ≤ 0.0074 from
  // its hue), something else outside 1.2 of it (the orange sheet, 0.89, or the background,
  // 0.26). The silhouette is 23.7 px in radius here.
  for (int k = 0; k < 16; ++k) {
    const double a = 2 * M_PI * k / 16;
    const Eigen::Vector3d dir(std::cos(a), std::sin(a), 0.0);
    const Color inside = linear_at(img, centre + 0.8 * radius_px * dir);
    const Color outside = linear_at(img, centre + 1.2 * radius_px * dir);
    EXPECT_LT(hue_distance(inside, sphere), 0.03) << "direction " << k;
    EXPECT_GT(hue_distance(outside, sphere), 0.1) << "direction " << k;
  }
  EXPECT_LT(hue_distance(linear_at(img, centre), sphere), 0.03);
}

TEST(RenderFeatures, CutStrokesFollowTheCutsOfEachLayer) {
  const Image img = render_flat("features_cuts");
  const View view(top_camera(), kWidth, kHeight);
  const Color red = srgb8(230, 40, 20);
  // The reddest pixel in the 3×3 block around a point: a 2.5 px stroke covers the centre
  // pixel of its line, and this allows for the half-pixel the projection may fall beside it.
  auto reddest = [&](const Vec3& world) {
    const Eigen::Vector3d p = view.project(world);
    double best = 1.0;
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) {
        const Color c = linear_at(img, p + Eigen::Vector3d(dx, dy, 0));
        best = std::min(best, double((c - red).cwiseAbs().maxCoeff()));
      }
    return best;
  };
  // Points along v = 0.15: u in the notch (both layers), in layer 0's own cut, and in the
  // cut through both; past u = 0.2 the sheet is whole.
  struct Probe {
    double u;
    bool cut[2];
  };
  for (const Probe& p :
       {Probe{0.025, {true, true}}, Probe{0.075, {true, false}}, Probe{0.125, {true, false}},
        Probe{0.175, {true, true}}, Probe{0.25, {false, false}}}) {
    for (int layer = 0; layer < 2; ++layer) {
      const double d = reddest(Vec3(p.u, 0.15, 0.0) + layer * kShift);
      // Measured 0 on a stroke; off it, the orange sheet is 0.39 away, the blue one 0.76.
      if (p.cut[layer])
        EXPECT_LT(d, 0.05) << "no stroke at u = " << p.u << " on layer " << layer;
      else
        EXPECT_GT(d, 0.3) << "a stroke at u = " << p.u << " on layer " << layer;
    }
  }
}

TEST(RenderFeatures, NoCutsLeavesTheStrokesOutAndChangesNothingElse) {
  const Image with = render_flat("features_with_cuts"),
              without = render_flat("features_no_cuts", false);
  const Color red = srgb8(230, 40, 20);
  int red_with = 0, red_without = 0, changed = 0;
  for (int y = 0; y < kHeight; ++y)
    for (int x = 0; x < kWidth; ++x) {
      const Eigen::Vector3d p(x + 0.5, y + 0.5, 0);
      red_with += (linear_at(with, p) - red).cwiseAbs().maxCoeff() < 0.05f;
      red_without += (linear_at(without, p) - red).cwiseAbs().maxCoeff() < 0.05f;
      const std::uint8_t *a = with.at(x, y), *b = without.at(x, y);
      changed += a[0] != b[0] || a[1] != b[1] || a[2] != b[2];
    }
  EXPECT_GT(red_with, 50);
  EXPECT_EQ(red_without, 0);
  // Only the strokes (and their anti-aliased borders) differ: a few per cent of the image.
  EXPECT_GE(changed, red_with);
  EXPECT_LT(changed, kWidth * kHeight / 20);
}

}  // namespace
}  // namespace lamina::render
