// Self-contact's pieces against known answers: the broad phase's tree, continuous collision
// detection, segment distances, the crossing test, and the resolution of two patches of sheet
// thrown into each other.
#include "lamina/physics/self_contact.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <numeric>

#include "lamina/core/rng.hpp"
#include "lamina/physics/box_tree.hpp"
#include "lamina/physics/ccd.hpp"
#include "lamina/physics/contact_surface.hpp"
#include "lamina/physics/edge_edge_distance.hpp"
#include "lamina/physics/self_intersection.hpp"

namespace lamina {
namespace {

Eigen::AlignedBox3d random_box(Rng& rng, double size) {
  const Vec3 c(rng.uniform(0, 1), rng.uniform(0, 1), rng.uniform(0, 1));
  const Vec3 h(rng.uniform(0, size), rng.uniform(0, size), rng.uniform(0, size));
  return Eigen::AlignedBox3d(c - h, c + h);
}

TEST(BoxTree, OverlapsMatchBruteForceBeforeAndAfterARefit) {
  Rng rng(5);
  std::vector<Eigen::AlignedBox3d> boxes;
  for (int i = 0; i < 700; ++i) boxes.push_back(random_box(rng, 0.04));
  BoxTree tree;
  tree.build(boxes);
  for (int round = 0; round < 2; ++round) {
    std::vector<std::pair<int, int>> want_pairs;
    for (int i = 0; i < static_cast<int>(boxes.size()); ++i)
      for (int j = i + 1; j < static_cast<int>(boxes.size()); ++j)
        if (boxes[static_cast<std::size_t>(i)].intersects(boxes[static_cast<std::size_t>(j)]))
          want_pairs.emplace_back(i, j);
    std::vector<std::pair<int, int>> got_pairs =
        tree.overlapping_pairs([](int, int) { return true; });
    std::sort(got_pairs.begin(), got_pairs.end());
    ASSERT_EQ(got_pairs, want_pairs) << "round " << round;
    ASSERT_GT(want_pairs.size(), 50u);  // the test has pairs to find
    // The filter is applied to the pairs, each once.
    std::vector<std::pair<int, int>> odd =
        tree.overlapping_pairs([](int i, int j) { return (i + j) % 2 == 1; });
    std::sort(odd.begin(), odd.end());
    std::vector<std::pair<int, int>> want_odd;
    for (const auto& p : want_pairs)
      if ((p.first + p.second) % 2 == 1) want_odd.push_back(p);
    ASSERT_EQ(odd, want_odd) << "round " << round;
    // Every box moves: the tree keeps its shape and answers for the new boxes.
    for (Eigen::AlignedBox3d& b : boxes) b.translate(Vec3(rng.uniform(-0.3, 0.3), 0.1, -0.2));
    tree.refit(boxes);
  }
  EXPECT_THROW(tree.refit(std::vector<Eigen::AlignedBox3d>(3)), std::invalid_argument);
}

using Corners = std::array<Vec3, 4>;

TEST(Ccd, AVertexFallingThroughATriangleMeetsItHalfWay) {
  const Corners x0 = {Vec3(0.2, 0.2, 1.0), Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0)};
  Corners x1 = x0;
  x1[0] = Vec3(0.2, 0.2, -1.0);
  Impact hit;
  ASSERT_TRUE(vertex_face_impact(x0, x1, 1e-6, &hit));
  EXPECT_NEAR(hit.t, 0.5, 1e-9);
  EXPECT_NEAR(hit.normal.z(), 1.0, 1e-12);  // towards the side it started on
  EXPECT_NEAR(hit.weights[1], -0.6, 1e-9);
  EXPECT_NEAR(hit.weights[2], -0.2, 1e-9);
  EXPECT_NEAR(hit.weights[3], -0.2, 1e-9);
  // Beside the triangle it passes the plane without meeting it.
  Corners beside0 = x0, beside1 = x1;
  beside0[0] = Vec3(0.8, 0.8, 1.0);
  beside1[0] = Vec3(0.8, 0.8, -1.0);
  EXPECT_FALSE(vertex_face_impact(beside0, beside1, 1e-6, &hit));
}

TEST(Ccd, ARisingTriangleMeetsAStillVertexWhereThePlaneReachesIt) {
  // The triangle rises from z = −1 to 1 while tilting; the vertex waits at z = 0.5.
  const Corners x0 = {Vec3(0.25, 0.25, 0.5), Vec3(0, 0, -1), Vec3(1, 0, -1), Vec3(0, 1, -1)};
  const Corners x1 = {Vec3(0.25, 0.25, 0.5), Vec3(0, 0, 1), Vec3(1, 0, 1), Vec3(0, 1, 1)};
  Impact hit;
  ASSERT_TRUE(vertex_face_impact(x0, x1, 1e-6, &hit));
  EXPECT_NEAR(hit.t, 0.75, 1e-9);
  EXPECT_NEAR(hit.normal.z(), 1.0, 1e-12);
}

TEST(Ccd, CrossedEdgesMeetWhenOnePassesTheOther) {
  // An edge along x falls from z = 1 to z = −3 through an edge along y at z = 0.
  const Corners x0 = {Vec3(-1, 0.3, 1), Vec3(1, 0.3, 1), Vec3(0.5, -1, 0), Vec3(0.5, 1, 0)};
  Corners x1 = x0;
  x1[0].z() = x1[1].z() = -3.0;
  Impact hit;
  ASSERT_TRUE(edge_edge_impact(x0, x1, 1e-6, &hit));
  EXPECT_NEAR(hit.t, 0.25, 1e-9);
  EXPECT_NEAR(hit.weights[0], 0.25, 1e-9);  // 1 − s at x = 0.5
  EXPECT_NEAR(hit.weights[1], 0.75, 1e-9);
  EXPECT_NEAR(hit.weights[2], -0.35, 1e-9);  // −(1 − u) at y = 0.3
  EXPECT_NEAR(hit.weights[3], -0.65, 1e-9);
  EXPECT_NEAR(hit.normal.z(), 1.0, 1e-12);
  // Shifted past the other edge's end, it passes by.
  Corners by0 = x0, by1 = x1;
  for (Corners* c : {&by0, &by1})
    for (int k = 0; k < 2; ++k) (*c)[static_cast<std::size_t>(k)].y() = 1.5;
  EXPECT_FALSE(edge_edge_impact(by0, by1, 1e-6, &hit));
}

TEST(EdgeEdgeDistance, SkewParallelAndDegenerateSegments) {
  double s = 0, u = 0;
  // Skew: x-axis segment and a y-directed one 2 above it.
  EXPECT_NEAR(edge_edge_distance_squared(Vec3(0, 0, 0), Vec3(4, 0, 0), Vec3(1, -1, 2),
                                         Vec3(1, 3, 2), &s, &u),
              4.0, 1e-12);
  EXPECT_NEAR(s, 0.25, 1e-12);
  EXPECT_NEAR(u, 0.25, 1e-12);
  // Parallel and overlapping, 0.5 apart.
  EXPECT_NEAR(edge_edge_distance_squared(Vec3(0, 0, 0), Vec3(2, 0, 0), Vec3(1, 0.5, 0),
                                         Vec3(3, 0.5, 0), &s, &u),
              0.25, 1e-12);
  // Past each other's ends: the end points are closest.
  EXPECT_NEAR(edge_edge_distance_squared(Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(2, 1, 0), Vec3(3, 1, 0),
                                         &s, &u),
              2.0, 1e-12);
  EXPECT_EQ(s, 1.0);
  EXPECT_EQ(u, 0.0);
  // A point against a segment.
  EXPECT_NEAR(edge_edge_distance_squared(Vec3(0.5, 1, 0), Vec3(0.5, 1, 0), Vec3(0, 0, 0),
                                         Vec3(1, 0, 0), &s, &u),
              1.0, 1e-12);
  EXPECT_NEAR(u, 0.5, 1e-12);
}

TEST(TrianglesCross, PiercingTrianglesCrossAndSeparateOnesDoNot) {
  const Vec3 a0(0, 0, 0), a1(1, 0, 0), a2(0, 1, 0);
  EXPECT_TRUE(
      triangles_cross(a0, a1, a2, Vec3(0.2, 0.2, -1), Vec3(0.3, 0.2, 1), Vec3(0.2, 0.9, 1)));
  EXPECT_FALSE(
      triangles_cross(a0, a1, a2, Vec3(0.2, 0.2, 0.01), Vec3(0.3, 0.2, 1), Vec3(0.2, 0.9, 1)));
  EXPECT_FALSE(triangles_cross(a0, a1, a2, Vec3(2, 2, -1), Vec3(3, 2, 1), Vec3(2, 3, 1)));
}

/// Two square patches of two triangles each as one layer's surface of radius `radius`:
/// nodes 0–3 span [0, 1]² at z = z_low, nodes 4–7 span [0.2, 0.7] × [0.3, 0.8] at z_high, all
/// above the lower patch.
struct TwoPatches {
  ContactSurface surface;
  Points3 x, v;
  std::vector<double> mass;
  std::vector<char> pinned;

  TwoPatches(double z_low, double z_high, double radius) {
    const double xy[4][2] = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
    x.resize(8, 3);
    for (int n = 0; n < 8; ++n)
      x.row(n) =
          n < 4 ? Eigen::RowVector3d(xy[n][0], xy[n][1], z_low)
                : Eigen::RowVector3d(0.2 + 0.5 * xy[n % 4][0], 0.3 + 0.5 * xy[n % 4][1], z_high);
    v = Points3::Zero(8, 3);
    mass.assign(8, 0.25);
    pinned.assign(8, 0);
    ContactSurface& s = surface;
    s.faces = {{0, 1, 2}, {0, 2, 3}, {4, 5, 6}, {4, 6, 7}};
    s.node_layer.assign(8, 0);
    s.node_point.resize(8);
    std::iota(s.node_point.begin(), s.node_point.end(), 0);
    s.node_uv = x.leftCols(2);
    s.node_uv.bottomRows(4).array() += 5.0;  // apart in material space: two flaps
    s.node_radius.assign(8, radius);
    s.face_reach.assign(4, 1.5);
    s.face_centre.resize(4, 2);
    for (int f = 0; f < 4; ++f)
      s.face_centre.row(f) = (s.node_uv.row(s.faces[static_cast<std::size_t>(f)][0]) +
                              s.node_uv.row(s.faces[static_cast<std::size_t>(f)][1]) +
                              s.node_uv.row(s.faces[static_cast<std::size_t>(f)][2])) /
                             3.0;
    s.layer_gap = radius;
    s.on_cut.assign(8, 0);
    s.held.assign(8, 0);
    for (const auto& f : s.faces)
      for (int k = 0; k < 3; ++k)
        s.edges.push_back(
            {std::min(f[static_cast<std::size_t>(k)], f[static_cast<std::size_t>((k + 1) % 3)]),
             std::max(f[static_cast<std::size_t>(k)], f[static_cast<std::size_t>((k + 1) % 3)])});
    std::sort(s.edges.begin(), s.edges.end());
    s.edges.erase(std::unique(s.edges.begin(), s.edges.end()), s.edges.end());
    for (const auto& f : s.faces) {
      std::array<int, 3> fe{};
      for (int k = 0; k < 3; ++k) {
        const int a = f[static_cast<std::size_t>(k)], b = f[static_cast<std::size_t>((k + 1) % 3)];
        const std::array<int, 2> e{std::min(a, b), std::max(a, b)};
        fe[static_cast<std::size_t>(k)] =
            static_cast<int>(std::find(s.edges.begin(), s.edges.end(), e) - s.edges.begin());
      }
      s.face_edges.push_back(fe);
    }
  }
  Vec3 momentum() const {
    Vec3 p = Vec3::Zero();
    for (int n = 0; n < 8; ++n) p += mass[static_cast<std::size_t>(n)] * v.row(n).transpose();
    return p;
  }
  double kinetic() const {
    double k = 0.0;
    for (int n = 0; n < 8; ++n)
      k += 0.5 * mass[static_cast<std::size_t>(n)] * v.row(n).squaredNorm();
    return k;
  }
  bool crossing() const {
    for (int f = 0; f < 2; ++f)
      for (int g = 2; g < 4; ++g) {
        auto c = [&](int face, int k) -> Vec3 {
          return x.row(surface.faces[static_cast<std::size_t>(face)][static_cast<std::size_t>(k)])
              .transpose();
        };
        if (triangles_cross(c(f, 0), c(f, 1), c(f, 2), c(g, 0), c(g, 1), c(g, 2))) return true;
      }
    return false;
  }
};

/// The upper patch thrown down through the lower one in one step of dt, resolved.
SelfContactReport throw_down(TwoPatches& p, double speed, double dt, int ccd_passes,
                             Vec3* momentum_before) {
  const Points3 x0 = p.x;
  for (int n = 4; n < 8; ++n) {
    p.v.row(n) = Eigen::RowVector3d(0, 0, -speed);
    p.x.row(n) += dt * p.v.row(n);
  }
  *momentum_before = p.momentum();
  SelfContactTrees trees;
  SelfContactOptions options;
  options.ccd_passes = ccd_passes;
  return resolve_self_contact(p.surface, trees, x0, p.x, p.v, p.mass, p.pinned, {}, dt, options);
}

TEST(SelfContact, AFlapThrownThroughTheSheetInOneStepIsStoppedOnItsSide) {
  // 1 cm above, 10 m/s for 1/300 s: 3.3 cm down, through the patch below in one step.
  const double r = 1e-4, dt = 1.0 / 300.0;
  TwoPatches p(0.0, 0.01, r);
  Vec3 before;
  const SelfContactReport rep = throw_down(p, 10.0, dt, 8, &before);
  EXPECT_GT(rep.ccd_hits, 0);
  EXPECT_EQ(rep.unresolved, 0);
  EXPECT_FALSE(p.crossing());
  // Every upper node ends above the lower patch, at least half a gap (r + r) of it.
  for (int n = 4; n < 8; ++n) EXPECT_GT(p.x(n, 2) - p.x(0, 2), 0.5 * 2 * r - 1e-12) << n;
  // Momentum is kept and the impulses are inelastic: a perfectly plastic collision of the two
  // equal halves would keep half the kinetic energy; these eight free particles keep 0.57 of
  // it (measured; the lower corners that take several impulses move off faster than the
  // flap), and no upper node still approaches the lower patch beneath it.
  EXPECT_LT(p.kinetic(), 0.6 * 4 * 0.5 * 0.25 * 10.0 * 10.0);
  for (int n = 4; n < 8; ++n) {
    const double u = p.x(n, 0), w = p.x(n, 1);
    // Lower patch's velocity at (u, w), over its face (0,1,2) if below the diagonal.
    const double below = u >= w ? (1 - u) * p.v(0, 2) + (u - w) * p.v(1, 2) + w * p.v(2, 2)
                                : (1 - w) * p.v(0, 2) + u * p.v(2, 2) + (w - u) * p.v(3, 2);
    EXPECT_GE(p.v(n, 2) - below, -1e-9) << n;
  }
}

TEST(SelfContact, TheFailsafeAloneMovesTheMeetingNodesRigidly) {
  const double r = 1e-4, dt = 1.0 / 300.0;
  TwoPatches p(0.0, 0.01, r);
  const Points3 x0 = p.x;
  Vec3 before;
  const SelfContactReport rep = throw_down(p, 10.0, dt, 0, &before);
  EXPECT_EQ(rep.ccd_hits, 0);
  EXPECT_GT(rep.zones, 0);
  EXPECT_EQ(rep.unresolved, 0);
  EXPECT_FALSE(p.crossing());
  // One zone of all eight nodes, moving as one rigid body with the momentum they had.
  EXPECT_NEAR((p.momentum() - before).norm(), 0.0, 1e-12);
  for (int i = 0; i < 8; ++i)
    for (int j = i + 1; j < 8; ++j)
      EXPECT_NEAR((p.x.row(i) - p.x.row(j)).norm(), (x0.row(i) - x0.row(j)).norm(), 1e-12)
          << i << ", " << j;
}

TEST(SelfContact, AFlapPressedCloserThanItsGapRestsAtTheGap) {
  // The upper patch 0.3 gap above the lower, pinned one, still approaching.
  const double r = 1e-4, gap = 2 * r;
  TwoPatches p(0.0, 0.3 * gap, r);
  for (int n = 0; n < 4; ++n) p.pinned[static_cast<std::size_t>(n)] = 1;
  const Points3 x0 = p.x;
  for (int n = 4; n < 8; ++n) p.v.row(n) = Eigen::RowVector3d(0, 0, -0.01);
  SelfContactTrees trees;
  const SelfContactReport rep =
      resolve_self_contact(p.surface, trees, x0, p.x, p.v, p.mass, p.pinned, {}, 1e-3, {});
  EXPECT_GT(rep.contacts, 0);
  EXPECT_EQ(rep.ccd_hits, 0);
  for (int n = 4; n < 8; ++n) {
    EXPECT_NEAR(p.x(n, 2), gap, 1e-12) << n;
    EXPECT_NEAR(p.v(n, 2), 0.0, 1e-12) << n;
  }
  for (int n = 0; n < 4; ++n) EXPECT_EQ(p.x(n, 2), 0.0) << n;
}

TEST(SelfContact, FrictionTakesMuTimesTheNormalImpulseFromASlidingFlap) {
  const double r = 1e-4, gap = 2 * r, mu = 0.3;
  for (const double slide : {0.5, 0.01}) {
    TwoPatches p(0.0, 0.9 * gap, r);
    for (int n = 0; n < 4; ++n) p.pinned[static_cast<std::size_t>(n)] = 1;
    const Points3 x0 = p.x;
    // Approaching at 0.1 m/s and sliding along x.
    for (int n = 4; n < 8; ++n) p.v.row(n) = Eigen::RowVector3d(slide, 0, -0.1);
    SelfContactTrees trees;
    SelfContactOptions options;
    options.friction = mu;
    resolve_self_contact(p.surface, trees, x0, p.x, p.v, p.mass, p.pinned, {}, 1e-3, options);
    // Sliding faster than μ·0.1 loses exactly μ·0.1; slower, it stops.
    const double want = slide > mu * 0.1 ? slide - mu * 0.1 : 0.0;
    for (int n = 4; n < 8; ++n) {
      EXPECT_NEAR(p.v(n, 0), want, 1e-12) << slide << ", node " << n;
      EXPECT_NEAR(p.v(n, 2), 0.0, 1e-12) << slide << ", node " << n;
    }
  }
}

TEST(SelfContact, NodesABodyPlacedStayWhereItPutThemAndTheFlapMakesRoom) {
  // The flap thrown through the lower patch as before, but the lower patch's nodes were
  // carried there by a body: the flap alone is stopped, above them; they do not move.
  const double r = 1e-4, dt = 1.0 / 300.0;
  for (const bool placed : {false, true}) {
    TwoPatches p(0.0, 0.01, r);
    const Points3 x0 = p.x;
    for (int n = 4; n < 8; ++n) {
      p.v.row(n) = Eigen::RowVector3d(0, 0, -10.0);
      p.x.row(n) += dt * p.v.row(n);
    }
    std::vector<char> on_bodies(8, 0);
    for (int n = 0; n < 4; ++n) on_bodies[static_cast<std::size_t>(n)] = placed ? 1 : 0;
    SelfContactTrees trees;
    const SelfContactReport rep =
        resolve_self_contact(p.surface, trees, x0, p.x, p.v, p.mass, p.pinned, on_bodies, dt, {});
    EXPECT_GT(rep.ccd_hits, 0) << placed;
    EXPECT_FALSE(p.crossing()) << placed;
    double lower_moved = 0.0;
    for (int n = 0; n < 4; ++n) lower_moved = std::max(lower_moved, std::abs(p.x(n, 2)));
    if (placed) {
      EXPECT_EQ(lower_moved, 0.0);
      // Stopped half a gap above the patch, or farther, and no longer approaching it.
      for (int n = 4; n < 8; ++n) {
        EXPECT_GE(p.x(n, 2), 0.5 * 2 * r - 1e-12) << n;
        EXPECT_GE(p.v(n, 2), -1e-9) << n;
      }
    } else {
      EXPECT_GT(lower_moved, 1e-3);  // free, the lower patch takes its share (equal masses)
    }
  }
}

TEST(SelfContactSurface, PairsWithinOneEdgeOfACutAreTheMembranesNotContacts) {
  // A strip of two triangles cut along x = 1 into two squares of 1 × 1 (material), each its
  // own two faces; nodes 1 and 4, 2 and 7 are the two lips' copies of one material point.
  SheetModel model;
  model.node_layer.assign(8, 0);
  model.node_vertex = {0, 1, 2, 3, 4, 5, 6, 7};
  MaterialMesh mesh;
  mesh.X.resize(8, 2);
  mesh.X << 0, 0, 1, 0, 1, 1, 0, 1,  // left square
      1, 0, 2, 0, 2, 1, 1, 1;        // right square, its left side on the cut
  const std::vector<std::array<int, 3>> faces = {{0, 1, 2}, {0, 2, 3}, {4, 5, 6}, {4, 6, 7}};
  const ContactSurface s = contact_surface(model, mesh, faces, {1e-3}, 1e-3);
  EXPECT_EQ(s.on_cut, std::vector<char>({0, 1, 1, 0, 1, 0, 0, 1}));
  // Node 3 (0, 1) is 1 from face {4, 6, 7} in material space, within its longest edge
  // (√2): with cut nodes on the face, a neighbour. Node 0 against it too (1 from (1, 0)).
  EXPECT_FALSE(vertex_face_pair(s, 3, 3));
  EXPECT_FALSE(vertex_face_pair(s, 0, 3));
  // Without the cut (no copies), the same distances are contacts: only two gaps exclude.
  mesh.X.row(4) << 1.0 + 1e-9, 0;
  mesh.X.row(7) << 1.0 + 1e-9, 1;
  const ContactSurface whole = contact_surface(model, mesh, faces, {1e-3}, 1e-3);
  EXPECT_EQ(whole.on_cut, std::vector<char>(8, 0));
  EXPECT_TRUE(vertex_face_pair(whole, 3, 3));
  EXPECT_TRUE(vertex_face_pair(whole, 0, 3));
}

}  // namespace
}  // namespace lamina
