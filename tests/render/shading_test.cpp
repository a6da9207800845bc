// Smooth shading and the ground's soft shadow: per-node normals (radial on a sphere, split at
// a cut, sharp at a crease), a curved sheet whose brightness no longer steps at facet edges,
// a shadow map whose penumbra grows with height and that lands where the light puts it, the
// rendered shadow's depth, and a golden of both together.
#include <gtest/gtest.h>

#include <cmath>

#include "lamina/io/image.hpp"
#include "lamina/render/camera.hpp"
#include "lamina/render/color.hpp"
#include "lamina/render/world_view.hpp"
#include "render/fixture.hpp"

namespace lamina::render {
namespace {

/// A UV sphere of `rings` × `segments` quads, each split in two.
Surface uv_sphere(const Vec3& centre, double radius, int rings, int segments) {
  Surface s;
  s.x.resize((rings + 1) * segments, 3);
  for (int i = 0; i <= rings; ++i)
    for (int j = 0; j < segments; ++j) {
      const double th = M_PI * i / rings, ph = 2 * M_PI * j / segments;
      s.x.row(i * segments + j) = centre + radius * Vec3(std::sin(th) * std::cos(ph),
                                                         std::sin(th) * std::sin(ph), std::cos(th));
    }
  std::vector<Eigen::Vector3i> f;
  for (int i = 0; i < rings; ++i)
    for (int j = 0; j < segments; ++j) {
      const int a = i * segments + j, b = i * segments + (j + 1) % segments;
      const int c = a + segments, d = b + segments;
      if (i > 0) f.emplace_back(a, c, b);
      if (i + 1 < rings) f.emplace_back(b, c, d);
    }
  s.faces.resize(static_cast<Eigen::Index>(f.size()), 3);
  for (std::size_t k = 0; k < f.size(); ++k) s.faces.row(static_cast<Eigen::Index>(k)) = f[k];
  return s;
}

/// A quarter cylinder of radius r about the x axis, `facets` strips from angle 0 (facing −y)
/// to 90° (facing +z), `length` long; its outside faces the eye at (0, −3, 1.5).
Surface quarter_cylinder(double r, double length, int facets) {
  Surface s;
  s.x.resize(2 * (facets + 1), 3);
  for (int k = 0; k <= facets; ++k) {
    const double a = 0.5 * M_PI * k / facets;
    const Vec3 p(0, -r * std::cos(a), r * std::sin(a));
    s.x.row(2 * k) = p + Vec3(-0.5 * length, 0, 0);
    s.x.row(2 * k + 1) = p + Vec3(0.5 * length, 0, 0);
  }
  s.faces.resize(2 * facets, 3);
  for (int k = 0; k < facets; ++k) {
    s.faces.row(2 * k) = Eigen::Vector3i(2 * k, 2 * k + 1, 2 * k + 3);
    s.faces.row(2 * k + 1) = Eigen::Vector3i(2 * k, 2 * k + 3, 2 * k + 2);
  }
  s.front = Color(0.8f, 0.78f, 0.7f);
  s.back = s.front;
  return s;
}

/// A horizontal square of side `side` centred at `centre`, facing up.
Surface square(const Vec3& centre, double side) {
  Surface s;
  s.x.resize(4, 3);
  const double h = 0.5 * side;
  s.x.row(0) = centre + Vec3(-h, -h, 0);
  s.x.row(1) = centre + Vec3(h, -h, 0);
  s.x.row(2) = centre + Vec3(h, h, 0);
  s.x.row(3) = centre + Vec3(-h, h, 0);
  s.faces.resize(2, 3);
  s.faces << 0, 1, 2, 0, 2, 3;
  s.casts_shadow = true;
  return s;
}

double luma(const Image& img, int x, int y) {
  const Eigen::Vector3f c = test::linear_at(img, Eigen::Vector3d(x + 0.5, y + 0.5, 0));
  return 0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2];
}

TEST(VertexNormals, OnATessellatedSphereTheyPointRadially) {
  const Surface s = uv_sphere(Vec3(0.1, -0.2, 0.3), 0.5, 24, 48);
  const Points3 n = vertex_normals(s.x, s.faces);
  double worst = 0;
  // Every node but the poles' copies (each on one face only).
  for (Eigen::Index i = 48; i < s.x.rows() - 48; ++i) {
    const Vec3 radial = (Vec3(s.x.row(i)) - Vec3(0.1, -0.2, 0.3)).normalized();
    EXPECT_NEAR(n.row(i).norm(), 1.0, 1e-12);
    worst = std::max(worst, std::acos(std::clamp(radial.dot(n.row(i)), -1.0, 1.0)));
  }
  // 7.5° rings: the angle-weighted mean is off the radius by well under a ring step.
  EXPECT_LT(worst * 180 / M_PI, 1.0);
}

TEST(VertexNormals, APlaneIsExactAndNodesSplitAtACutKeepTheirOwnFace) {
  // Two faces folded by 90° along the edge x = 0: joined, the fold nodes' normal lies half
  // way; with the fold nodes duplicated (a cut), each side keeps its own face's normal.
  Points3 x(4, 3);
  x << 0, 0, 0, 0, 1, 0, -1, 0, 0, 0, 0, 1;  // face A in z = 0 (normal +z), B in x = 0 (−x)
  Triangles joined(2, 3);
  joined << 0, 1, 2, 0, 3, 1;
  const Points3 nj = vertex_normals(x, joined);
  EXPECT_NEAR(nj.row(2).dot(Vec3(0, 0, 1)), 1.0, 1e-12);
  EXPECT_NEAR(nj.row(3).dot(Vec3(-1, 0, 0)), 1.0, 1e-12);
  // The fold nodes have equal corners in both faces (90° at node 0, 45° at node 1).
  const Vec3 half = Vec3(-1, 0, 1).normalized();
  EXPECT_NEAR(nj.row(0).dot(half), 1.0, 1e-12);
  EXPECT_NEAR(nj.row(1).dot(half), 1.0, 1e-12);

  Points3 xs(6, 3);
  xs << 0, 0, 0, 0, 1, 0, -1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0;
  Triangles split(2, 3);
  split << 0, 1, 2, 4, 3, 5;
  const Points3 ns = vertex_normals(xs, split);
  for (int i : {0, 1}) EXPECT_NEAR(ns.row(i).dot(Vec3(0, 0, 1)), 1.0, 1e-12);
  for (int i : {4, 5}) EXPECT_NEAR(ns.row(i).dot(Vec3(-1, 0, 0)), 1.0, 1e-12);
}

TEST(SmoothShading, ACurvedSheetHasNoBrightnessStepsAtItsFacetEdges) {
  const Camera cam{Vec3(0, -3, 1.5), Vec3(0, -0.25, 0.25), Vec3(0, 0, 1), 30};
  WorldStyle style;
  style.supersample = 2;
  auto render = [&](bool smooth) {
    WorldScene scene;
    Surface s = quarter_cylinder(0.5, 1.0, 8);
    s.smooth = smooth;
    scene.surfaces.push_back(s);
    return draw_world(scene, cam, 240, 240, style);
  };
  const Image flat = render(false), smooth = render(true);
  // Down the middle column, over the sheet (pixels whose colour is not the background):
  // the largest jump between neighbouring pixels, and the mean.
  auto profile = [&](const Image& img, double& max_step, double& mean) {
    const Image bg = draw_world(WorldScene{}, cam, 240, 240, style);
    max_step = 0;
    mean = 0;
    int n = 0;
    double prev = -1;
    for (int y = 0; y < 240; ++y) {
      const bool on = std::abs(luma(img, 120, y) - luma(bg, 120, y)) > 0.02;
      // Skip the silhouette rows: their pixels mix sheet and background.
      const bool inner = on && y > 0 && y < 239 &&
                         std::abs(luma(img, 120, y - 1) - luma(bg, 120, y - 1)) > 0.02 &&
                         std::abs(luma(img, 120, y + 1) - luma(bg, 120, y + 1)) > 0.02;
      if (!inner) {
        prev = -1;
        continue;
      }
      const double l = luma(img, 120, y);
      if (prev >= 0) max_step = std::max(max_step, std::abs(l - prev));
      prev = l;
      mean += l;
      ++n;
    }
    ASSERT_GT(n, 60);
    mean /= n;
  };
  double flat_step = 0, flat_mean = 0, smooth_step = 0, smooth_mean = 0;
  profile(flat, flat_step, flat_mean);
  profile(smooth, smooth_step, smooth_mean);
  // 11.25° per facet: flat shading steps by several per cent of the brightness at each
  // facet edge; per-pixel normals change it by a fraction of that from pixel to pixel.
  EXPECT_GT(flat_step, 0.03 * flat_mean) << flat_step;
  EXPECT_LT(smooth_step, 0.25 * flat_step) << smooth_step << " vs " << flat_step;
  // The same light on average.
  EXPECT_NEAR(smooth_mean, flat_mean, 0.03 * flat_mean);
}

TEST(SmoothShading, AFoldSharperThanTheCreaseAngleStaysSharp) {
  // A 90° fold of two joined quads: beyond the crease angle the corners keep their face
  // normals, so the two sides are two flat tones meeting in a step, as in flat shading.
  const Camera cam{Vec3(1.5, -3, 1.8), Vec3(0, 0, 0.2), Vec3(0, 0, 1), 30};
  WorldStyle style;
  style.supersample = 2;
  auto render = [&](bool smooth) {
    Surface s;
    s.x.resize(6, 3);
    s.x << -0.5, -0.5, 0, 0, -0.5, 0, 0, 0.5, 0, -0.5, 0.5, 0, 0, -0.5, 0.5, 0, 0.5, 0.5;
    s.faces.resize(4, 3);
    s.faces << 0, 1, 2, 0, 2, 3, 1, 4, 5, 1, 5, 2;
    s.front = s.back = Color(0.8f, 0.8f, 0.8f);
    s.smooth = smooth;
    WorldScene scene;
    scene.surfaces.push_back(s);
    return draw_world(scene, cam, 200, 200, style);
  };
  const Image flat = render(false), smooth = render(true);
  int differ = 0;
  for (std::size_t i = 0; i < flat.rgb.size(); ++i) differ += flat.rgb[i] != smooth.rgb[i];
  EXPECT_EQ(differ, 0);
}

TEST(GroundShadow, UnderASquareItIsFullEdgesHalfAndItsPenumbraGrowsWithHeight) {
  const Camera cam{Vec3(0, -3, 2), Vec3(0, 0, 0), Vec3(0, 0, 1), 35};
  const View view(cam, 200, 200);
  Ground g;
  g.tilt = 0;  // straight down: the shadow is the square's footprint
  g.softness = 0.1;
  auto edge_profile = [&](double height, double& width) {
    const ShadowMap m = ground_shadow({square(Vec3(0, 0, height), 0.4)}, g, view, 400);
    EXPECT_NEAR(m.at(Vec3(0, 0, 0)), 1.0, 1e-6);
    EXPECT_NEAR(m.at(Vec3(0.6, 0, 0)), 0.0, 1e-6);
    // On the footprint's edge (x = 0.2) half the light is blocked.
    EXPECT_NEAR(m.at(Vec3(0.2, 0, 0)), 0.5, 0.04);
    // The penumbra: from 90 % to 10 % coverage along +x.
    double x90 = 0, x10 = 0;
    for (double x = 0; x < 0.6; x += 1e-4) {
      const float c = m.at(Vec3(x, 0, 0));
      if (c >= 0.9f) x90 = x;
      if (c >= 0.1f) x10 = x;
    }
    width = x10 - x90;
  };
  double w1 = 0, w2 = 0;
  edge_profile(0.2, w1);
  edge_profile(0.4, w2);
  // The blur is a tent of full width 2·tan(softness)·height, the penumbra of a light of that
  // angular radius; a tent of half-width a rises from 10 % to 90 % over 2(1 − √0.2)·a.
  const double tent = 2 * (1 - std::sqrt(0.2));
  EXPECT_NEAR(w1, tent * std::tan(0.1) * 0.2, 0.15 * w1);
  EXPECT_NEAR(w2, tent * std::tan(0.1) * 0.4, 0.15 * w2);
  EXPECT_NEAR(w2 / w1, 2.0, 0.3);
}

TEST(GroundShadow, ATiltedLightShiftsTheShadowByHeightTimesTheTangent) {
  const Camera cam{Vec3(0, -3, 2), Vec3(0, 0, 0), Vec3(0, 0, 1), 35};
  const View view(cam, 200, 200);
  Ground g;
  g.tilt = 0.3;
  g.softness = 0.02;
  const double h = 0.5;
  const ShadowMap m = ground_shadow({square(Vec3(0, 0, h), 0.2)}, g, view, 400);
  EXPECT_NEAR(std::acos(m.light.dot(Vec3(0, 0, 1))), 0.3, 1e-12);
  const Vec3 horizontal = Vec3(m.light.x(), m.light.y(), 0).normalized();
  // The centre of the shadow lies away from the light, h·tan(tilt) from under the square.
  const Vec3 centre = -h * std::tan(0.3) * horizontal;
  EXPECT_NEAR(m.at(centre), 1.0, 1e-6);
  EXPECT_NEAR(m.at(Vec3(0, 0, 0) + 0.3 * h * std::tan(0.3) * horizontal), 0.0, 1e-6);
}

TEST(GroundShadow, TheRenderedGroundIsDarkenedByItsStrengthUnderTheSheet) {
  const Camera cam{Vec3(0, -2.5, 2.0), Vec3(0, 0, 0), Vec3(0, 0, 1), 40};
  WorldStyle style;
  style.supersample = 2;
  WorldScene scene;
  Surface sheet = square(Vec3(0, 0, 0.3), 0.5);
  sheet.front = sheet.back = Color(0.8f, 0.3f, 0.2f);
  scene.surfaces.push_back(sheet);
  Ground g;
  g.tilt = 0.4;
  g.softness = 0.03;
  g.half_size = 20;
  g.fade_start = 5;
  scene.ground = g;
  const Image img = draw_world(scene, cam, 400, 400, style);
  const View view(cam, 400, 400);
  const ShadowMap m = ground_shadow(scene.surfaces, g, view);
  // The shadow's centre on the ground, and a lit ground point as far from the sheet.
  const Vec3 horizontal = Vec3(m.light.x(), m.light.y(), 0).normalized();
  const Vec3 shaded = -0.3 * std::tan(0.4) * horizontal;
  ASSERT_NEAR(m.at(shaded), 1.0, 1e-6);
  const Vec3 lit(-0.9, 0.0, 0.0);
  ASSERT_NEAR(m.at(lit), 0.0, 1e-6);
  const Eigen::Vector3d ps = view.project(shaded), pl = view.project(lit);
  // The sheet must not hide the shadow's centre from this camera.
  const Eigen::Vector3f cs = test::linear_at(img, ps), cl = test::linear_at(img, pl);
  EXPECT_LT(test::hue_distance(cs, g.color), 0.05);
  EXPECT_NEAR(cs[1] / cl[1], 1.0 - g.strength, 0.02);
}

TEST(SmoothShading, ACurvedSheetAndASphereWithTheirShadowsMatchTheGolden) {
  const Camera cam{Vec3(1.2, -2.6, 1.6), Vec3(0, 0, 0.35), Vec3(0, 0, 1), 35};
  WorldScene scene;
  Surface sheet = quarter_cylinder(0.45, 0.9, 10);
  sheet.smooth = true;
  sheet.casts_shadow = true;
  for (Eigen::Index i = 0; i < sheet.x.rows(); ++i) sheet.x(i, 2) += 0.15;
  sheet.back = Color(0.3f, 0.4f, 0.6f);
  scene.surfaces.push_back(sheet);
  Surface ball = uv_sphere(Vec3(0.55, 0.35, 0.6), 0.18, 12, 24);
  ball.front = ball.back = Color(0.45f, 0.5f, 0.6f);
  ball.smooth = true;
  ball.casts_shadow = true;
  scene.surfaces.push_back(ball);
  Ground g;
  g.half_size = 12;
  g.fade_start = 2;
  scene.ground = g;
  WorldStyle style;
  style.supersample = 2;
  EXPECT_EQ(test::compare_with_golden(draw_world(scene, cam, 320, 240, style), "smooth_shadow"),
            "");
}

}  // namespace
}  // namespace lamina::render
