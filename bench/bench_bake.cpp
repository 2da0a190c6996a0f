// Benchmarks of the bake on the bundled Cornell box. Run:
//   build/release/bench/bench_bake --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <string>

#include "rad/meshing/hierarchy.h"
#include "rad/meshing/scene.h"
#include "rad/solver/form_factor.h"
#include "rad/solver/solve.h"

using namespace rad;

namespace {

const meshing::Scene& cornell() {
  static const meshing::Scene scene =
      meshing::load_scene(std::string(RAD_SOURCE_DIR) + "/data/cornell_box/cornell_box.toml");
  return scene;
}

meshing::Hierarchy hierarchy(double element_size) {
  meshing::MeshingOptions o;
  o.patch_size = 4 * element_size;
  o.element_size = element_size;
  return meshing::build_hierarchy(cornell(), o);
}

// Every patch's form-factor row: the cost of the matrix, in rays per second.
void BM_PatchRows(benchmark::State& state) {
  const meshing::Hierarchy h = hierarchy(double(state.range(0)));
  solver::Visibility vis(h);
  uint64_t entries = 0;
  for (auto _ : state) {
    for (int p = 0; p < int(h.patches.size()); ++p) entries += solver::patch_row(h, vis, p, 16, 1).size();
  }
  state.counters["elements"] = double(h.elements.size());
  state.counters["rays/s"] = benchmark::Counter(double(vis.rays_cast()), benchmark::Counter::kIsRate);
  state.counters["entries"] = double(entries) / double(state.iterations());
}
BENCHMARK(BM_PatchRows)->Arg(40)->Arg(20)->Unit(benchmark::kMillisecond)->UseRealTime();

// A whole bake at the Cornell box's default settings (element 20 mm) and coarser.
void BM_Solve(benchmark::State& state) {
  const meshing::Hierarchy h = hierarchy(double(state.range(0)));
  solver::SolverSettings s;
  for (auto _ : state) {
    solver::Solution sol = solver::solve(cornell(), h, s);
    benchmark::DoNotOptimize(sol.radiosity.data());
    state.counters["iterations"] = sol.report.iterations;
    state.counters["residual"] = sol.report.residual;
  }
  state.counters["elements"] = double(h.elements.size());
}
BENCHMARK(BM_Solve)->Arg(40)->Arg(20)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
