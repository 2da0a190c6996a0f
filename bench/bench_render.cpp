// Pictures of the bundled Cornell box solution (its own settings: 80 mm patches, 20 mm
// elements): the headless ray-traced render against the VTK one. Run:
//   build/release/bench/bench_render                       (trace only)
//   xvfb-run -a -s "-screen 0 1280x1024x24" build/release/bench/bench_render   (+ VTK)
// Arguments: width, height, samples per axis (VTK: 1 sample, the rasteriser's), threads
// (0: all cores); the
// 1 x 1 trace is the fixed cost (the BVH over the display triangles).
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <string>

#include "rad/meshing/hierarchy.h"
#include "rad/meshing/scene.h"
#include "rad/render/trace.h"
#include "rad/solver/solve.h"
#include "rad/viewer/render.h"

using namespace rad;

namespace {

const viewer::BakedSolution& cornell() {
  static const viewer::BakedSolution s = [] {
    const meshing::Scene scene =
        meshing::load_scene(std::string(RAD_SOURCE_DIR) + "/data/cornell_box/cornell_box.toml");
    meshing::MeshingOptions opt;
    opt.patch_size = scene.settings.patch_size.value_or(80);
    opt.element_size = scene.settings.element_size.value_or(20);
    const meshing::Hierarchy h = meshing::build_hierarchy(scene, opt);
    return viewer::make_baked_solution(scene, h, solver::solve(scene, h, {}), {});
  }();
  return s;
}

viewer::RenderOptions options(const benchmark::State& state) {
  viewer::RenderOptions o;
  o.camera = cornell().cameras.front();
  o.width = static_cast<int>(state.range(0));
  o.height = static_cast<int>(state.range(1));
  return o;
}

void BM_TraceRender(benchmark::State& state) {
  const viewer::RenderOptions o = options(state);
  render::TraceOptions t;
  t.samples_per_axis = static_cast<int>(state.range(2));
  t.threads = static_cast<int>(state.range(3));
  for (auto _ : state) benchmark::DoNotOptimize(render::trace_render(cornell(), o, t));
  state.counters["cells"] = double(cornell().cells.size());
  state.counters["rays/s"] = benchmark::Counter(
      double(o.width) * o.height * t.samples_per_axis * t.samples_per_axis, benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_TraceRender)->Args({1, 1, 1, 0})->Args({512, 512, 1, 0})->Args({512, 512, 3, 0})
    ->Args({1024, 768, 1, 0})->Args({1024, 768, 3, 0})->Args({1024, 768, 3, 1})
    ->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_VtkRender(benchmark::State& state) {
  const viewer::RenderOptions o = options(state);
  for (auto _ : state) benchmark::DoNotOptimize(viewer::render(cornell(), o));
}

// The VTK render needs an X display: registered only where there is one.
[[maybe_unused]] const bool vtk_registered = [] {
  const char* d = std::getenv("DISPLAY");
  if (d == nullptr || *d == '\0') return false;
  benchmark::RegisterBenchmark("BM_VtkRender", BM_VtkRender)
      ->Args({512, 512, 1})->Args({1024, 768, 1})->Unit(benchmark::kMillisecond)->UseRealTime();
  return true;
}();

}  // namespace

BENCHMARK_MAIN();
