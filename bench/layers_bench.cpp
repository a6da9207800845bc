// A paper sheet of about 5 K triangles draped over a ball (scenes/drape.json at a uniform
// 2.5 cm mesh, fracture off), with one layer and with two attached layers, for 20 frames with
// 2 threads: median ms per frame and PCG iterations per frame. The layers issue asks two
// layers to cost at most 2.3× one; compare the two rows. Never fails on time.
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
    std::vector<double> wall, pcg;
    for (int f = 0; f < kFrames; ++f) {
      const FrameStats s = sim.advance_frame();
      wall.push_back(s.wall_ms);
      pcg.push_back(static_cast<double>(s.pcg_iterations));
    }
    st.counters["triangles"] = sim.mesh().num_faces();
    st.counters["nodes"] = sim.model().num_nodes();
    st.counters["frame_ms_median"] = bench::median(wall);
    st.counters["pcg_per_frame_median"] = bench::median(pcg);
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
