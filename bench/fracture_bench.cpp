// scenes/foil_tear.json for 60 frames with 2 threads: ms per frame by stage (medians over the
// frames), cuts, and ms per cut: the fracture stage of the frames that cut over their cuts,
// and the cut loop alone (cuts and relaxation: its time summed over the frames that cut, over
// their cuts; and the median over those frames of its time per cut), without what follows it
// once per frame (solver rebuild, strain limiting, contact; its median is
// after_cuts_ms_median). first_test_ms_median is the loop on the frames that did not cut: the
// test of every node that each frame starts with. Prints counters; never fails on time.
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

using bench::median;

void BM_FoilTear(benchmark::State& st) {
  const int frames = static_cast<int>(st.range(0));
  tbb::global_control threads(tbb::global_control::max_allowed_parallelism, 2);
  const Scene scene = load_scene(std::string(LAMINA_SOURCE_DIR) + "/scenes/foil_tear.json");
  for (auto _ : st) {
    Simulation sim(scene);
    const int triangles_start = sim.mesh().num_faces();
    std::vector<double> wall, dynamics, fracture, loop_per_cut, after_cuts;
    std::vector<double> first_test;  // frames that did not cut: the loop is the first test
    double cut_ms = 0.0, loop_ms = 0.0;
    int cuts = 0;
    for (int f = 0; f < frames; ++f) {
      const FrameStats s = sim.advance_frame();
      wall.push_back(s.wall_ms);
      dynamics.push_back(s.dynamics_ms);
      fracture.push_back(s.fracture_ms);
      if (s.new_cuts == 0 && s.cut_loop_ms > 0.0) first_test.push_back(s.cut_loop_ms);
      if (s.new_cuts > 0) {
        cut_ms += s.fracture_ms;
        loop_ms += s.cut_loop_ms;
        cuts += s.new_cuts;
        loop_per_cut.push_back(s.cut_loop_ms / s.new_cuts);
        after_cuts.push_back(s.after_cuts_ms);
      }
    }
    st.counters["triangles_start"] = triangles_start;
    st.counters["triangles_end"] = sim.mesh().num_faces();
    st.counters["frame_ms_median"] = median(wall);
    st.counters["dynamics_ms_median"] = median(dynamics);
    st.counters["fracture_ms_median"] = median(fracture);
    double total = 0.0, frac = 0.0;
    for (std::size_t k = 0; k < wall.size(); ++k) {
      total += wall[k];
      frac += fracture[k];
    }
    st.counters["fracture_share"] = total > 0 ? frac / total : 0.0;
    st.counters["cuts"] = cuts;
    st.counters["ms_per_cut"] = cuts > 0 ? cut_ms / cuts : 0.0;
    // The cut loop's time over the run divided by its cuts: the ms per cut.
    st.counters["cut_loop_ms_per_cut"] = cuts > 0 ? loop_ms / cuts : 0.0;
    st.counters["cut_loop_ms_per_cut_median"] = loop_per_cut.empty() ? 0.0 : median(loop_per_cut);
    st.counters["first_test_ms_median"] = first_test.empty() ? 0.0 : median(first_test);
    st.counters["after_cuts_ms_median"] = after_cuts.empty() ? 0.0 : median(after_cuts);
  }
}

BENCHMARK(BM_FoilTear)->Arg(60)->Iterations(1)->Unit(benchmark::kSecond);

}  // namespace
}  // namespace lamina
