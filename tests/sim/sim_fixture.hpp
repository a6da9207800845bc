#pragma once
// Scenes written inline for simulation tests.
#include <string>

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

inline double kinetic_energy(const Simulation& sim) {
  double e = 0.0;
  for (int n = 0; n < sim.model().num_nodes(); ++n)
    e += 0.5 * sim.model().mass[n] * sim.state().v.row(n).squaredNorm();
  return e;
}

}  // namespace lamina::test
