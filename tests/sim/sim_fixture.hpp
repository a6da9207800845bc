#pragma once
// Scenes written inline for simulation tests.
#include <algorithm>
#include <string>
#include <vector>

#include "lamina/scene/scene_io.hpp"
#include "lamina/sim/simulation.hpp"
#include "support/test_support.hpp"

namespace lamina::test {

inline Scene scene_from(const std::string& json) {
  return parse_scene(json, "test.json", source_dir() / "tests" / "scenes");
}

/// Gravitational potential energy −Σ m g·x of the sheet, J.
inline double potential_energy(const Simulation& sim) {
  double e = 0.0;
  const auto& x = sim.state().x;
  for (int n = 0; n < sim.model().num_nodes(); ++n)
    e -= sim.model().mass[n] * sim.scene().gravity.dot(x.row(n).transpose());
  return e;
}

/// Material areas of layer l's connected pieces (faces joined through shared nodes),
/// largest first.
inline std::vector<double> piece_areas(const Simulation& sim, int l) {
  const LayerTopology& topo = sim.layers()[static_cast<std::size_t>(l)];
  std::vector<int> parent(static_cast<std::size_t>(topo.num_nodes()));
  for (std::size_t i = 0; i < parent.size(); ++i) parent[i] = static_cast<int>(i);
  auto root = [&](int i) {
    while (parent[static_cast<std::size_t>(i)] != i) i = parent[static_cast<std::size_t>(i)];
    return i;
  };
  const int F = sim.mesh().num_faces();
  for (int f = 0; f < F; ++f)
    for (int c = 1; c < 3; ++c) {
      const int a = root(topo.corner_node(f, 0)), b = root(topo.corner_node(f, c));
      if (a != b) parent[static_cast<std::size_t>(std::max(a, b))] = std::min(a, b);
    }
  std::vector<double> area(parent.size(), 0.0);
  for (int f = 0; f < F; ++f)
    area[static_cast<std::size_t>(root(topo.corner_node(f, 0)))] += sim.mesh().face_area(f);
  std::vector<double> pieces;
  for (double a : area)
    if (a > 0.0) pieces.push_back(a);
  std::sort(pieces.rbegin(), pieces.rend());
  return pieces;
}

inline double kinetic_energy(const Simulation& sim) {
  double e = 0.0;
  for (int n = 0; n < sim.model().num_nodes(); ++n)
    e += 0.5 * sim.model().mass[n] * sim.state().v.row(n).squaredNorm();
  return e;
}

}  // namespace lamina::test
