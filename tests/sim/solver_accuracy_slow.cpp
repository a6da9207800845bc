// The shipped velocity-solve tolerance is accurate enough: 30 frames of the default scene, and
// the drape scene through its first contact with the sphere, with the shipped solver settings
// stay within 0.1 mm of the same run solved to 1e-9.
//
// The drape is checked for 4 frames, not 30: from frame 5 the sheet buckles as it wraps the
// sphere, and any two solves part there, however tight (1e-9 and 1e-10 are 2 mm apart after
// frame 5 and 85 mm after 10; docs/performance.md, *Why the drape scene is in the
// accuracy test for 4 frames only*).
#include <gtest/gtest.h>

#include <cstdio>

#include "lamina/scene/scene_io.hpp"
#include "lamina/sim/simulation.hpp"
#include "support/test_support.hpp"

namespace lamina {
namespace {

Points3 run(Scene scene, double tolerance, int frames) {
  scene.solver.pcg_tolerance = tolerance;
  Simulation sim(std::move(scene));
  for (int f = 0; f < frames; ++f) sim.advance_frame();
  return sim.state().x;
}

/// The largest node distance (m) after `frames` frames between the scene solved at its own
/// tolerance and at 1e-9.
double distance_from_a_tight_solve(const Scene& scene, int frames) {
  const Points3 tight = run(scene, 1e-9, frames);
  const Points3 shipped = run(scene, scene.solver.pcg_tolerance, frames);
  EXPECT_EQ(shipped.rows(), tight.rows());
  if (shipped.rows() != tight.rows()) return 1.0;
  const double d = (shipped - tight).rowwise().norm().maxCoeff();
  std::printf(
      "%s at tolerance %g: largest node distance from the 1e-9 solve after %d frames: "
      "%.3g mm\n",
      scene.name.c_str(), scene.solver.pcg_tolerance, frames, 1e3 * d);
  return d;
}

TEST(SolverAccuracy, DefaultSceneAtTheShippedToleranceMatchesATightSolve) {
  // Fracture off: a crack is a threshold, and two solves a hair apart may cut at different
  // frames, which says nothing about the solver's accuracy.
  Scene scene = load_scene(test::source_dir() / "scenes" / "default.json");
  scene.fracture.enabled = false;
  // Measured 3.5e-5 mm at 1e-6 (2.7e-4 mm at 1e-5, 0.007 mm at 1e-4, 0.03 mm at 1e-3): the
  // swinging sheet forgives a loose solve, which the drape's contact (below) does not.
  EXPECT_LT(distance_from_a_tight_solve(scene, 30), 1e-4);
}

TEST(SolverAccuracy, DrapeAtTheShippedToleranceMatchesATightSolveThroughFirstContact) {
  // Frame 4 is the first of wide contact (398 nodes on the sphere, from 1 in frame 3).
  const Scene scene = load_scene(test::source_dir() / "scenes" / "drape.json");
  ASSERT_FALSE(scene.fracture.enabled);
  // Measured 0.005 mm at 1e-6 (0.05 mm at 1e-5, 0.08 mm at 1e-4, 1.3 mm at 1e-3).
  EXPECT_LT(distance_from_a_tight_solve(scene, 4), 1e-4);
}

}  // namespace
}  // namespace lamina
