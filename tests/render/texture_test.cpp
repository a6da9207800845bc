// Layer textures (scene layers[].texture): how the image is laid over material space, and a
// rendered two-layer sheet whose upper layer is torn away over a square, where the lower
// layer's texture must show, and its plain colour when the run has no texture copy.
#include <gtest/gtest.h>

#include <cmath>
#include <sstream>

#include "lamina/core/atomic_file.hpp"
#include "lamina/io/image.hpp"
#include "lamina/io/ply.hpp"
#include "lamina/render/camera.hpp"
#include "lamina/render/color.hpp"
#include "lamina/render/render_run.hpp"
#include "lamina/render/texture_image.hpp"
#include "render/fixture.hpp"
#include "support/test_support.hpp"

namespace lamina::render {
namespace {

namespace fs = std::filesystem;

Image two_by_two() {
  // Top row red, green; bottom row blue, white (sRGB 255 = linear 1).
  Image img(2, 2);
  const std::uint8_t px[4][3] = {{255, 0, 0}, {0, 255, 0}, {0, 0, 255}, {255, 255, 255}};
  for (int k = 0; k < 4; ++k)
    for (int c = 0; c < 3; ++c) img.at(k % 2, k / 2)[c] = px[k][c];
  return img;
}

TEST(LayerTexture, TheImagesBottomLeftCornerSitsAtTheMaterialOriginAndRepeats) {
  const TextureImage t(two_by_two(), Vec2(0.2, 0.4));
  // Pixel centres: u = 0.05 / 0.15, v = 0.1 (bottom row) / 0.3 (top row).
  EXPECT_LT((t.at(Vec2(0.05, 0.1)) - Color(0, 0, 1)).norm(), 1e-6);
  EXPECT_LT((t.at(Vec2(0.15, 0.1)) - Color(1, 1, 1)).norm(), 1e-6);
  EXPECT_LT((t.at(Vec2(0.05, 0.3)) - Color(1, 0, 0)).norm(), 1e-6);
  EXPECT_LT((t.at(Vec2(0.15, 0.3)) - Color(0, 1, 0)).norm(), 1e-6);
  // One period away, in either direction, the same colour.
  EXPECT_LT((t.at(Vec2(0.05 + 0.2, 0.3 - 0.4)) - Color(1, 0, 0)).norm(), 1e-6);
  EXPECT_LT((t.at(Vec2(0.15 - 0.6, 0.1 + 0.8)) - Color(1, 1, 1)).norm(), 1e-6);
  // Bilinear between centres: halfway between blue and white, and the mean of all four.
  EXPECT_LT((t.at(Vec2(0.1, 0.1)) - Color(0.5, 0.5, 1)).norm(), 1e-6);
  EXPECT_LT((t.at(Vec2(0.1, 0.2)) - Color(0.5, 0.5, 0.5)).norm(), 1e-6);
  // Across the seam the image wraps: u = 0 is halfway between its last and first column.
  EXPECT_LT((t.at(Vec2(0.0, 0.1)) - Color(0.5, 0.5, 1)).norm(), 1e-6);
}

// Layer 0 (orange) over [0, 0.3]² at z = 0 with the faces over [0.1, 0.2]² torn away;
// layer 1 a gap below, whole, its texture green for u < 0.15 and magenta beyond.
constexpr int kWidth = 480, kHeight = 480;
const Color kGreen(0.1f, 0.8f, 0.1f), kMagenta(0.8f, 0.1f, 0.7f);

fs::path write_torn_run(const std::string& name, bool with_texture) {
  const fs::path dir = test::fresh_dir(name);
  fs::create_directories(dir / "frames");
  write_file_atomic(dir / "scene.resolved.json", R"({
  "version": 1, "name": "torn", "time": {"fps": 24, "substeps": 10, "frames": 0},
  "materials": {"paper": {}},
  "sheet": {"size": [0.3, 0.3],
            "layers": [{"material": "paper", "color": [0.9, 0.45, 0.1]},
                       {"material": "paper", "color": "#3366e6",
                        "texture": {"image": "/nowhere/fibres.png", "size": [0.3, 0.3]}}]},
  "output": {"every": 1, "formats": ["ply"]}
})");
  if (with_texture) {
    Image img(16, 16);
    for (int y = 0; y < 16; ++y)
      for (int x = 0; x < 16; ++x) {
        const Color& c = x < 8 ? kGreen : kMagenta;
        for (int k = 0; k < 3; ++k) img.at(x, y)[k] = linear_to_srgb8(c[k]);
      }
    fs::create_directories(dir / "textures");
    write_png(dir / "textures" / "layer1.png", img);
  }
  const MaterialMesh m = test::fixture_material(false);
  for (int layer = 0; layer < 2; ++layer) {
    LayerFrame fr;
    const Eigen::Index n = m.X.rows();
    fr.x.resize(n, 3);
    for (Eigen::Index i = 0; i < n; ++i) fr.x.row(i) = Vec3(m.X(i, 0), m.X(i, 1), -1.5e-4 * layer);
    fr.uv = m.X;
    fr.v = Points3::Zero(n, 3);
    std::vector<Eigen::Vector3i> kept;
    for (Eigen::Index f = 0; f < m.F.rows(); ++f) {
      const Vec2 c = (m.X.row(m.F(f, 0)) + m.X.row(m.F(f, 1)) + m.X.row(m.F(f, 2))) / 3.0;
      const bool hole = c.x() > 0.1 && c.x() < 0.2 && c.y() > 0.1 && c.y() < 0.2;
      if (layer == 1 || !hole) kept.push_back(m.F.row(f).transpose());
    }
    fr.faces.resize(static_cast<Eigen::Index>(kept.size()), 3);
    for (std::size_t f = 0; f < kept.size(); ++f)
      fr.faces.row(static_cast<Eigen::Index>(f)) = kept[f].transpose();
    fr.stress = Points3::Zero(fr.faces.rows(), 3);
    write_file_atomic(dir / "frames" / ("layer" + std::to_string(layer) + "_00000.ply"),
                      encode_layer_ply(fr, {"torn"}));
  }
  return dir;
}

Camera above() {
  Camera cam;
  cam.eye = Vec3(0.15, -0.05, 0.9);
  cam.target = Vec3(0.15, 0.15, 0.0);
  cam.fov_deg = 30;
  return cam;
}

/// Linear colour of the pixel where material point uv (on z = 0) lands.
Color colour_at(const Image& img, const Vec2& uv) {
  const View view(above(), kWidth, kHeight);
  return test::linear_at(img, view.project(Vec3(uv.x(), uv.y(), 0.0)));
}

using test::hue_distance;

Image render(const fs::path& dir) {
  RenderOptions opt;
  opt.width = kWidth;
  opt.height = kHeight;
  opt.camera = above();
  std::ostringstream progress;
  render_run(dir, opt, progress);
  return read_png(dir / "render" / "frame_00000.png");
}

TEST(LayerTexture, TheLowerLayersTextureShowsWhereTheUpperLayerIsTornAway) {
  const Image img = render(write_torn_run("texture_torn", true));
  const Color orange = test::kLayer0Color;
  // Inside the hole: the texture's two halves, each where the material coordinates put it.
  for (const Vec2& uv : {Vec2(0.115, 0.12), Vec2(0.12, 0.18), Vec2(0.13, 0.15)})
    EXPECT_LT(hue_distance(colour_at(img, uv), kGreen), 0.05) << uv.transpose();
  for (const Vec2& uv : {Vec2(0.185, 0.12), Vec2(0.18, 0.18), Vec2(0.17, 0.15)})
    EXPECT_LT(hue_distance(colour_at(img, uv), kMagenta), 0.05) << uv.transpose();
  // Outside it the upper layer covers the texture, on both sides of u = 0.15.
  for (const Vec2& uv : {Vec2(0.05, 0.05), Vec2(0.25, 0.25), Vec2(0.12, 0.25), Vec2(0.18, 0.05)})
    EXPECT_LT(hue_distance(colour_at(img, uv), orange), 0.05) << uv.transpose();
}

TEST(LayerTexture, WithoutTheRunsCopyTheLayerShowsItsPlainColour) {
  const Image img = render(write_torn_run("texture_missing", false));
  for (const Vec2& uv : {Vec2(0.12, 0.15), Vec2(0.18, 0.15)})
    EXPECT_LT(hue_distance(colour_at(img, uv), test::layer1_color()), 0.05) << uv.transpose();
}

}  // namespace
}  // namespace lamina::render
