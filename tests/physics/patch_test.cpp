// Patch test: an affine deformation of a patch of triangles gives the same strain in every
// triangle and no net force on interior nodes.
#include <gtest/gtest.h>

#include "lamina/physics/membrane.hpp"

namespace lamina {
namespace {

TEST(Membrane, PatchTestAffineDeformation) {
  const PlaneStress m{1.75e6, 0.18, 0.25e-3};
  // An irregular fan: interior node 0 at the origin, six irregular neighbours.
  std::vector<Vec2> X = {Vec2(0.001, -0.0005)};
  for (int i = 0; i < 6; ++i) {
    const double a = i * M_PI / 3 + 0.2 * std::sin(3.0 * i),
                 r = 0.01 * (1.0 + 0.3 * std::cos(2.0 * i));
    X.emplace_back(r * std::cos(a), r * std::sin(a));
  }
  Eigen::Matrix<double, 3, 2> A;
  A << 1.03, 0.02, -0.01, 0.97, 0.004, 0.01;  // an affine map into 3D with a little shear
  const Vec3 b(0.2, -0.1, 0.05);
  auto map = [&](const Vec2& p) -> Vec3 { return A * p + b; };
  Vec3 f0 = Vec3::Zero();
  Vec3 first_stress;
  for (int i = 0; i < 6; ++i) {
    const int j = 1 + i, k = 1 + (i + 1) % 6;
    const MembraneRest r = membrane_rest(X[0], X[j], X[k]);
    MembraneKinematics kin;
    const auto f = membrane_force(map(X[0]), map(X[j]), map(X[k]), r, m, &kin);
    f0 += f.segment<3>(0);
    const Vec3 s = membrane_stress(kin, m);
    if (i == 0) first_stress = s;
    EXPECT_LT((s - first_stress).norm(), 1e-9 * first_stress.norm()) << "triangle " << i;
  }
  EXPECT_GT(first_stress.norm(), 1e4);  // the patch really is strained
  // Interior force is a sum of O(1e-1 N) terms cancelling to round-off.
  EXPECT_LT(f0.norm(), 1e-12 * 1e3);
}

}  // namespace
}  // namespace lamina
