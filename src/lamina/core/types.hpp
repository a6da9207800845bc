#pragma once
/// Array types shared by every module. Per-vertex and per-node arrays are row-major so a
/// row (one vertex) is contiguous and the whole array maps onto a flat vector for solvers.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <vector>

namespace lamina {

using Vec2 = Eigen::Vector2d;
using Vec3 = Eigen::Vector3d;
using Mat2 = Eigen::Matrix2d;
using Mat3 = Eigen::Matrix3d;
using Mat32 = Eigen::Matrix<double, 3, 2>;

/// |rows|×2 material coordinates, row-major.
using Points2 = Eigen::Matrix<double, Eigen::Dynamic, 2, Eigen::RowMajor>;
/// |rows|×3 world positions or velocities, row-major.
using Points3 = Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>;
/// |F|×3 vertex (or node) indices of triangles, counter-clockwise in material space.
using Triangles = Eigen::Matrix<int, Eigen::Dynamic, 3, Eigen::RowMajor>;

/// A flat view of a row-major |rows|×3 array as a 3|rows| vector.
inline Eigen::Map<Eigen::VectorXd> flat(Points3& p) {
  return Eigen::Map<Eigen::VectorXd>(p.data(), p.size());
}
inline Eigen::Map<const Eigen::VectorXd> flat(const Points3& p) {
  return Eigen::Map<const Eigen::VectorXd>(p.data(), p.size());
}

}  // namespace lamina
