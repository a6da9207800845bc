// Time of one implicit substep (assembly + preconditioner setup + PCG) on a 1 m × 1 m paper
// sheet hanging from its two top corners, for block-Jacobi and multigrid preconditioning at
// 1 and 2 threads. Prints ms per substep, PCG iterations and peak memory; never fails on time.
#include <benchmark/benchmark.h>
#include <sys/resource.h>
#include <tbb/global_control.h>

#include <map>
#include <memory>

#include "../tests/physics/grid_fixture.hpp"
#include "lamina/physics/integrator.hpp"
#include "lamina/physics/sheet_model.hpp"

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
// rotations in the near-null space).
void BM_Substep(benchmark::State& st) {
  const int n = static_cast<int>(st.range(0));
  const int threads = static_cast<int>(st.range(1));
  const auto kind = st.range(2) == 0 ? PreconditionerKind::BlockJacobi : PreconditionerKind::Amg;
  const HangingSheet& h = hanging_sheet(n);
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism, threads);
  AmgOptions amg;
  amg.rotations = st.range(2) == 2;
  Integrator integrator(h.model, amg);
  SheetState s = h.start;
  StepOptions opt;
  opt.preconditioner = kind;
  Points3 reaction;
  double iterations = 0.0, solve = 0.0;
  int unconverged = 0;
  for (auto _ : st) {
    const StepReport r = integrator.step(h.model, s, h.pinned, h.target, opt, reaction);
    iterations += r.pcg.iterations;
    solve += r.solve_seconds;
    unconverged += r.pcg.converged ? 0 : 1;
  }
  const double steps = static_cast<double>(st.iterations());
  st.counters["triangles"] = static_cast<double>(h.model.elements.size());
  st.counters["pcg_iters"] = iterations / steps;
  st.counters["solve_ms"] = 1e3 * solve / steps;
  st.counters["unconverged"] = unconverged;
  // Peak resident memory of the whole process so far (ru_maxrss is in KiB on Linux).
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  st.counters["peak_rss_MiB"] = static_cast<double>(usage.ru_maxrss) / 1024.0;
  st.SetLabel(kind == PreconditionerKind::BlockJacobi ? "block-jacobi"
              : amg.rotations                         ? "amg+rotations"
                                                      : "amg");
}

// 71² and 158² cells: 10 082 and 49 928 triangles.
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

}  // namespace
}  // namespace lamina

BENCHMARK_MAIN();
