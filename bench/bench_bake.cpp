// Benchmarks of the bake on the bundled Cornell box, and of meshing. Run:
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

// Meshing with the contact pass: the bundled office (issue 12's bound: under 2 s), and a
// floor with n x n solid boxes standing on it (6 n^2 + 1 polygons, every box cutting the
// floor): the pass looks only at polygons whose boxes meet (CGAL's box intersection), so
// the time grows with the polygons, not with their pairs.
void BM_MeshOffice(benchmark::State& state) {
  const meshing::Scene scene = meshing::load_scene(std::string(RAD_SOURCE_DIR) + "/data/office/office.toml");
  for (auto _ : state) {
    meshing::Hierarchy h = meshing::build_hierarchy(scene, {});
    benchmark::DoNotOptimize(h.elements.data());
    state.counters["elements"] = double(h.elements.size());
  }
  state.counters["polygons"] = double(scene.polygons.size());
}
BENCHMARK(BM_MeshOffice)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_MeshBoxesOnAFloor(benchmark::State& state) {
  const int n = int(state.range(0));
  meshing::Scene scene;
  scene.materials.push_back({"white", {0.5, 0.5, 0.5}, {}});
  scene.surfaces.push_back({"floor"});
  auto quad = [&](meshing::Vec3 a, meshing::Vec3 b, meshing::Vec3 c, meshing::Vec3 d, int surface) {
    meshing::Polygon p;
    p.vertices = {a, b, c, d};
    p.surface = surface;
    scene.polygons.push_back(p);
  };
  quad({0, 0, 0}, {double(n), 0, 0}, {double(n), double(n), 0}, {0, double(n), 0}, 0);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      scene.surfaces.push_back({"box"});
      const int s = int(scene.surfaces.size()) - 1;
      const double x0 = i + 0.25, x1 = i + 0.75, y0 = j + 0.25, y1 = j + 0.75, z1 = 0.5;
      quad({x0, y0, 0}, {x0, y1, 0}, {x1, y1, 0}, {x1, y0, 0}, s);
      quad({x0, y0, z1}, {x1, y0, z1}, {x1, y1, z1}, {x0, y1, z1}, s);
      quad({x0, y0, 0}, {x1, y0, 0}, {x1, y0, z1}, {x0, y0, z1}, s);
      quad({x0, y1, 0}, {x0, y1, z1}, {x1, y1, z1}, {x1, y1, 0}, s);
      quad({x0, y0, 0}, {x0, y0, z1}, {x0, y1, z1}, {x0, y1, 0}, s);
      quad({x1, y0, 0}, {x1, y1, 0}, {x1, y1, z1}, {x1, y0, z1}, s);
    }
  meshing::MeshingOptions o;
  o.patch_size = 1;
  o.element_size = 0.5;
  for (auto _ : state) {
    meshing::Hierarchy h = meshing::build_hierarchy(scene, o);
    benchmark::DoNotOptimize(h.elements.data());
    state.counters["hidden_pieces"] = double(h.hidden_pieces);
  }
  state.counters["polygons"] = double(scene.polygons.size());
}
BENCHMARK(BM_MeshBoxesOnAFloor)->Arg(8)->Arg(16)->Arg(32)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
