// The substep of a sheet that has torn, by stage: foil_tear after 40 frames (its crack most
// of the way across) and paper_two_layer after 26 (2 + 2 pieces), under the defaults ("energy"
// after every substep), resumed from a checkpoint taken there and run
// for 5 frames with 2 threads. Prints, per substep (medians over the frames), the system's
// assembly, the preconditioner's setup, PCG, strain limiting and contact in ms, PCG
// iterations, and the cut loop per frame; and the same sheet's PCG iterations per substep over
// its first 3 frames, before it tore, with their ratio (the speed issue asks for at most
// 1.5). Counters only; never fails on time.
#include <benchmark/benchmark.h>
#include <tbb/global_control.h>

#include <string>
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

struct TornCase {
  const char* scene;
  int torn_at;  ///< the frame the checkpoint is taken at
};

constexpr TornCase kCases[] = {{"foil_tear", 40}, {"paper_two_layer", 26}};
constexpr int kWholeFrames = 3;
constexpr int kTimedFrames = 5;

void BM_TornSubstep(benchmark::State& st) {
  const TornCase& c = kCases[st.range(0)];
  tbb::global_control threads(tbb::global_control::max_allowed_parallelism, 2);
  const Scene scene = load_scene(std::string(LAMINA_SOURCE_DIR) + "/scenes/" + c.scene + ".json");
  const double substeps = scene.time.substeps;
  // Run to the tear once, noting the whole sheet's iterations on the way.
  Simulation run(scene);
  std::vector<double> whole_iterations;
  int fragments = 0;
  while (run.frame() < c.torn_at) {
    const FrameStats s = run.advance_frame();
    if (s.frame <= kWholeFrames) whole_iterations.push_back(s.pcg_iterations / substeps);
    fragments = 0;
    for (int f : s.fragments) fragments += f;
  }
  const CheckpointData torn = run.checkpoint(scene_fingerprint(scene));
  for (auto _ : st) {
    Simulation sim(scene, torn);
    std::vector<double> assembly, setup, pcg, limit, contact, iterations, cut_loop, substep;
    for (int k = 0; k < kTimedFrames; ++k) {
      const FrameStats s = sim.advance_frame();
      assembly.push_back(s.assembly_ms / substeps);
      setup.push_back(s.setup_ms / substeps);
      pcg.push_back(s.pcg_ms / substeps);
      limit.push_back(s.limit_ms / substeps);
      contact.push_back(s.contact_ms / substeps);
      substep.push_back(s.dynamics_ms / substeps);
      iterations.push_back(s.pcg_iterations / substeps);
      cut_loop.push_back(s.cut_loop_ms);
    }
    st.counters["triangles"] = sim.mesh().num_faces();
    st.counters["pieces"] = fragments;
    st.counters["substep_ms"] = median(substep);
    st.counters["assembly_ms"] = median(assembly);
    st.counters["setup_ms"] = median(setup);
    st.counters["pcg_ms"] = median(pcg);
    st.counters["limit_ms"] = median(limit);
    st.counters["contact_ms"] = median(contact);
    st.counters["cut_loop_ms_per_frame"] = median(cut_loop);
    st.counters["pcg_iters_torn"] = median(iterations);
    st.counters["pcg_iters_whole"] = median(whole_iterations);
    st.counters["torn_over_whole"] = median(iterations) / median(whole_iterations);
  }
  st.SetLabel(c.scene);
}

BENCHMARK(BM_TornSubstep)->DenseRange(0, 1)->Iterations(1)->Unit(benchmark::kSecond);

}  // namespace
}  // namespace lamina
