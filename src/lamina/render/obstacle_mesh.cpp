#include "lamina/render/obstacle_mesh.hpp"

#include <cmath>
#include <fstream>
#include <sstream>

namespace lamina::render {
namespace {

constexpr double kPi = 3.14159265358979323846;

Surface sphere(double radius) {
  constexpr int kLon = 48, kLat = 24;
  Surface s;
  s.x.resize(2 + (kLat - 1) * kLon, 3);
  s.x.row(0) = Vec3(0, 0, -radius);
  s.x.row(1) = Vec3(0, 0, radius);
  for (int i = 1; i < kLat; ++i) {
    const double th = -0.5 * kPi + kPi * i / kLat;
    for (int j = 0; j < kLon; ++j) {
      const double ph = 2 * kPi * j / kLon;
      s.x.row(2 + (i - 1) * kLon + j) =
          radius * Vec3(std::cos(th) * std::cos(ph), std::cos(th) * std::sin(ph), std::sin(th));
    }
  }
  auto ring = [](int i, int j) { return 2 + (i - 1) * kLon + (j % kLon); };
  std::vector<Eigen::Vector3i> f;
  for (int j = 0; j < kLon; ++j) {
    f.emplace_back(0, ring(1, j + 1), ring(1, j));
    f.emplace_back(1, ring(kLat - 1, j), ring(kLat - 1, j + 1));
    for (int i = 1; i + 1 < kLat; ++i) {
      f.emplace_back(ring(i, j), ring(i, j + 1), ring(i + 1, j + 1));
      f.emplace_back(ring(i, j), ring(i + 1, j + 1), ring(i + 1, j));
    }
  }
  s.faces.resize(static_cast<Eigen::Index>(f.size()), 3);
  for (std::size_t k = 0; k < f.size(); ++k) s.faces.row(static_cast<Eigen::Index>(k)) = f[k];
  return s;
}

Surface box(const Vec3& size) {
  Surface s;
  s.x.resize(8, 3);
  for (int k = 0; k < 8; ++k)
    s.x.row(k) = 0.5 * Vec3((k & 1 ? 1 : -1) * size.x(), (k & 2 ? 1 : -1) * size.y(),
                            (k & 4 ? 1 : -1) * size.z());
  // Two triangles per side, counter-clockwise seen from outside.
  const int quads[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4},
                           {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  s.faces.resize(12, 3);
  for (int q = 0; q < 6; ++q) {
    s.faces.row(2 * q) = Eigen::Vector3i(quads[q][0], quads[q][1], quads[q][2]);
    s.faces.row(2 * q + 1) = Eigen::Vector3i(quads[q][0], quads[q][2], quads[q][3]);
  }
  return s;
}

Surface plane(const Vec3& point, const Vec3& normal_in, const Eigen::AlignedBox3d& focus) {
  constexpr int kCells = 12;
  const Vec3 n = normal_in.norm() > 0 ? normal_in.normalized() : Vec3(0, 0, 1);
  const Vec3 a = (std::abs(n.x()) < 0.9 ? Vec3(1, 0, 0) : Vec3(0, 1, 0)).cross(n).normalized();
  const Vec3 b = n.cross(a);
  const Vec3 c = focus.isEmpty() ? point : focus.center();
  const Vec3 centre = c - (c - point).dot(n) * n;
  const double half = focus.isEmpty() ? 1.0 : std::max(0.75 * focus.diagonal().norm(), 1e-3);
  Surface s;
  s.x.resize((kCells + 1) * (kCells + 1), 3);
  for (int i = 0; i <= kCells; ++i)
    for (int j = 0; j <= kCells; ++j)
      s.x.row(i * (kCells + 1) + j) =
          centre + half * ((2.0 * i / kCells - 1) * a + (2.0 * j / kCells - 1) * b);
  s.faces.resize(2 * kCells * kCells, 3);
  const Color light = srgb8(214, 214, 208), dark = srgb8(176, 178, 176);
  for (int i = 0; i < kCells; ++i)
    for (int j = 0; j < kCells; ++j) {
      const int v = i * (kCells + 1) + j, q = 2 * (i * kCells + j);
      s.faces.row(q) = Eigen::Vector3i(v, v + kCells + 1, v + kCells + 2);
      s.faces.row(q + 1) = Eigen::Vector3i(v, v + kCells + 2, v + 1);
      const Color col = (i + j) % 2 ? dark : light;
      s.face_colors.push_back(col);
      s.face_colors.push_back(col);
    }
  s.front = light;
  s.back = srgb8(120, 120, 128);
  return s;
}

void place(Surface& s, const ObstaclePose& pose) {
  for (Eigen::Index i = 0; i < s.x.rows(); ++i)
    s.x.row(i) = (pose.rotation * s.x.row(i).transpose() + pose.position).transpose();
}

}  // namespace

bool read_obj(const std::string& path, Points3& x, Triangles& faces) {
  std::ifstream in(path);
  if (!in) return false;
  std::vector<Vec3> v;
  std::vector<Eigen::Vector3i> f;
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream ls(line);
    std::string tag;
    ls >> tag;
    if (tag == "v") {
      Vec3 p;
      ls >> p.x() >> p.y() >> p.z();
      v.push_back(p);
    } else if (tag == "f") {
      std::vector<int> idx;
      std::string tok;
      while (ls >> tok) {
        const int i = std::stoi(tok.substr(0, tok.find('/')));
        idx.push_back(i > 0 ? i - 1 : static_cast<int>(v.size()) + i);
      }
      for (std::size_t k = 1; k + 1 < idx.size(); ++k) f.emplace_back(idx[0], idx[k], idx[k + 1]);
    }
  }
  x.resize(static_cast<Eigen::Index>(v.size()), 3);
  for (std::size_t i = 0; i < v.size(); ++i) x.row(static_cast<Eigen::Index>(i)) = v[i];
  faces.resize(static_cast<Eigen::Index>(f.size()), 3);
  for (std::size_t i = 0; i < f.size(); ++i) {
    for (int k = 0; k < 3; ++k)
      if (f[i][k] < 0 || f[i][k] >= static_cast<int>(v.size())) return false;
    faces.row(static_cast<Eigen::Index>(i)) = f[i];
  }
  return true;
}

Surface obstacle_surface(const ObstacleShape& shape, const ObstaclePose& pose,
                         const Eigen::AlignedBox3d& focus) {
  Surface s;
  if (shape.type == "plane") return plane(pose.position, pose.rotation * shape.normal, focus);
  if (shape.type == "sphere") {
    s = sphere(shape.radius);
  } else if (shape.type == "box") {
    s = box(shape.size);
  } else if (shape.type == "mesh") {
    // OBJ vertices are world positions at t = 0: express them about c0 before posing.
    if (!read_obj(shape.path, s.x, s.faces)) return Surface{};
    s.x.rowwise() -= shape.reference.transpose();
  } else {
    return s;
  }
  place(s, pose);
  s.front = srgb8(150, 162, 184);
  s.back = srgb8(90, 90, 100);
  return s;
}

Eigen::AlignedBox3d obstacle_bounds(const ObstacleShape& shape, const ObstaclePose& pose) {
  Eigen::AlignedBox3d box;
  if (shape.type == "plane") return box;
  const Surface s = obstacle_surface(shape, pose, box);
  for (Eigen::Index i = 0; i < s.x.rows(); ++i) box.extend(s.x.row(i).transpose());
  return box;
}

}  // namespace lamina::render
