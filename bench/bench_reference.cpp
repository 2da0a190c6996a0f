// Benchmarks of the path-traced reference (rad/solver/reference.h). Run:
//   build/release/bench/bench_reference --benchmark_repetitions=3 --benchmark_report_aggregates_only=true
// BM_CornellSurfaces/30 is issue 10's target: every surface of the bundled Cornell box to a
// relative standard error of 0.003 within 15 minutes on 2 cores (counter target_s = 900).
// BM_FurnaceSeeds is the slow statistical check the unit tests keep small: over many seeds
// at a large sample count, the scatter of the furnace estimate about E / (1 - rho) against
// the standard error the tracer reports (ratio ~1), and the largest deviation in those
// standard errors (|z| ~ 3 at most for 32 seeds x 6 surfaces).
#include <benchmark/benchmark.h>

#include <cmath>
#include <string>

#include "hand_scene.h"
#include "rad/meshing/hierarchy.h"
#include "rad/meshing/scene.h"
#include "rad/solver/reference.h"

using namespace rad;

namespace {

struct Cornell {
  meshing::Scene scene;
  meshing::Hierarchy triangles;
  Cornell() {
    scene = meshing::load_scene(std::string(RAD_SOURCE_DIR) + "/data/cornell_box/cornell_box.toml");
    triangles = meshing::build_input_triangulation(scene);
  }
};

const Cornell& cornell() {
  static const Cornell c;
  return c;
}

void BM_CornellSurfaces(benchmark::State& state) {
  const solver::ReferenceTracer tracer(cornell().scene, cornell().triangles);
  solver::ReferenceStop stop;
  stop.rel_error = double(state.range(0)) * 1e-4;
  solver::ReferenceSettings settings;
  solver::ReferenceRun run;
  for (auto _ : state) {
    const auto surf = tracer.surfaces(stop, settings, {}, &run);
    benchmark::DoNotOptimize(surf.data());
  }
  state.counters["paths"] = double(run.paths);
  state.counters["paths/s"] = double(run.paths) / run.seconds;
  state.counters["rays/s"] = double(run.rays) / run.seconds;
  state.counters["worst_rel_se"] = run.worst_rel_error;
  state.counters["target_s"] = 900;
}
BENCHMARK(BM_CornellSurfaces)->Arg(100)->Arg(30)->Unit(benchmark::kSecond)->UseRealTime()->Iterations(1);

void BM_FurnaceSeeds(benchmark::State& state) {
  const double rho = double(state.range(0)) / 100;
  test::HandScene hs = test::make_box(1.0, 1, 1, meshing::Rgb{rho, rho, rho}, meshing::Rgb{1, 1, 1});
  const solver::ReferenceTracer tracer(hs.scene, hs.hierarchy);
  solver::ReferenceStop stop;
  stop.samples = 10000;
  const double exact = 1 / (1 - rho);
  double sq = 0, se2 = 0, zmax = 0;
  int n = 0;
  for (auto _ : state) {
    for (std::uint64_t seed = 1; seed <= 32; ++seed) {
      solver::ReferenceSettings settings;
      settings.seed = seed;
      for (const auto& s : tracer.surfaces(stop, settings)) {
        const double d = s.radiosity.mean.r - exact;
        sq += d * d;
        se2 += s.radiosity.se.r * s.radiosity.se.r;
        zmax = std::max(zmax, std::abs(d) / s.radiosity.se.r);
        ++n;
      }
    }
  }
  state.counters["rms_over_se"] = std::sqrt(sq / n) / std::sqrt(se2 / n);
  state.counters["max_abs_z"] = zmax;
  state.counters["rel_se"] = std::sqrt(se2 / n) / exact;
}
BENCHMARK(BM_FurnaceSeeds)->Arg(50)->Arg(90)->Arg(99)->Unit(benchmark::kSecond)->UseRealTime()->Iterations(1);

}  // namespace

BENCHMARK_MAIN();
