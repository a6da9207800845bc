// Time of one substep (assembly, preconditioner setup, PCG, strain limiting) on a 1 m × 1 m
// paper sheet hanging from its two top corners, for block-Jacobi and multigrid preconditioning
// at 1 and 2 threads. Prints ms per substep split by stage, PCG iterations and peak memory;
// never fails on time. The sheet touches no obstacle, so contact costs nothing here;
// BM_DrapeLayers (layers_bench.cpp) prints the split with a body under the sheet.
#include <benchmark/benchmark.h>
#include <sys/resource.h>
#include <tbb/global_control.h>

#include <chrono>
#include <map>
#include <memory>

#include "../tests/physics/grid_fixture.hpp"
#include "lamina/core/memory.hpp"
#include "lamina/physics/integrator.hpp"
#include "lamina/physics/sheet_model.hpp"
#include "lamina/physics/strain_limit.hpp"

namespace lamina {
namespace {

// A sheet of n×n cells (2n² triangles) that has already sagged for `kWarmSteps` substeps, so
// the membranes are loaded in-plane as in a running simulation.
struct HangingSheet {
  SheetModel model;
  std::unique_ptr<Integrator> integrator;
  SheetState start;
  std::vector<char> pinned;
  Points3 target;
};

constexpr int kWarmSteps = 60;

const HangingSheet& hanging_sheet(int n) {
  static std::map<int, std::unique_ptr<HangingSheet>> cache;
  auto& slot = cache[n];
  if (slot) return *slot;
  slot = std::make_unique<HangingSheet>();
  HangingSheet& h = *slot;
  const MaterialMesh mesh = test::grid_mesh(1.0, 1.0, n, n);
  h.model = build_sheet_model(test::paper_scene(), mesh, {test::uncut_topology(mesh)});
  const int N = h.model.num_nodes();
  h.start.x = Points3::Zero(N, 3);
  h.start.x.leftCols(2) = mesh.X;
  h.start.v = Points3::Zero(N, 3);
  h.pinned.assign(static_cast<std::size_t>(N), 0);
  h.pinned[static_cast<std::size_t>(n * (n + 1))] = 1;
  h.pinned[static_cast<std::size_t>(N - 1)] = 1;
  h.target = h.start.x;
  h.integrator = std::make_unique<Integrator>(h.model);
  StepOptions opt;
  Points3 reaction;
  for (int s = 0; s < kWarmSteps; ++s)
    h.integrator->step(h.model, h.start, h.pinned, h.target, opt, reaction);
  return h;
}

// Arguments: cells per side, threads, preconditioner (0 block-Jacobi, 1 AMG, 2 AMG with
// rotations in the near-null space, 3 AMG with smoothed prolongation).
void BM_Substep(benchmark::State& st) {
  const int n = static_cast<int>(st.range(0));
  const int threads = static_cast<int>(st.range(1));
  const auto kind = st.range(2) == 0 ? PreconditionerKind::BlockJacobi : PreconditionerKind::Amg;
  const HangingSheet& h = hanging_sheet(n);
  tbb::global_control parallelism(tbb::global_control::max_allowed_parallelism, threads);
  AmgOptions amg;
  amg.rotations = st.range(2) == 2;
  amg.smoothed = st.range(2) == 3;
  Integrator integrator(h.model, amg);
  const StrainLimiter limiter(h.model, integrator);
  const StrainLimitOptions limits;
  SheetState s = h.start;
  StepOptions opt;
  opt.preconditioner = kind;
  Points3 reaction;
  double sweeps = 0.0, iterations = 0.0, assembly = 0.0, setup = 0.0, pcg = 0.0, limit = 0.0;
  int unconverged = 0;
  for (auto _ : st) {
    const StepReport r = integrator.step(h.model, s, h.pinned, h.target, opt, reaction);
    const auto t0 = std::chrono::steady_clock::now();
    sweeps += limiter.apply(h.model, s.x, s.v, h.pinned, limits, opt.dt).sweeps;
    limit += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    iterations += r.pcg.iterations;
    assembly += r.assembly_seconds;
    setup += r.setup_seconds;
    pcg += r.solve_seconds - r.setup_seconds;
    unconverged += r.pcg.converged ? 0 : 1;
  }
  const double steps = static_cast<double>(st.iterations());
  st.counters["triangles"] = static_cast<double>(h.model.elements.size());
  st.counters["pcg_iters"] = iterations / steps;
  st.counters["assembly_ms"] = 1e3 * assembly / steps;
  st.counters["setup_ms"] = 1e3 * setup / steps;
  st.counters["pcg_ms"] = 1e3 * pcg / steps;
  st.counters["limit_ms"] = 1e3 * limit / steps;
  st.counters["limit_sweeps"] = sweeps / steps;
  st.counters["unconverged"] = unconverged;
  // Peak resident memory of the whole process so far (ru_maxrss is in KiB on Linux).
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  st.counters["peak_rss_MiB"] = static_cast<double>(usage.ru_maxrss) / 1024.0;
  st.SetLabel(kind == PreconditionerKind::BlockJacobi ? "block-jacobi"
              : amg.rotations                         ? "amg+rotations"
              : amg.smoothed                          ? "amg+smoothed"
                                                      : "amg");
}

// 26², 71² and 158² cells: 1 352 (about the size of scenes/default.json, 1 394), 10 082 and
// 49 928 triangles.
BENCHMARK(BM_Substep)
    ->ArgNames({"cells", "threads", "amg"})
    ->ArgsProduct({{26}, {1, 2}, {1}})
    ->Iterations(100)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(BM_Substep)
    ->ArgNames({"cells", "threads", "amg"})
    ->ArgsProduct({{71}, {1, 2}, {0, 1, 2}})
    ->Iterations(30)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(BM_Substep)
    ->ArgNames({"cells", "threads", "amg"})
    ->ArgsProduct({{158}, {1, 2}, {0, 1, 2}})
    ->Iterations(10)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// Mesh independence (the torn-sheet speed issue): the same sheet at 71², 141² and 282² cells,
// 10 082, 39 762 and 159 048 triangles, 2 threads. With a multigrid whose convergence does
// not depend on the mesh, pcg_iters stays level and the time per substep grows about as the
// triangles do (4× per row). The 282² sheet's 60 warm-up substeps take about a minute.
BENCHMARK(BM_Substep)
    ->Name("BM_Scaling")
    ->ArgNames({"cells", "threads", "amg"})
    ->ArgsProduct({{71, 141, 282}, {2}, {1, 3}})
    ->Iterations(5)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace
}  // namespace lamina

int main(int argc, char** argv) {
  lamina::keep_freed_memory();  // as the CLI does, so rebuilds cost what they cost in a run
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
