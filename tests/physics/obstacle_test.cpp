#include "lamina/physics/obstacle.hpp"

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <Eigen/Geometry>
#include <array>
#include <cmath>
#include <fstream>
#include <map>
#include <sstream>
#include <string>

#include "lamina/core/error.hpp"
#include "lamina/core/rng.hpp"
#include "lamina/geometry/obj_reader.hpp"
#include "support/test_support.hpp"

namespace lamina {
namespace {

constexpr double kMargin = 1e-3;

Mat3 rotation(const Vec3& axis, double degrees) {
  return Eigen::AngleAxisd(degrees * M_PI / 180.0, axis.normalized()).toRotationMatrix();
}

RigidPose pose(const Mat3& R, const Vec3& t) {
  RigidPose p;
  p.rotation = R;
  p.translation = t;
  return p;
}

Obstacle sphere(const Vec3& center, double radius) {
  Obstacle o;
  o.type = Obstacle::Type::Sphere;
  o.center = center;
  o.radius = radius;
  return o;
}

Obstacle plane(const Vec3& point, const Vec3& normal) {
  Obstacle o;
  o.type = Obstacle::Type::Plane;
  o.point = point;
  o.normal = normal;
  return o;
}

Obstacle box(const Vec3& center, const Vec3& size) {
  Obstacle o;
  o.type = Obstacle::Type::Box;
  o.center = center;
  o.size = size;
  return o;
}

Obstacle mesh_obstacle(const std::string& path = "mesh.obj") {
  Obstacle o;
  o.type = Obstacle::Type::Mesh;
  o.path = path;
  return o;
}

/// An OBJ box [lo, hi] of six quads, wound outward (or inward when `reversed`).
std::string box_obj(const Vec3& lo, const Vec3& hi, bool reversed) {
  std::ostringstream s;
  s.precision(17);
  s << "# box\n";
  for (int k = 0; k < 8; ++k) {
    // Corners 1..8: bottom (0,0) (1,0) (1,1) (0,1), then the same on top.
    const int i = (k % 4 == 1 || k % 4 == 2), j = (k % 4 >= 2), l = k / 4;
    s << "v " << (i ? hi.x() : lo.x()) << ' ' << (j ? hi.y() : lo.y()) << ' '
      << (l ? hi.z() : lo.z()) << '\n';
  }
  const char* faces[6] = {"1 4 3 2", "5 6 7 8", "1 2 6 5", "4 8 7 3", "1 5 8 4", "2 3 7 6"};
  for (const char* f : faces) {
    std::string face = f;
    if (reversed) face = std::string() + face[6] + ' ' + face[4] + ' ' + face[2] + ' ' + face[0];
    s << "f " << face << '\n';
  }
  return s.str();
}

TriangleSoup read_box_obj(const std::string& name, const Vec3& lo, const Vec3& hi,
                          bool reversed = false) {
  const std::filesystem::path path = test::fresh_dir("obstacle_" + name) / "box.obj";
  std::ofstream(path) << box_obj(lo, hi, reversed);
  return read_obj(path);
}

/// An icosahedron subdivided `levels` times, vertices on the sphere (center, radius).
TriangleSoup icosphere(const Vec3& center, double radius, int levels) {
  const double g = (1.0 + std::sqrt(5.0)) / 2.0;
  std::vector<Vec3> v = {{-1, g, 0},  {1, g, 0},  {-1, -g, 0}, {1, -g, 0}, {0, -1, g},  {0, 1, g},
                         {0, -1, -g}, {0, 1, -g}, {g, 0, -1},  {g, 0, 1},  {-g, 0, -1}, {-g, 0, 1}};
  for (Vec3& p : v) p.normalize();
  std::vector<Eigen::Vector3i> f = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11},
                                    {1, 5, 9},  {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
                                    {3, 9, 4},  {3, 4, 2},  {3, 2, 6},   {3, 6, 8},  {3, 8, 9},
                                    {4, 9, 5},  {2, 4, 11}, {6, 2, 10},  {8, 6, 7},  {9, 8, 1}};
  for (int level = 0; level < levels; ++level) {
    std::map<std::pair<int, int>, int> midpoint;
    auto mid = [&](int a, int b) {
      const std::pair<int, int> key(std::min(a, b), std::max(a, b));
      const auto it = midpoint.find(key);
      if (it != midpoint.end()) return it->second;
      v.push_back((v[a] + v[b]).normalized());
      return midpoint[key] = static_cast<int>(v.size()) - 1;
    };
    std::vector<Eigen::Vector3i> next;
    for (const Eigen::Vector3i& t : f) {
      const int ab = mid(t[0], t[1]), bc = mid(t[1], t[2]), ca = mid(t[2], t[0]);
      next.push_back({t[0], ab, ca});
      next.push_back({t[1], bc, ab});
      next.push_back({t[2], ca, bc});
      next.push_back({ab, bc, ca});
    }
    f = next;
  }
  TriangleSoup soup;
  soup.V.resize(static_cast<Eigen::Index>(v.size()), 3);
  for (std::size_t i = 0; i < v.size(); ++i) soup.V.row(i) = (center + radius * v[i]).transpose();
  soup.F.resize(static_cast<Eigen::Index>(f.size()), 3);
  for (std::size_t i = 0; i < f.size(); ++i) soup.F.row(i) = f[i].transpose();
  return soup;
}

/// Two triangles covering the square [-h, h]² in the plane z = 0: an open mesh.
TriangleSoup square_sheet(double h) {
  TriangleSoup soup;
  soup.V.resize(4, 3);
  soup.V << -h, -h, 0, h, -h, 0, h, h, 0, -h, h, 0;
  soup.F.resize(2, 3);
  soup.F << 0, 1, 2, 0, 2, 3;
  return soup;
}

Vec3 random_point(Rng& rng, const Vec3& lo, const Vec3& hi) {
  Vec3 p;
  for (int i = 0; i < 3; ++i) p[i] = rng.uniform(lo[i], hi[i]);
  return p;
}

/// Nodes for a contact step: positions, velocities, masses, nothing pinned.
struct Nodes {
  Points3 x_start, x, v;
  std::vector<double> mass;
  std::vector<char> pinned;
  explicit Nodes(int n) : x_start(n, 3), x(n, 3), v(n, 3), mass(n, 1.0), pinned(n, 0) {}
  int size() const { return static_cast<int>(x.rows()); }
};

/// A (2m+1)² grid over [-w, w]² at height z, all moving with velocity vel for dt.
Nodes falling_grid(int m, double w, double z, const Vec3& vel, double dt) {
  const int side = 2 * m + 1;
  Nodes nodes(side * side);
  for (int j = 0; j < side; ++j)
    for (int i = 0; i < side; ++i) {
      const int k = j * side + i;
      const Vec3 p(w * (i - m) / m, w * (j - m) / m, z);
      nodes.x_start.row(k) = p.transpose();
      nodes.v.row(k) = vel.transpose();
      nodes.x.row(k) = (p + dt * vel).transpose();
    }
  return nodes;
}

ContactResult step(const ObstacleShape& shape, const RigidPose& start, const RigidPose& end,
                   const Vec3& obstacle_velocity, double friction, double dt, Nodes& nodes) {
  return resolve_contacts(shape, start, end, obstacle_velocity, friction, kMargin, dt,
                          nodes.x_start, nodes.x, nodes.v, nodes.mass, nodes.pinned);
}

TEST(RigidPose, InverseUndoesApply) {
  const RigidPose p = pose(rotation(Vec3(1, 2, 3), 37.0), Vec3(0.5, -1.0, 2.0));
  const RigidPose q = pose(rotation(Vec3(-1, 0, 1), 80.0), Vec3(0.0, 3.0, 1.0));
  const Vec3 x(0.3, -0.7, 1.1);
  EXPECT_LT((p.apply_inverse(p.apply(x)) - x).norm(), 1e-15);
  EXPECT_LT((p.inverse().apply(x) - p.apply_inverse(x)).norm(), 1e-15);
  EXPECT_LT(((p * q).apply(x) - p.apply(q.apply(x))).norm(), 1e-15);
  EXPECT_LT((p.rotate_inverse(p.rotate(x)) - x).norm(), 1e-15);
}

TEST(ObstacleShape, SphereDistancesFollowThePose) {
  const ObstacleShape s(sphere(Vec3(1, 2, 3), 0.5));
  const RigidPose at = pose(Mat3::Identity(), Vec3(0, 0, 1));  // world centre (1, 2, 4)
  Vec3 n;
  EXPECT_NEAR(s.signed_distance(at, Vec3(1, 2, 4), nullptr), -0.5, 1e-15);
  EXPECT_NEAR(s.signed_distance(at, Vec3(1, 2, 5), &n), 0.5, 1e-15);
  EXPECT_LT((n - Vec3::UnitZ()).norm(), 1e-15);
  EXPECT_NEAR(s.signed_distance(at, Vec3(1, 0, 4), &n), 1.5, 1e-15);
  EXPECT_LT((n + Vec3::UnitY()).norm(), 1e-15);
  EXPECT_NEAR(s.signed_distance(at, Vec3(1.2, 2, 4), nullptr), -0.3, 1e-15);
  EXPECT_NEAR(s.signed_distance(RigidPose(), Vec3(1, 2, 3.5), nullptr), 0.0, 1e-15);
  EXPECT_EQ(s.centroid(), Vec3(1, 2, 3));
}

TEST(ObstacleShape, PlaneDistancesAndRotatedPlane) {
  const ObstacleShape p(plane(Vec3(0, 0, 1), Vec3(0, 0, 2)));
  Vec3 n;
  EXPECT_NEAR(p.signed_distance(RigidPose(), Vec3(3, 4, 1.5), &n), 0.5, 1e-15);
  EXPECT_EQ(n, Vec3::UnitZ());
  EXPECT_NEAR(p.signed_distance(RigidPose(), Vec3(0, 0, 0), nullptr), -1.0, 1e-15);
  // A quarter turn about x takes the normal to -y and the point to (0, -1, 0).
  const RigidPose turned = pose(rotation(Vec3::UnitX(), 90.0), Vec3::Zero());
  EXPECT_NEAR(p.signed_distance(turned, Vec3(5, -3, 7), &n), 2.0, 1e-15);
  EXPECT_LT((n + Vec3::UnitY()).norm(), 1e-15);
}

TEST(ObstacleShape, RotatedBoxDistancesInsideAndOut) {
  const Vec3 c(0.5, 0.0, 0.2);
  const ObstacleShape b(box(c, Vec3(2.0, 1.0, 0.4)));  // half extents (1, 0.5, 0.2)
  const RigidPose at =
      pose(rotation(Vec3::UnitZ(), 30.0) * rotation(Vec3::UnitX(), 10.0), Vec3(1.0, 2.0, 3.0));
  struct Case {
    Vec3 offset;  ///< from the centre, in the box's local frame
    double distance;
    Vec3 normal;  ///< local
  };
  const Case cases[] = {
      {Vec3(0, 0, 0), -0.2, Vec3(0, 0, 1)},           // nearest faces ±z; +z wins
      {Vec3(0.9, 0, 0), -0.1, Vec3(1, 0, 0)},         // near the +x face
      {Vec3(0, -0.45, 0.01), -0.05, Vec3(0, -1, 0)},  // near the -y face
      {Vec3(1.3, 0, 0), 0.3, Vec3(1, 0, 0)},          // outside a face
      {Vec3(1.3, 0.9, 0), 0.5, Vec3(0.6, 0.8, 0)},    // outside an edge
      {Vec3(-1.3, -0.9, -0.6), std::sqrt(0.41), Vec3(-0.3, -0.4, -0.4) / std::sqrt(0.41)},
  };
  for (const Case& k : cases) {
    Vec3 n;
    const Vec3 world = at.apply(c + k.offset);
    EXPECT_NEAR(b.signed_distance(at, world, &n), k.distance, 1e-14) << k.offset.transpose();
    EXPECT_LT((n - at.rotate(k.normal)).norm(), 1e-14) << k.offset.transpose();
  }
}

TEST(ObstacleShape, UnitCubeObjMatchesTheAnalyticBox) {
  const ObstacleShape analytic(box(Vec3(0.5, 0.5, 0.5), Vec3(1, 1, 1)));
  for (bool reversed : {false, true}) {
    const TriangleSoup soup =
        read_box_obj(reversed ? "cube_in" : "cube_out", Vec3::Zero(), Vec3::Ones(), reversed);
    ASSERT_EQ(soup.F.rows(), 12);
    const ObstacleShape cube(mesh_obstacle(), &soup);
    EXPECT_TRUE(cube.is_solid());
    EXPECT_LT((cube.centroid() - Vec3(0.5, 0.5, 0.5)).norm(), 1e-15);
    EXPECT_NEAR(cube.local_signed_distance(Vec3(0.5, 0.5, 0.5), nullptr), -0.5, 1e-15);
    EXPECT_NEAR(cube.local_signed_distance(Vec3(0.5, 0.5, 1.25), nullptr), 0.25, 1e-15);
    EXPECT_NEAR(cube.local_signed_distance(Vec3(1.3, 1.4, 0.5), nullptr), 0.5, 1e-15);
    EXPECT_NEAR(cube.local_signed_distance(Vec3(-1, -1, -1), nullptr), std::sqrt(3.0), 1e-15);
    Rng rng(reversed ? 2 : 1);
    const RigidPose at = pose(rotation(Vec3(1, 1, 0), 25.0), Vec3(-0.3, 0.2, 0.9));
    for (int q = 0; q < 3000; ++q) {
      const Vec3 p = random_point(rng, Vec3::Constant(-1.0), Vec3::Constant(2.0));
      Vec3 nm, na;
      const double dm = cube.signed_distance(at, at.apply(p), &nm);
      const double da = analytic.local_signed_distance(p, &na);
      ASSERT_NEAR(dm, da, 1e-12) << p.transpose();
      EXPECT_GT(nm.dot(at.rotate(na)), 1.0 - 1e-9) << p.transpose();
    }
  }
}

TEST(ObstacleShape, IcosphereIsWithinItsChordalErrorOfTheSphere) {
  const Vec3 c(0.1, -0.2, 0.3);
  const double r = 0.7;
  const TriangleSoup soup = icosphere(c, r, 3);
  const ObstacleShape mesh(mesh_obstacle(), &soup);
  ASSERT_TRUE(mesh.is_solid());
  // The polyhedron lies between the sphere and the nearest face plane: that gap bounds the
  // difference between the two signed distances everywhere.
  double inner = r;
  for (int f = 0; f < soup.F.rows(); ++f)
    inner = std::min(inner, (closest_point_triangle(c, soup.V.row(soup.F(f, 0)).transpose(),
                                                    soup.V.row(soup.F(f, 1)).transpose(),
                                                    soup.V.row(soup.F(f, 2)).transpose(), nullptr) -
                             c)
                                .norm());
  const double chordal = r - inner;
  ASSERT_GT(chordal, 0.0);
  ASSERT_LT(chordal, 0.005 * r);
  EXPECT_LT((mesh.centroid() - c).norm(), chordal);
  Rng rng(3);
  int inside = 0;
  for (int q = 0; q < 3000; ++q) {
    const Vec3 p = random_point(rng, c - Vec3::Constant(2 * r), c + Vec3::Constant(2 * r));
    Vec3 n;
    const double d = mesh.local_signed_distance(p, &n);
    const double exact = (p - c).norm() - r;
    ASSERT_LE(std::abs(d - exact), chordal + 1e-12) << p.transpose();
    if (std::abs(exact) > 2 * chordal) {
      EXPECT_EQ(d < 0, exact < 0);
    }
    if (std::abs(exact) > 0.1) {
      EXPECT_GT(n.dot((p - c).normalized()), 0.99);
    }
    inside += d < 0;
  }
  EXPECT_GT(inside, 100);
}

TEST(ObstacleShape, OpenMeshIsATwoSidedShell) {
  const TriangleSoup soup = square_sheet(1.0);
  const ObstacleShape sheet(mesh_obstacle(), &soup, 0.01);
  EXPECT_FALSE(sheet.is_solid());
  EXPECT_EQ(sheet.shell_half_thickness(), 0.01);
  Vec3 n;
  EXPECT_NEAR(sheet.local_signed_distance(Vec3(0.2, 0.3, 0.5), &n), 0.49, 1e-15);
  EXPECT_LT((n - Vec3::UnitZ()).norm(), 1e-15);
  EXPECT_NEAR(sheet.local_signed_distance(Vec3(0.2, 0.3, -0.5), &n), 0.49, 1e-15);
  EXPECT_LT((n + Vec3::UnitZ()).norm(), 1e-15);
  EXPECT_NEAR(sheet.local_signed_distance(Vec3(0.2, 0.3, 0.004), nullptr), -0.006, 1e-15);
  EXPECT_NEAR(sheet.local_signed_distance(Vec3(2.0, 0.0, 0.0), nullptr), 0.99, 1e-15);
}

TEST(ObstacleShape, InvalidShapesAreSceneErrors) {
  EXPECT_THROW(ObstacleShape(sphere(Vec3::Zero(), 0.0)), Error);
  EXPECT_THROW(ObstacleShape(plane(Vec3::Zero(), Vec3::Zero())), Error);
  EXPECT_THROW(ObstacleShape(box(Vec3::Zero(), Vec3(1, 0, 1))), Error);
  try {
    ObstacleShape shape(mesh_obstacle("/scenes/bowl.obj"));
    FAIL() << "a mesh obstacle without triangles was accepted";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::InvalidScene);
    EXPECT_EQ(e.where(), "/scenes/bowl.obj");
  }
  TriangleSoup flat;
  flat.V.resize(3, 3);
  flat.V << 0, 0, 0, 1, 0, 0, 2, 0, 0;
  flat.F.resize(1, 3);
  flat.F << 0, 1, 2;
  EXPECT_THROW(ObstacleShape(mesh_obstacle(), &flat), Error);
  flat.F << 0, 1, 3;
  EXPECT_THROW(ObstacleShape(mesh_obstacle(), &flat), Error);
}

/// A fast grid, every node of which must end outside and on the side it came from.
struct FallCase {
  std::string name;
  ObstacleShape shape;
  RigidPose start, end;
  Vec3 velocity;       ///< obstacle velocity
  Vec3 node_velocity;  ///< of every node
  double z;            ///< the grid's starting height
  Vec3 side;           ///< world direction the nodes came from (zero: not checked)
};

TEST(ResolveContacts, FastGridsEndOutsideEveryShape) {
  const double dt = 0.01;
  const Vec3 fall(0.3, -0.2, -120.0);  // 1.2 m in one step
  const TriangleSoup thin_mesh_box = read_box_obj("thin", Vec3(-1, -1, -0.002), Vec3(1, 1, 0.002));
  const TriangleSoup ball = icosphere(Vec3::Zero(), 0.5, 3);
  const TriangleSoup square = square_sheet(1.0);
  const RigidPose still;
  const RigidPose tilted = pose(rotation(Vec3::UnitX(), 20.0), Vec3(0, 0, -0.1));
  // A thin body that rises 1 m in the step through nodes at rest at z = 0.
  const RigidPose below = pose(Mat3::Identity(), Vec3(0, 0, -0.5));
  const RigidPose above = pose(Mat3::Identity(), Vec3(0, 0, 0.5));
  const Vec3 rise(0, 0, 1.0 / dt);
  const Vec3 up = Vec3::UnitZ(), none = Vec3::Zero(), rest = Vec3::Zero();

  std::vector<FallCase> cases = {
      {"sphere", ObstacleShape(sphere(Vec3::Zero(), 0.5)), still, still, none, fall, 0.6, none},
      {"plane", ObstacleShape(plane(Vec3::Zero(), up)), still, still, none, fall, 0.2, up},
      {"thin box", ObstacleShape(box(Vec3::Zero(), Vec3(2, 2, 0.004))), still, still, none, fall,
       0.2, up},
      {"tilted thin box", ObstacleShape(box(Vec3::Zero(), Vec3(2, 2, 0.004))), tilted, tilted, none,
       fall, 0.3, tilted.rotate(up)},
      {"thin mesh box", ObstacleShape(mesh_obstacle(), &thin_mesh_box), still, still, none, fall,
       0.2, up},
      {"icosphere", ObstacleShape(mesh_obstacle(), &ball), still, still, none, fall, 0.6, none},
      {"open square", ObstacleShape(mesh_obstacle(), &square), still, still, none, fall, 0.2, up},
      {"rising open square", ObstacleShape(mesh_obstacle(), &square), below, above, rise, rest, 0.0,
       up},
      {"rising thin box", ObstacleShape(box(Vec3::Zero(), Vec3(2, 2, 0.004))), below, above, rise,
       rest, 0.0, up},
  };
  for (FallCase& c : cases) {
    Nodes nodes = falling_grid(10, 0.3, c.z, c.node_velocity, dt);
    const ContactResult r = step(c.shape, c.start, c.end, c.velocity, 0.5, dt, nodes);
    EXPECT_EQ(r.contacts, nodes.size()) << c.name;
    for (int i = 0; i < nodes.size(); ++i) {
      const Vec3 xi = nodes.x.row(i).transpose();
      Vec3 n;
      const double d = c.shape.signed_distance(c.end, xi, &n);
      ASSERT_GE(d, kMargin - 1e-12) << c.name << " node " << i;
      // The node no longer approaches the body.
      EXPECT_GE((nodes.v.row(i).transpose() - c.velocity).dot(n), -1e-9) << c.name;
      if (c.side != Vec3::Zero()) {
        const Vec3 surface = c.end.apply(Vec3::Zero());
        EXPECT_GT((xi - surface).dot(c.side), 0.0) << c.name << " node " << i;
      }
    }
  }
}

TEST(ResolveContacts, FrictionRemovesMuTimesNormalSpeedChange) {
  const ObstacleShape floor(plane(Vec3::Zero(), Vec3::UnitZ()));
  const double dt = 0.01, mu = 0.3;
  struct Case {
    Vec3 v, obstacle_velocity;
  };
  const Case cases[] = {{Vec3(2, 1, -1), Vec3::Zero()},
                        {Vec3(2, 1, -1), Vec3(1, 0, 0.2)},
                        {Vec3(0.1, 0.05, -3), Vec3::Zero()}};  // friction stops it dead
  for (const Case& c : cases) {
    Nodes node(1);
    node.mass[0] = 0.25;
    node.x_start.row(0) = Eigen::RowVector3d(0, 0, 0.002);
    node.v.row(0) = c.v.transpose();
    node.x.row(0) = node.x_start.row(0) + dt * c.v.transpose();
    const ContactResult r =
        step(floor, RigidPose(), RigidPose(), c.obstacle_velocity, mu, dt, node);
    ASSERT_EQ(r.contacts, 1);
    EXPECT_NEAR(node.x(0, 2), kMargin, 1e-15);
    EXPECT_NEAR(node.x(0, 0), dt * c.v.x(), 1e-15);
    const Vec3 rel_before = c.v - c.obstacle_velocity;
    const Vec3 rel_after = node.v.row(0).transpose() - c.obstacle_velocity;
    const double dvn = -rel_before.z();
    const double tangential_before = rel_before.head<2>().norm();
    EXPECT_NEAR(rel_after.z(), 0.0, 1e-15);
    EXPECT_NEAR(rel_after.head<2>().norm(), std::max(0.0, tangential_before - mu * dvn), 1e-14);
    // Friction acts against the sliding direction, never reversing it.
    EXPECT_GE(rel_after.head<2>().dot(rel_before.head<2>()), 0.0);
    const Vec3 dv = node.v.row(0).transpose() - c.v;
    EXPECT_LT((r.impulse - 0.25 * dv).norm(), 1e-15);
    EXPECT_NEAR(r.max_penetration, -(0.002 + dt * c.v.z()), 1e-15);
  }
}

// A box turning about z at ω = 2 rad/s about its centre (its reference point): a node that
// lands on its top face takes the surface's velocity ω × r, not the centre's (zero), when
// friction is strong enough, and slides relative to it by |ω × r| − μ|Δv_n| when it is not.
TEST(ResolveContacts, SpinningBodyDragsTheNodeAtItsSurfaceVelocity) {
  Obstacle spec;
  spec.type = Obstacle::Type::Box;
  spec.center = Vec3::Zero();
  spec.size = Vec3(1, 1, 0.2);
  const ObstacleShape table(spec);
  const double dt = 0.01, omega = 2.0;
  const RigidPose start,
      end = pose(rotation(Vec3::UnitZ(), omega * dt * 180.0 / M_PI), Vec3::Zero());
  for (const double mu : {10.0, 0.3}) {
    Nodes node(1);
    node.x_start.row(0) = Eigen::RowVector3d(0.3, 0.2, 0.1 + 0.5e-3);
    node.v.row(0) = Eigen::RowVector3d(0, 0, -1);
    node.x.row(0) = node.x_start.row(0) + dt * node.v.row(0);
    const ContactResult r = step(table, start, end, Vec3::Zero(), mu, dt, node);
    ASSERT_EQ(r.contacts, 1);
    const Vec3 x = node.x.row(0).transpose();
    EXPECT_NEAR(x.z(), 0.1 + kMargin, 1e-12);
    // The surface under the node moves at ω ẑ × x: 0.72 m/s at r = 0.36 m.
    const Vec3 surface = Vec3(0, 0, omega).cross(x);
    const Vec3 slip = node.v.row(0).transpose() - surface;
    EXPECT_NEAR(slip.z(), 0.0, 1e-12);
    // Friction takes μ·|Δv_n| = μ·1 m/s off the 0.72 m/s of slip, never more than all of it.
    const double expected = std::max(0.0, surface.norm() - mu * 1.0);
    EXPECT_NEAR(slip.norm(), expected, 1e-12) << "mu " << mu;
    if (expected > 0.0) EXPECT_LT(slip.dot(surface), 0.0) << "the node lags the surface";
  }
}

TEST(ResolveContacts, CountsAndDepthsOnAPlane) {
  const ObstacleShape floor(plane(Vec3::Zero(), Vec3::UnitZ()));
  const double ends[] = {-0.3, -0.1, 0.5 * kMargin, 0.5};
  Nodes nodes(4);
  for (int i = 0; i < 4; ++i) {
    nodes.x_start.row(i) = Eigen::RowVector3d(i, 0, 0.6);
    nodes.x.row(i) = Eigen::RowVector3d(i, 0, ends[i]);
    nodes.v.row(i) = Eigen::RowVector3d(0, 0, -10);
  }
  const ContactResult r = step(floor, RigidPose(), RigidPose(), Vec3::Zero(), 0.0, 0.01, nodes);
  EXPECT_EQ(r.contacts, 3);
  EXPECT_NEAR(r.max_penetration, 0.3, 1e-15);
  EXPECT_EQ(nodes.x(3, 2), 0.5);
  EXPECT_EQ(nodes.v(3, 2), -10.0);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(nodes.x(i, 2), kMargin, 1e-15);
  // A node that passed right through a thin box is as deep as the path below the top face.
  const ObstacleShape slab(box(Vec3::Zero(), Vec3(2, 2, 0.004)));
  Nodes through(1);
  through.x_start.row(0) = Eigen::RowVector3d(0, 0, 0.5);
  through.x.row(0) = Eigen::RowVector3d(0, 0, -0.5);
  const ContactResult t = step(slab, RigidPose(), RigidPose(), Vec3::Zero(), 0.0, 0.01, through);
  EXPECT_EQ(t.contacts, 1);
  EXPECT_NEAR(t.max_penetration, 0.502, 1e-15);
  EXPECT_NEAR(through.x(0, 2), 0.002 + kMargin, 1e-15);
}

TEST(ResolveContacts, LeavesSeparatingNodesAndStartsInsideAreExpelled) {
  const ObstacleShape ball(sphere(Vec3::Zero(), 0.5));
  Nodes nodes(3);
  // 0: on the surface, moving away; 1: inside the margin, moving away; 2: inside from the start.
  nodes.x_start.row(0) = Eigen::RowVector3d(0, 0, 0.5 + kMargin);
  nodes.v.row(0) = Eigen::RowVector3d(0, 0, 1);
  nodes.x_start.row(1) = Eigen::RowVector3d(0, 0.5, 0);
  nodes.v.row(1) = Eigen::RowVector3d(0, 0.01, 0);
  nodes.x_start.row(2) = Eigen::RowVector3d(0.1, 0, 0);
  nodes.v.row(2) = Eigen::RowVector3d(0, 0, 0);
  const double dt = 0.01;
  nodes.x = nodes.x_start + dt * nodes.v;
  const Points3 v_before = nodes.v;
  const ContactResult r = step(ball, RigidPose(), RigidPose(), Vec3::Zero(), 0.5, dt, nodes);
  EXPECT_EQ(r.contacts, 2);
  EXPECT_EQ(nodes.x(0, 2), 0.5 + kMargin + dt);
  EXPECT_NEAR(nodes.x(1, 1), 0.5 + kMargin, 1e-15);
  EXPECT_EQ(nodes.v.row(1), v_before.row(1));
  EXPECT_NEAR(nodes.x(2, 0), 0.5 + kMargin, 1e-15);
  EXPECT_NEAR(r.max_penetration, 0.4, 1e-15);
  EXPECT_EQ(r.impulse, Vec3::Zero());
}

TEST(ResolveContacts, ImpulseIsSumOfMassTimesVelocityChangeAndPinnedNodesStay) {
  const ObstacleShape ball(sphere(Vec3(0, 0, 0), 0.4));
  Rng rng(11);
  const int n = 3000;  // several chunks
  const double dt = 0.005;
  Nodes nodes(n);
  for (int i = 0; i < n; ++i) {
    nodes.x_start.row(i) =
        random_point(rng, Vec3(-0.5, -0.5, 0.3), Vec3(0.5, 0.5, 0.6)).transpose();
    nodes.v.row(i) = random_point(rng, Vec3(-5, -5, -150), Vec3(5, 5, -20)).transpose();
    nodes.x.row(i) = nodes.x_start.row(i) + dt * nodes.v.row(i);
    nodes.mass[i] = rng.uniform(0.001, 0.01);
    nodes.pinned[i] = (i % 7 == 0);
  }
  const Points3 x_before = nodes.x, v_before = nodes.v;
  const Vec3 body_velocity(0.2, 0.0, 0.5);
  const ContactResult r = step(ball, RigidPose(), pose(Mat3::Identity(), dt * body_velocity),
                               body_velocity, 0.4, dt, nodes);
  Vec3 sum = Vec3::Zero();
  int moved = 0;
  for (int i = 0; i < n; ++i) {
    sum += nodes.mass[i] * (nodes.v.row(i) - v_before.row(i)).transpose();
    if (nodes.pinned[i]) {
      EXPECT_EQ(nodes.x.row(i), x_before.row(i));
      EXPECT_EQ(nodes.v.row(i), v_before.row(i));
    }
    moved += nodes.x.row(i) != x_before.row(i);
  }
  EXPECT_GT(r.contacts, n / 3);
  EXPECT_EQ(r.contacts, moved);
  EXPECT_GT(sum.z(), 0.0);  // the sheet was pushed up
  EXPECT_LT((r.impulse - sum).norm(), 1e-12 * sum.norm());
}

TEST(ResolveContacts, SameBitsWithOneAndTwoThreads) {
  const TriangleSoup ball = icosphere(Vec3(0, 0, 0), 0.4, 3);
  const ObstacleShape shape(mesh_obstacle(), &ball);
  const RigidPose start = pose(rotation(Vec3(0, 1, 1), 5.0), Vec3(0, 0, 0));
  const RigidPose end = pose(rotation(Vec3(0, 1, 1), 8.0), Vec3(0.01, 0, 0.02));
  Rng rng(5);
  const int n = 5000;
  const double dt = 0.004;
  Nodes input(n);
  for (int i = 0; i < n; ++i) {
    input.x_start.row(i) =
        random_point(rng, Vec3(-0.5, -0.5, 0.0), Vec3(0.5, 0.5, 0.6)).transpose();
    input.v.row(i) = random_point(rng, Vec3(-5, -5, -150), Vec3(5, 5, 0)).transpose();
    input.x.row(i) = input.x_start.row(i) + dt * input.v.row(i);
    input.mass[i] = rng.uniform(0.001, 0.01);
  }
  auto run = [&](int threads, Nodes* out) {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, threads);
    *out = input;
    return step(shape, start, end, Vec3(2.5, 0, 5), 0.3, dt, *out);
  };
  Nodes one(0), two(0);
  const ContactResult r1 = run(1, &one), r2 = run(2, &two);
  EXPECT_GT(r1.contacts, 500);
  EXPECT_EQ(r1.contacts, r2.contacts);
  EXPECT_EQ(r1.impulse, r2.impulse);
  EXPECT_EQ(r1.max_penetration, r2.max_penetration);
  EXPECT_EQ(one.x, two.x);
  EXPECT_EQ(one.v, two.v);
  for (int i = 0; i < n; ++i)
    ASSERT_GE(shape.signed_distance(end, one.x.row(i).transpose(), nullptr), kMargin - 1e-12);
}

TEST(ResolveContacts, RejectsMismatchedArrays) {
  const ObstacleShape floor(plane(Vec3::Zero(), Vec3::UnitZ()));
  Nodes nodes(3);
  nodes.x_start.setZero();
  nodes.x.setZero();
  nodes.v.setZero();
  nodes.mass.pop_back();
  EXPECT_THROW(step(floor, RigidPose(), RigidPose(), Vec3::Zero(), 0.1, 0.01, nodes), Error);
  nodes.mass.push_back(1.0);
  EXPECT_THROW(step(floor, RigidPose(), RigidPose(), Vec3::Zero(), 0.1, 0.0, nodes), Error);
}

TEST(EnclosingCircle, KnownTriangles) {
  // Equilateral of side 1: circumradius 1/√3.
  EXPECT_NEAR(enclosing_radius_sq(Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0.5, std::sqrt(0.75), 0)),
              1.0 / 3.0, 1e-15);
  // Right triangle 3-4-5: the circle on the hypotenuse, radius 2.5 (also the circumcircle).
  EXPECT_NEAR(enclosing_radius_sq(Vec3(0, 0, 0), Vec3(3, 0, 0), Vec3(0, 4, 1e-17)), 6.25, 1e-12);
  // Obtuse: the circle on the longest side, not the (larger) circumcircle.
  EXPECT_NEAR(enclosing_radius_sq(Vec3(0, 0, 0), Vec3(2, 0, 0), Vec3(1, 0.1, 0)), 1.0, 1e-15);
  // Collinear and coincident corners stay finite.
  EXPECT_NEAR(enclosing_radius_sq(Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(3, 0, 0)), 2.25, 1e-15);
  EXPECT_EQ(enclosing_radius_sq(Vec3(1, 1, 1), Vec3(1, 1, 1), Vec3(1, 1, 1)), 0.0);
  // Rotated and scaled: r² scales with the square.
  const Mat3 R = rotation(Vec3(1, -2, 0.5), 41.0);
  EXPECT_NEAR(enclosing_radius_sq(R * Vec3(0, 0, 0), R * Vec3(3, 0, 0), R * Vec3(0.5, 2, 0)),
              enclosing_radius_sq(Vec3(0, 0, 0), Vec3(3, 0, 0), Vec3(0.5, 2, 0)), 1e-12);
}

TEST(ResolveContacts, ChordAllowanceKeepsTheWholeTriangleOffASphere) {
  // An equilateral triangle whose corners point from the centre of a 10 cm ball along
  // directions 3 cm (tangentially) off its top, lying just inside the contact margin and
  // moving in. With the corners kept `margin` off, its flat middle is (R + m)·√(1 − r²/R²)
  // from the centre: 3.65 mm inside the ball. With the allowance it is exactly m off.
  const double R = 0.1, r = 0.03;
  const ObstacleShape ball(sphere(Vec3::Zero(), R));
  Nodes nodes(3);
  for (int k = 0; k < 3; ++k) {
    const double a = 2 * M_PI * k / 3;
    const Vec3 dir = Vec3(r * std::cos(a), r * std::sin(a), std::sqrt(R * R - r * r)) / R;
    nodes.x_start.row(k) = ((R + 0.5 * kMargin) * dir).transpose();
    nodes.v.row(k) = (-2.0 * dir).transpose();
  }
  nodes.x = nodes.x_start;
  const std::vector<std::array<int, 3>> triangles = {{0, 1, 2}};
  auto drop = [&](std::vector<double> margin) {
    Nodes n = nodes;
    resolve_contacts(ball, RigidPose(), RigidPose(), Vec3::Zero(), 0.0, margin, 0.01, n.x_start,
                     n.x, n.v, n.mass, n.pinned);
    // The closest point of the triangle to the ball over a barycentric grid with the centroid.
    double closest = 1e9;
    const int m = 39;
    for (int i = 0; i <= m; ++i)
      for (int j = 0; i + j <= m; ++j) {
        const double a = double(i) / m, b = double(j) / m;
        const Vec3 p = (a * n.x.row(0) + b * n.x.row(1) + (1 - a - b) * n.x.row(2)).transpose();
        closest = std::min(closest, ball.signed_distance(RigidPose(), p, nullptr));
      }
    return closest;
  };
  EXPECT_NEAR(drop(std::vector<double>(3, kMargin)),
              (R + kMargin) * std::sqrt(1 - r * r / (R * R)) - R, 1e-12);
  std::vector<double> allowance = ball.chord_allowance(RigidPose(), nodes.x, triangles, kMargin);
  ASSERT_EQ(allowance.size(), 3u);
  const double expected = (R + kMargin) / std::sqrt(1 - r * r / (R * R)) - (R + kMargin);
  for (double& a : allowance) {
    EXPECT_NEAR(a, expected, 1e-12);  // 4.8 mm
    a += kMargin;
  }
  EXPECT_NEAR(drop(allowance), kMargin, 1e-12);
  // The same ball moved by a pose: the allowance follows the body.
  const RigidPose moved = pose(rotation(Vec3(0, 1, 1), 30.0), Vec3(0.3, -0.2, 0.1));
  Points3 x_moved = nodes.x;
  for (int k = 0; k < 3; ++k) x_moved.row(k) = moved.apply(nodes.x.row(k).transpose()).transpose();
  const std::vector<double> again = ball.chord_allowance(moved, x_moved, triangles, kMargin);
  EXPECT_NEAR(again[1], expected, 1e-12);
  // A triangle too far out to reach the margin needs none.
  Points3 x_far = nodes.x;
  x_far.col(2).array() += 0.2;
  for (double a : ball.chord_allowance(RigidPose(), x_far, triangles, kMargin)) EXPECT_EQ(a, 0.0);
  // Flat faces need none; a bad margin is refused.
  EXPECT_TRUE(ObstacleShape(plane(Vec3::Zero(), Vec3::UnitZ()))
                  .chord_allowance(RigidPose(), nodes.x, triangles, kMargin)
                  .empty());
  allowance[1] = std::nan("");
  EXPECT_THROW(drop(allowance), Error);
}

}  // namespace
}  // namespace lamina
