#include "render/fixture.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <sstream>

#include "lamina/core/atomic_file.hpp"
#include "lamina/render/color.hpp"
#include "support/test_support.hpp"

namespace lamina::test {
namespace {

constexpr int kCells = 6;
constexpr double kCell = 0.05;
constexpr double kGap = 0.008;

int vid(int i, int j) { return j * (kCells + 1) + i; }

/// The fold: walls at u ≤ 0.1 and u ≥ 0.2 stand up from a floor, all normals inward.
Vec3 fold(double u, double v, int layer, int frame) {
  Vec3 p, n;
  if (u <= 0.1) {
    p = Vec3(0.1, v, 0.1 - u);
    n = u < 0.1 ? Vec3(1, 0, 0) : Vec3(1, 0, 1).normalized();
  } else if (u >= 0.2) {
    p = Vec3(0.2, v, u - 0.2);
    n = u > 0.2 ? Vec3(-1, 0, 0) : Vec3(-1, 0, 1).normalized();
  } else {
    p = Vec3(u, v, 0.0);
    n = Vec3(0, 0, 1);
  }
  // The sheet sags a little more each frame, so the frames differ.
  p.z() -= 0.004 * frame * std::sin(3.14159265358979 * v / 0.3);
  return p - layer * kGap * n;
}

}  // namespace

Eigen::Vector3f layer1_color() {
  render::Color c;
  render::parse_hex_color("#3366e6", c);
  return c;
}

MaterialMesh fixture_material(bool cuts) {
  MaterialMesh m;
  const int nv = (kCells + 1) * (kCells + 1);
  m.X.resize(nv, 2);
  for (int j = 0; j <= kCells; ++j)
    for (int i = 0; i <= kCells; ++i) {
      m.X.row(vid(i, j)) = Vec2(i * kCell, j * kCell);
      m.vertex_id.push_back(vid(i, j));
    }
  m.F.resize(2 * kCells * kCells, 3);
  for (int j = 0; j < kCells; ++j)
    for (int i = 0; i < kCells; ++i) {
      const int q = 2 * (j * kCells + i);
      m.F.row(q) = Eigen::Vector3i(vid(i, j), vid(i + 1, j), vid(i + 1, j + 1));
      m.F.row(q + 1) = Eigen::Vector3i(vid(i, j), vid(i + 1, j + 1), vid(i, j + 1));
    }
  auto add = [&](int a, int b, std::uint32_t mask, EdgeKind kind) {
    m.edges.push_back({std::min(a, b), std::max(a, b), mask, kind});
  };
  for (int i = 0; i < kCells; ++i) {
    add(vid(i, 0), vid(i + 1, 0), 0, EdgeKind::Boundary);
    add(vid(i, kCells), vid(i + 1, kCells), 0, EdgeKind::Boundary);
    add(vid(0, i), vid(0, i + 1), 0, EdgeKind::Boundary);
    add(vid(kCells, i), vid(kCells, i + 1), 0, EdgeKind::Boundary);
  }
  add(vid(0, 3), vid(1, 3), 0b11, EdgeKind::PreCut);
  if (cuts) {
    add(vid(1, 3), vid(2, 3), 0b01, EdgeKind::Cut);
    add(vid(2, 3), vid(3, 3), 0b01, EdgeKind::Cut);
    add(vid(3, 3), vid(4, 3), 0b11, EdgeKind::Cut);
  }
  return m;
}

LayerFrame fixture_layer(int layer, int frame) {
  const MaterialMesh m = fixture_material(false);
  LayerFrame fr;
  const Eigen::Index n = m.X.rows();
  fr.x.resize(n, 3);
  fr.uv = m.X;
  fr.v = Points3::Zero(n, 3);
  for (Eigen::Index i = 0; i < n; ++i) fr.x.row(i) = fold(m.X(i, 0), m.X(i, 1), layer, frame);
  fr.faces = m.F;
  fr.stress = Points3::Zero(m.F.rows(), 3);
  // Tension σ_vv, strongest ahead of the crack tip at (0.2, 0.15).
  for (Eigen::Index f = 0; f < m.F.rows(); ++f) {
    const Vec2 c = (m.X.row(m.F(f, 0)) + m.X.row(m.F(f, 1)) + m.X.row(m.F(f, 2))) / 3.0;
    const double r = (c - Vec2(0.2, 0.15)).norm();
    fr.stress(f, 1) = frame * 2e6 / (1.0 + 400.0 * r * r);
  }
  return fr;
}

std::filesystem::path write_fixture_run(const std::string& name, bool with_stats) {
  const std::filesystem::path dir = fresh_dir(name);
  std::filesystem::create_directories(dir / "frames");
  std::filesystem::create_directories(dir / "material");
  write_file_atomic(dir / "scene.resolved.json", R"({
  "version": 1, "name": "fixture", "seed": 0,
  "time": {"fps": 24, "substeps": 10, "frames": 2},
  "materials": {"paper": {"density": 800, "youngs_modulus": 3e9, "poisson_ratio": 0.3,
                          "thickness": 0.0001, "toughness": 40}},
  "fracture": {"criterion": "force"},
  "sheet": {"size": [0.3, 0.3],
            "layers": [{"material": "paper", "color": [0.9, 0.45, 0.1]},
                       {"material": "paper", "color": "#3366e6"}]},
  "obstacles": [{"type": "sphere", "center": [0.15, 0.24, 0.05], "radius": 0.04},
                {"type": "plane", "point": [0, 0, -0.03], "normal": [0, 0, 1]},
                {"type": "box", "center": [0.3, 0.06, 0.0], "size": [0.06, 0.06, 0.06]}],
  "camera": {"set": false, "eye": [0, -2, 1], "target": [0, 0, 0], "up": [0, 0, 1], "fov_deg": 40},
  "output": {"every": 1, "formats": ["ply"], "checkpoint_every": 10}
})");
  for (int frame = 0; frame <= 2; ++frame)
    for (int layer = 0; layer < 2; ++layer)
      write_file_atomic(
          dir / "frames" /
              ("layer" + std::to_string(layer) + "_0000" + std::to_string(frame) + ".ply"),
          encode_layer_ply(fixture_layer(layer, frame), {"fixture"}));
  write_file_atomic(dir / "material" / "00000.ply",
                    encode_material_ply(fixture_material(false), {}));
  write_file_atomic(dir / "material" / "00002.ply",
                    encode_material_ply(fixture_material(true), {}));
  if (with_stats) {
    std::ostringstream s;
    for (int f = 1; f <= 2; ++f) {
      s << R"({"frame": )" << f << R"(, "time": )" << f / 24.0 << R"(, "wall_ms": )" << 30 + 10 * f
        << R"(, "stage_ms": {"remesh": 5, "dynamics": )" << 15 + 5 * f
        << R"(, "fracture": 6, "output": 3}, "triangles": )" << 72 + 10 * f
        << R"(, "vertices": 49, "kinetic_energy": )" << 0.01 * f << R"(, "elastic_energy": 0.02)"
        << R"(, "handle_forces": [[0, 0, )" << f << R"(]], "obstacles": [)"
        << R"({"position": [0.15, 0.24, )" << 0.05 - 0.01 * f
        << R"(], "velocity": [0, 0, -0.24], "rotation": [1,0,0,0,1,0,0,0,1]},)"
        << R"({"position": [0, 0, -0.03]}, {"position": [0.3, 0.06, 0.0]}]})"
        << "\n";
    }
    write_file_atomic(dir / "stats.jsonl", s.str());
  }
  return dir;
}

std::string compare_with_golden(const Image& image, const std::string& name) {
  const std::filesystem::path golden =
      source_dir() / "tests" / "render" / "golden" / (name + ".png");
  const char* update = std::getenv("LAMINA_UPDATE_GOLDEN");
  if (update && std::string(update) == "1") {
    // A golden that approves itself proves nothing: the candidate goes beside the golden,
    // and the test fails until a person has looked at it and replaced the golden by hand.
    const std::filesystem::path candidate = golden.parent_path() / (name + ".new.png");
    write_png(candidate, image);
    return name + ": LAMINA_UPDATE_GOLDEN=1 wrote the candidate " + candidate.string() +
           "; compare it with " + golden.string() +
           " and, if it is right, move it over the golden (the test fails until then)";
  }
  if (!std::filesystem::exists(golden)) return "no golden image " + golden.string();
  const Image ref = read_png(golden);
  const std::filesystem::path actual =
      std::filesystem::path(LAMINA_TEST_TMP) / ("golden-actual-" + name + ".png");
  if (ref.width != image.width || ref.height != image.height) {
    write_png(actual, image);
    return "size " + std::to_string(image.width) + "x" + std::to_string(image.height) +
           " differs from the golden " + std::to_string(ref.width) + "x" +
           std::to_string(ref.height);
  }
  double total = 0;
  std::size_t off = 0;
  for (std::size_t i = 0; i < image.rgb.size(); i += 3) {
    int worst = 0;
    for (int c = 0; c < 3; ++c) {
      const int d = std::abs(int(image.rgb[i + c]) - int(ref.rgb[i + c]));
      total += d;
      worst = std::max(worst, d);
    }
    if (worst > 16) ++off;
  }
  const std::size_t pixels = image.rgb.size() / 3;
  const double mean = total / static_cast<double>(image.rgb.size());
  if (mean <= 1.0 && off <= pixels / 200) return {};
  write_png(actual, image);
  std::ostringstream msg;
  msg << name << ": mean difference " << mean << " levels, " << off << " of " << pixels
      << " pixels off by > 16; actual image in " << actual.string();
  return msg.str();
}

int pixels_near(const Image& img, const Eigen::Vector3f& c, int tol) {
  int n = 0;
  const int r = render::linear_to_srgb8(c[0]), g = render::linear_to_srgb8(c[1]),
            b = render::linear_to_srgb8(c[2]);
  for (std::size_t i = 0; i < img.rgb.size(); i += 3)
    n += std::abs(img.rgb[i] - r) <= tol && std::abs(img.rgb[i + 1] - g) <= tol &&
         std::abs(img.rgb[i + 2] - b) <= tol;
  return n;
}

Eigen::Vector3f linear_at(const Image& img, const Eigen::Vector3d& p) {
  const int x = static_cast<int>(std::floor(p.x())), y = static_cast<int>(std::floor(p.y()));
  EXPECT_TRUE(x >= 0 && x < img.width && y >= 0 && y < img.height) << p.transpose();
  const std::uint8_t* px =
      img.at(std::clamp(x, 0, img.width - 1), std::clamp(y, 0, img.height - 1));
  return Eigen::Vector3f(render::srgb_to_linear(px[0] / 255.0f),
                         render::srgb_to_linear(px[1] / 255.0f),
                         render::srgb_to_linear(px[2] / 255.0f));
}

double hue_distance(const Eigen::Vector3f& pixel, const Eigen::Vector3f& base) {
  if (pixel.maxCoeff() <= 0) return 1.0;
  return (pixel / pixel.maxCoeff() - base / base.maxCoeff()).cwiseAbs().maxCoeff();
}

}  // namespace lamina::test
