// A paper sheet of about 5 K triangles draped over a ball (scenes/drape.json at a uniform
// 2.5 cm mesh, fracture off), with one layer and with two attached layers, for 20 frames with
// 2 threads: median ms per frame and PCG iterations per frame, and the median substep split
// into assembly, preconditioner setup, PCG, strain limiting and contact (the ball under the
// sheet). The layers issue asks two layers to cost at most 2.3× one; compare the two rows.
// Never fails on time.
#include <benchmark/benchmark.h>
#include <tbb/global_control.h>

#include <algorithm>
#include <vector>

#include "lamina/scene/scene_io.hpp"
#include "lamina/sim/simulation.hpp"
#include "median.hpp"

#ifndef LAMINA_SOURCE_DIR
#define LAMINA_SOURCE_DIR "."
#endif

namespace lamina {
namespace {

void BM_DrapeLayers(benchmark::State& st) {
  const int layers = static_cast<int>(st.range(0));
  tbb::global_control threads(tbb::global_control::max_allowed_parallelism, 2);
  Scene scene = load_scene(std::string(LAMINA_SOURCE_DIR) + "/scenes/drape.json");
  scene.mesh.max_edge = scene.mesh.min_edge = 0.025;
  scene.mesh.adaptive = false;
  scene.sheet.layers.resize(static_cast<std::size_t>(layers), scene.sheet.layers.front());
  constexpr int kFrames = 20;
  for (auto _ : st) {
    Simulation sim(scene);
    std::vector<double> wall, pcg, assembly, setup, solve, limit, contact;
    const double substeps = scene.time.substeps;
    for (int f = 0; f < kFrames; ++f) {
      const FrameStats s = sim.advance_frame();
      wall.push_back(s.wall_ms);
      pcg.push_back(static_cast<double>(s.pcg_iterations));
      assembly.push_back(s.assembly_ms / substeps);
      setup.push_back(s.setup_ms / substeps);
      solve.push_back(s.pcg_ms / substeps);
      limit.push_back(s.limit_ms / substeps);
      contact.push_back(s.contact_ms / substeps);
    }
    st.counters["triangles"] = sim.mesh().num_faces();
    st.counters["nodes"] = sim.model().num_nodes();
    st.counters["frame_ms_median"] = bench::median(wall);
    st.counters["pcg_per_frame_median"] = bench::median(pcg);
    // Per substep, medians over the frames.
    st.counters["assembly_ms"] = bench::median(assembly);
    st.counters["setup_ms"] = bench::median(setup);
    st.counters["pcg_ms"] = bench::median(solve);
    st.counters["limit_ms"] = bench::median(limit);
    st.counters["contact_ms"] = bench::median(contact);
  }
}

BENCHMARK(BM_DrapeLayers)
    ->ArgName("layers")
    ->Arg(1)
    ->Arg(2)
    ->Iterations(1)
    ->Unit(benchmark::kSecond);

}  // namespace
}  // namespace lamina
