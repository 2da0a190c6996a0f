// Form-factor throughput against raw Embree on the same scene, in the same run. Run:
//   build/release/bench/bench_form_factors --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
// Rows are timed at the bake's quadrature tolerance (/3: 1e-3) and at viewfactors' (/5).
// Rows run as in the bake: in parallel over patches, each parallel inside.
// Two scenes: a closed box of 6 x 32 x 32 elements in 6 x 4 x 4 patches with six floating
// plates (about a third of the pairs partly occluded), every row; and the bundled office
// (Office*), every 64th row. Two baselines on segments shaped like the rows' rays: raw
// Embree at its best (RawEmbreeOccluded) and the loop's own BVH (VisibilityOccluded:
// robust, the plane filter). The /1 and /2 arguments are the number of TBB threads (a
// task_arena of that size).
#include <benchmark/benchmark.h>
#include <embree3/rtcore.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "hand_scene.h"
#include "rad/meshing/hierarchy.h"
#include "rad/meshing/scene.h"
#include "rad/solver/form_factor.h"
#include "rad/solver/form_factors.h"
#include "kernels.h"

using namespace rad;
using meshing::Vec3;

namespace {

const test::HandScene& scene() {
  static const test::HandScene hs = [] {
    const int n = 32;
    test::HandScene s = test::make_box(1.0, n, 4, {0.5, 0.5, 0.5}, {});
    for (int k = 0; k < 3; ++k) {
      const Vec3 o{0.15 + 0.25 * k, 0.2, 0.3 + 0.15 * k};
      s.add({o, {0.2, 0, 0}, {0, 0.5, 0}, n / 4, n / 4, 1, 1, {0.5, 0.5, 0.5}, {}, ""});
      s.add({o, {0, 0.5, 0}, {0.2, 0, 0}, n / 4, n / 4, 1, 1, {0.5, 0.5, 0.5}, {}, ""});
    }
    return s;
  }();
  return hs;
}

// Raw Embree: the scene's input triangles, no filter, rtcOccluded16 (incoherent) on precomputed
// segments shaped like the form-factor rays (16 per random element/patch pair that face
// each other, ends uniform on both; the pairs in the loop's order, by patch and then
// element), parallel over packets.
struct Raw {
  RTCDevice device = nullptr;
  RTCScene rtc = nullptr;
  std::vector<float> org, dir, len;  // 3 + 3 + 1 floats per segment
  // Per pair (16 segments each): its patch, the element's plane and the patch's.
  std::vector<int> patch;
  std::vector<solver::SurfacePlane> start, end;
  size_t count = 0;
  explicit Raw(const meshing::Hierarchy& H) {
    device = rtcNewDevice(nullptr);
    rtc = rtcNewScene(device);
    rtcSetSceneBuildQuality(rtc, RTC_BUILD_QUALITY_HIGH);
    const size_t tris = H.triangle_vertices.size() / 3;
    RTCGeometry g = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
    auto* vb = static_cast<float*>(rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                                           3 * sizeof(float), 3 * tris));
    auto* ib = static_cast<unsigned*>(rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                                              3 * sizeof(unsigned), tris));
    for (size_t k = 0; k < 3 * tris; ++k) {
      vb[3 * k] = float(H.triangle_vertices[k].x);
      vb[3 * k + 1] = float(H.triangle_vertices[k].y);
      vb[3 * k + 2] = float(H.triangle_vertices[k].z);
      ib[k] = unsigned(k);
    }
    rtcCommitGeometry(g);
    rtcAttachGeometry(rtc, g);
    rtcReleaseGeometry(g);
    rtcCommitScene(rtc);
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> U(0, 1);
    auto point_on = [&](const std::vector<Vec3>& q) {
      const double u = U(rng), v = U(rng);
      const Vec3 a = q[0] + (q[1] - q[0]) * u, b = q[3] + (q[2] - q[3]) * u;
      return a + (b - a) * v;
    };
    std::vector<std::pair<int, int>> chosen;  // (patch, element)
    while (chosen.size() < (1u << 15)) {
      const int ei = int(rng() % H.elements.size()), pi = int(rng() % H.patches.size());
      const auto& e = H.elements[size_t(ei)];
      const auto& p = H.patches[size_t(pi)];
      if (e.polygon == p.polygon || dot(p.normal, e.centroid - p.centroid) <= 0 ||
          dot(e.normal, p.centroid - e.centroid) <= 0)
        continue;
      chosen.push_back({pi, ei});
    }
    std::sort(chosen.begin(), chosen.end());
    for (const auto& [pi, ei] : chosen) {
      const auto& e = H.elements[size_t(ei)];
      const auto& p = H.patches[size_t(pi)];
      std::vector<Vec3> ev;
      for (int v : e.vertices) ev.push_back(H.vertices[size_t(v)]);
      patch.push_back(pi);
      start.push_back({e.centroid, e.normal});
      end.push_back({p.centroid, p.normal});
      for (int r = 0; r < 16; ++r) {
        const Vec3 a = point_on(ev), b = point_on(p.corners);
        const Vec3 d = b - a;
        const double l = length(d);
        org.insert(org.end(), {float(a.x), float(a.y), float(a.z)});
        dir.insert(dir.end(), {float(d.x / l), float(d.y / l), float(d.z / l)});
        len.push_back(float(l));
      }
    }
    count = len.size();
  }
  ~Raw() {
    rtcReleaseScene(rtc);
    rtcReleaseDevice(device);
  }
  // Traces every segment once; returns the number unoccluded.
  uint64_t trace_all() const {
    std::atomic<uint64_t> seen{0};
    tbb::parallel_for(size_t(0), count / 16, [&](size_t b) {
      alignas(64) RTCRay16 r;
      alignas(64) int valid[16];
      for (int i = 0; i < 16; ++i) {
        const size_t k = 16 * b + size_t(i);
        valid[i] = -1;
        r.org_x[i] = org[3 * k];
        r.org_y[i] = org[3 * k + 1];
        r.org_z[i] = org[3 * k + 2];
        r.dir_x[i] = dir[3 * k];
        r.dir_y[i] = dir[3 * k + 1];
        r.dir_z[i] = dir[3 * k + 2];
        r.tnear[i] = 1e-4f * len[k];
        r.tfar[i] = (1 - 1e-4f) * len[k];
        r.time[i] = 0;
        r.mask[i] = 0xffffffffu;
        r.id[i] = unsigned(i);
        r.flags[i] = 0;
      }
      RTCIntersectContext ctx;
      rtcInitIntersectContext(&ctx);
      // Incoherent: on these rays (and on this Embree, 3.13 with AVX-512) 1.35x faster
      // than the coherent packet traversal -- the baseline is raw Embree at its best.
      ctx.flags = RTC_INTERSECT_CONTEXT_FLAG_INCOHERENT;
      rtcOccluded16(valid, rtc, &ctx, &r);
      uint64_t s = 0;
      for (int i = 0; i < 16; ++i) s += r.tfar[i] >= 0;
      seen.fetch_add(s, std::memory_order_relaxed);
    });
    return seen.load();
  }
};

const Raw& raw() {
  static const Raw r(scene().hierarchy);
  return r;
}

// The bundled office (data/office, 62k elements at its default meshing): a real scene,
// with a deeper BVH and most pairs culled whole, beside the small box above.
const meshing::Hierarchy& office() {
  static const meshing::Hierarchy h = [] {
    const meshing::Scene sc =
        meshing::load_scene(std::string(RAD_SOURCE_DIR) + "/data/office/office.toml");
    return meshing::build_hierarchy(sc, meshing::resolve_options(sc, {}));
  }();
  return h;
}

const Raw& raw_office() {
  static const Raw r(office());
  return r;
}

void raw_occluded(benchmark::State& state, const Raw& r) {
  tbb::task_arena arena(int(state.range(0)));
  uint64_t rays = 0;
  for (auto _ : state) {
    arena.execute([&] { benchmark::DoNotOptimize(r.trace_all()); });
    rays += r.count;
  }
  state.counters["rays/s"] = benchmark::Counter(double(rays), benchmark::Counter::kIsRate);
}

void BM_RawEmbreeOccluded(benchmark::State& state) { raw_occluded(state, raw()); }
void BM_OfficeRawEmbreeOccluded(benchmark::State& state) { raw_occluded(state, raw_office()); }

// The same segments through the loop's own BVH (solver::Visibility: robust traversal, the
// plane filter where a segment needs it, each segment with its element's plane and its
// patch's), in batches of one patch's pairs (at most 128 pairs), as patch_row passes them:
// what tracing costs as the form-factor loop must trace, without the loop around it.
void visibility_occluded(benchmark::State& state, const meshing::Hierarchy& H, const Raw& r) {
  solver::Visibility vis(H);
  std::vector<Vec3> from(r.count), to(r.count);
  for (size_t k = 0; k < r.count; ++k) {
    from[k] = {r.org[3 * k], r.org[3 * k + 1], r.org[3 * k + 2]};
    const double l = r.len[k];
    to[k] = from[k] + Vec3{r.dir[3 * k] * l, r.dir[3 * k + 1] * l, r.dir[3 * k + 2] * l};
  }
  std::vector<const solver::SurfacePlane*> ptrs(r.count);
  for (size_t k = 0; k < r.count; ++k) ptrs[k] = &r.start[k / 16];
  std::vector<size_t> batches;  // first pair of each batch, then the end
  for (size_t q = 0; q < r.patch.size(); ++q)
    if (q == 0 || r.patch[q] != r.patch[q - 1] || q - batches.back() == 128) batches.push_back(q);
  batches.push_back(r.patch.size());
  tbb::task_arena arena(int(state.range(0)));
  for (auto _ : state)
    arena.execute([&] {
      tbb::parallel_for(size_t(0), batches.size() - 1, [&](size_t b) {
        const size_t first = 16 * batches[b], n = 16 * (batches[b + 1] - batches[b]);
        benchmark::DoNotOptimize(vis.count_visible_batch(&from[first], &to[first], int(n), &ptrs[first],
                                                         &r.end[batches[b]]));
      });
    });
  state.counters["rays/s"] = benchmark::Counter(double(vis.rays_cast()), benchmark::Counter::kIsRate);
}
void BM_VisibilityOccluded(benchmark::State& state) { visibility_occluded(state, scene().hierarchy, raw()); }
void BM_OfficeVisibilityOccluded(benchmark::State& state) { visibility_occluded(state, office(), raw_office()); }

// Every patch's ray-cast row (16 rays per pair at most): rays/s counts the shadow rays,
// but the time includes everything else in patch_row (culling, the receiver quadrature,
// sampling, the coplanarity filter), which is the point of the comparison. Second
// argument: the quadrature tolerance as -log10 (3: the bake's default --ff-tolerance,
// 5: patch_row's and viewfactors' default).
// Rows of patches 0, stride, 2 stride, ... of H (in parallel, as the bake computes them).
void raycast_rows(benchmark::State& state, const meshing::Hierarchy& H, int stride) {
  solver::Visibility vis(H);
  tbb::task_arena arena(int(state.range(0)));
  const double tol = std::pow(10.0, -double(state.range(1)));
  const int rows = (int(H.patches.size()) + stride - 1) / stride;
  uint64_t entries = 0;
  std::atomic<uint64_t> stored{0};
  for (auto _ : state) {
    // Rows in parallel, each row parallel inside, as the bake computes them
    // (solver/src/system.cpp): one row alone has too few blocks to keep two threads busy
    // to its end.
    arena.execute([&] {
      tbb::parallel_for(0, rows, [&](int k) {
        stored.fetch_add(solver::patch_row(H, vis, k * stride, 16, 1, tol).size(), std::memory_order_relaxed);
      });
    });
  }
  entries = stored.load();
  const double pairs = double(H.elements.size()) * double(rows) * double(state.iterations());
  state.counters["rays/s"] = benchmark::Counter(double(vis.rays_cast()), benchmark::Counter::kIsRate);
  state.counters["pairs/s"] = benchmark::Counter(pairs, benchmark::Counter::kIsRate);
  state.counters["rays/entry"] = double(vis.rays_cast()) / double(std::max<uint64_t>(entries, 1));
  state.counters["entries"] = double(entries) / double(state.iterations());
}

void BM_RaycastRows(benchmark::State& state) { raycast_rows(state, scene().hierarchy, 1); }

// Every 64th of the office's patches (the whole matrix is most of the bake's ~10 s).
void BM_OfficeRaycastRows(benchmark::State& state) { raycast_rows(state, office(), 64); }

// The unoccluded rows (no rays): the cost of culling and the receiver quadrature alone.
void BM_RaycastRowsNoRays(benchmark::State& state) {
  const auto& H = scene().hierarchy;
  solver::Visibility vis(H);
  tbb::task_arena arena(int(state.range(0)));
  const double tol = std::pow(10.0, -double(state.range(1)));
  for (auto _ : state)
    arena.execute([&] {
      tbb::parallel_for(0, int(H.patches.size()),
                        [&](int p) { benchmark::DoNotOptimize(solver::patch_row(H, vis, p, 0, 1, tol)); });
    });
  const double pairs = double(H.elements.size()) * double(H.patches.size()) * double(state.iterations());
  state.counters["pairs/s"] = benchmark::Counter(pairs, benchmark::Counter::kIsRate);
}

// Hemicube rows of every 16th patch (each: 64 placements x 3 res^2 rays).
void BM_HemicubeRows(benchmark::State& state) {
  const auto& H = scene().hierarchy;
  solver::FormFactorSettings s;
  s.method = solver::FormFactorMethod::hemicube;
  s.hemicube_resolution = int(state.range(1));
  const auto engine = solver::make_form_factor_engine(H, s);
  tbb::task_arena arena(int(state.range(0)));
  for (auto _ : state)
    arena.execute([&] {
      for (int p = 0; p < int(H.patches.size()); p += 16) benchmark::DoNotOptimize(engine->row(p));
    });
  state.counters["rays/s"] = benchmark::Counter(double(engine->rays_cast()), benchmark::Counter::kIsRate);
}

// Lambert's point kernel alone, scalar (point_to_polygon) against 4 lanes
// (point_to_polygon_batch), on 2^16 points spread over a plane at distance c (argument,
// in 1/100) below a 0.25 x 0.25 square, as the receiver's Gauss points see a patch.
std::vector<Vec3> kernel_points(double c) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> U(-0.4, 0.6);
  std::vector<Vec3> pts(1 << 16);
  for (auto& p : pts) p = {U(rng), U(rng), -c};
  return pts;
}
const Vec3 kSquare[4] = {{0, 0, 0}, {0.25, 0, 0}, {0.25, 0.25, 0}, {0, 0.25, 0}};

void BM_KernelScalar(benchmark::State& state) {
  const auto pts = kernel_points(state.range(0) / 100.0);
  for (auto _ : state)
    for (const Vec3& p : pts) benchmark::DoNotOptimize(solver::detail::point_to_polygon(p, {0, 0, 1}, kSquare, 4));
  state.counters["points/s"] = benchmark::Counter(double(pts.size()) * double(state.iterations()),
                                                  benchmark::Counter::kIsRate);
}

void BM_KernelBatch(benchmark::State& state) {
  const auto pts = kernel_points(state.range(0) / 100.0);
  std::vector<double> out(pts.size());
  for (auto _ : state) {
    for (size_t i = 0; i < pts.size(); i += 4)
      solver::detail::point_to_polygon_batch(&pts[i], 4, {0, 0, 1}, kSquare, 4, &out[i]);
    benchmark::DoNotOptimize(out.data());
  }
  state.counters["points/s"] = benchmark::Counter(double(pts.size()) * double(state.iterations()),
                                                  benchmark::Counter::kIsRate);
}

}  // namespace

BENCHMARK(BM_KernelScalar)->Arg(15)->Arg(40)->Arg(100)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_KernelBatch)->Arg(15)->Arg(40)->Arg(100)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_RawEmbreeOccluded)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_VisibilityOccluded)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_RaycastRows)->Args({1, 3})->Args({2, 3})->Args({1, 5})->Args({2, 5})
    ->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_RaycastRowsNoRays)->Args({1, 3})->Args({2, 3})->Args({1, 5})->Args({2, 5})
    ->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_OfficeRawEmbreeOccluded)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_OfficeVisibilityOccluded)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_OfficeRaycastRows)->Args({1, 3})->Args({2, 3})->Args({1, 5})->Args({2, 5})
    ->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_HemicubeRows)->Args({1, 64})->Args({2, 64})
    ->Unit(benchmark::kMillisecond)->UseRealTime();

BENCHMARK_MAIN();
