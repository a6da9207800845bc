// Handles after a long tear (a few seconds of release time, so not in the sanitizer run).
#include <gtest/gtest.h>

#include <cstdio>

#include "lamina/scene/scene_io.hpp"
#include "sim_fixture.hpp"

namespace lamina {
namespace {

// After cuts that reach the held edges, each handle holds what looking every node up in its
// region again gives (a run resumed from a checkpoint does that: it builds the sheet whole),
// with the same rest positions to the bit. The run takes over the handles of the nodes a cut
// carries over and looks up only the new ones, so this checks both halves: a cut at a held
// edge splits held nodes and inserts new vertices inside the strips.
TEST(Handles, AfterCutsIntoTheHeldEdgesTheyHoldWhatAFreshLookupFinds) {
  // The ball scene as it was before it cut 600 times a second: cut once a frame, its sheet
  // tears into scraps along the held edges (8 held nodes at inserted vertices), where the
  // shipped scene makes one.
  const Scene scene = load_scene(test::source_dir() / "scenes" / "ball_penetration.json",
                                 {"seed=7", "time.fps=60", "time.substeps=10", "time.frames=18",
                                  "materials.paper.toughness=25", "mesh.refine=[]"});
  Simulation sim(scene);
  std::vector<std::size_t> held_at_start;
  for (const HandleState& h : sim.handles()) held_at_start.push_back(h.nodes.size());
  const int vertices_at_start = sim.mesh().num_vertices();
  for (int f = 0; f < scene.time.frames; ++f) sim.advance_frame();
  const Simulation fresh(scene, sim.checkpoint("test"));
  ASSERT_EQ(sim.handles().size(), fresh.handles().size());
  int new_held = 0;
  for (std::size_t h = 0; h < sim.handles().size(); ++h) {
    const HandleState &a = sim.handles()[h], &b = fresh.handles()[h];
    ASSERT_EQ(a.nodes, b.nodes) << "handle " << h;
    ASSERT_EQ(a.rest.rows(), b.rest.rows());
    EXPECT_TRUE(a.rest == b.rest) << "handle " << h;
    for (int n : a.nodes) new_held += sim.model().node_vertex[n] >= vertices_at_start ? 1 : 0;
    std::printf("handle %zu: %zu nodes at the start, %zu now\n", h, held_at_start[h],
                a.nodes.size());
  }
  std::printf("%d held nodes at vertices the run inserted\n", new_held);
  EXPECT_GT(new_held, 0) << "the cuts must reach into a held strip for this test to have power";
}

}  // namespace
}  // namespace lamina
