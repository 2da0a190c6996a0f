// The reference path tracer (rad/solver/reference.h). Embree stays in this file.
//
// Layout: Impl holds the BVH and the per-triangle physics (normal, material, emission,
// sampling tables). `run_rounds` is the one driver of every stage: rounds of samples over
// items (surfaces, points, pixels), each sample keyed by (seed, stage, item, index), the
// work split into fixed units whose partial sums are merged in unit order, so the result
// does not depend on how TBB schedules them.
#include "rad/solver/reference.h"

#include <embree3/rtcore.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <limits>
#include <mutex>
#include <stdexcept>
#include <string>

namespace rad::solver {
namespace {

constexpr double kPi = 3.14159265358979323846;

// ------------------------------------------------------------------ random numbers ----
std::uint64_t mix64(std::uint64_t z) {
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  return z ^ (z >> 31);
}

std::uint64_t key(std::uint64_t seed, std::uint64_t stage, std::uint64_t item, std::uint64_t sample) {
  std::uint64_t h = mix64(seed + 0x9e3779b97f4a7c15ull);
  h = mix64(h ^ (stage * 0xd1b54a32d192ed03ull));
  h = mix64(h ^ (item + 0x632be59bd9b4e019ull));
  return mix64(h ^ (sample * 0x9e3779b97f4a7c15ull + 0x2545f4914f6cdd1dull));
}

// SplitMix64 as a stream: passes BigCrush, one add and a mix per draw.
struct Rng {
  std::uint64_t state;
  explicit Rng(std::uint64_t s) : state(s) {}
  double uniform() {
    state += 0x9e3779b97f4a7c15ull;
    return static_cast<double>(mix64(state) >> 11) * 0x1.0p-53;  // [0, 1)
  }
};

enum Stage : std::uint64_t { kStageSurfaces = 1, kStagePoints = 2, kStageImage = 3, kStageDirect = 4, kStageShift = 5 };

// ------------------------------------------------------------------ geometry ----------
struct Frame {
  Vec3 u, v, n;
};

// Duff et al. 2017: an orthonormal basis from a unit normal without a branch on a cut.
Frame frame_of(const Vec3& n) {
  const double sign = std::copysign(1.0, n.z);
  const double a = -1.0 / (sign + n.z);
  const double b = n.x * n.y * a;
  return {{1.0 + sign * n.x * n.x * a, sign * b, -sign * n.x}, {b, sign + n.y * n.y * a, -n.y}, n};
}

Vec3 cosine_direction(const Vec3& n, Rng& rng) {
  const Frame f = frame_of(n);
  const double r2 = rng.uniform();
  const double phi = 2 * kPi * rng.uniform();
  const double r = std::sqrt(r2);
  const double z = std::sqrt(std::max(0.0, 1.0 - r2));
  return f.u * (r * std::cos(phi)) + f.v * (r * std::sin(phi)) + f.n * z;
}

double max3(const Rgb& c) { return std::max({c.r, c.g, c.b}); }
double sum3(const Rgb& c) { return c.r + c.g + c.b; }

struct Tri {
  Vec3 a, b, c;
  Vec3 normal;  // unit, on the side of the polygon's Newell normal
  double area = 0;
  int polygon = 0, surface = 0, material = 0;
  Rgb rho, emission;
  double emitter_pdf_area = 0;  // density of the emitter sampler per unit area here (0: not emissive)
};

Vec3 point_in(const Tri& t, double u1, double u2) {
  const double s = std::sqrt(u1);
  return t.a * (1 - s) + t.b * (s * (1 - u2)) + t.c * (s * u2);
}

// Picks index i with probability (cdf[i] - cdf[i-1]) / cdf.back(); returns the draw
// rescaled to [0,1) inside the pick, so one number serves both.
std::size_t pick(const std::vector<double>& cdf, double u, double& rescaled) {
  const double x = u * cdf.back();
  std::size_t i = static_cast<std::size_t>(std::upper_bound(cdf.begin(), cdf.end(), x) - cdf.begin());
  if (i >= cdf.size()) i = cdf.size() - 1;
  const double lo = i ? cdf[i - 1] : 0.0;
  const double w = cdf[i] - lo;
  rescaled = w > 0 ? std::clamp((x - lo) / w, 0.0, std::nextafter(1.0, 0.0)) : 0.5;
  return i;
}

void embree_error(void* user, RTCError code, const char* message) {
  auto* last = static_cast<std::string*>(user);
  *last = "Embree error " + std::to_string(static_cast<int>(code)) + ": " + (message ? message : "(no message)");
}

// ------------------------------------------------------------------ accumulators ------
// Six values per sample (two RGB triples: what each stage reports) and the criterion
// quantity q = r + g + b of the first triple.
struct Acc {
  std::uint64_t n = 0;
  double s[6] = {0, 0, 0, 0, 0, 0};
  double s2[6] = {0, 0, 0, 0, 0, 0};
  double q = 0, q2 = 0;
  void add(const double v[6]) {
    ++n;
    for (int k = 0; k < 6; ++k) {
      s[k] += v[k];
      s2[k] += v[k] * v[k];
    }
    const double x = v[0] + v[1] + v[2];
    q += x;
    q2 += x * x;
  }
  void merge(const Acc& o) {
    n += o.n;
    for (int k = 0; k < 6; ++k) {
      s[k] += o.s[k];
      s2[k] += o.s2[k];
    }
    q += o.q;
    q2 += o.q2;
  }
  double mean(int k) const { return n ? s[k] / double(n) : 0.0; }
  // Standard error of the mean: sample variance (n - 1) over n.
  static double se_of(double sum, double sum2, std::uint64_t n) {
    if (n < 2) return n ? std::numeric_limits<double>::infinity() : 0.0;
    const double m = sum / double(n);
    const double var = std::max(0.0, (sum2 - m * sum) / double(n - 1));
    return std::sqrt(var / double(n));
  }
  double se(int k) const { return se_of(s[k], s2[k], n); }
  // Relative standard error of q; 0 for an item whose every sample was 0.
  double rel() const {
    if (n == 0) return std::numeric_limits<double>::infinity();
    const double m = q / double(n);
    const double e = se_of(q, q2, n);
    if (m == 0) return e == 0 ? 0.0 : std::numeric_limits<double>::infinity();
    return e / std::abs(m);
  }
  RgbEstimate triple(int first) const {
    RgbEstimate r;
    r.mean = {mean(first), mean(first + 1), mean(first + 2)};
    r.se = {se(first), se(first + 1), se(first + 2)};
    r.samples = n;
    return r;
  }
};

using SampleFn = std::function<void(std::size_t item, std::uint64_t sample, double out[6], std::uint64_t& rays)>;

struct Job {
  std::string stage;
  std::size_t items = 0;
  SampleFn sample;
  bool global = false;  // one criterion over all items (the image) rather than per item
  std::uint64_t first_round = 256;
};

}  // namespace

struct ReferenceTracer::Impl {
  RTCDevice device = nullptr;
  RTCScene scene = nullptr;
  std::string last_error;
  std::vector<Tri> tris;
  std::vector<std::size_t> emitters;   // triangles with emission, sampled by power
  std::vector<double> emitter_cdf;
  struct Light {
    Vec3 position;
    meshing::PointLight source;  // its intensity towards w: meshing::light_intensity
  };
  std::vector<Light> lights;
  double m2 = 1;       // (metres per unit)^2, for the point lights' inverse square law
  double offset = 0;   // origin offset along the normal: steps off the surface a ray leaves
  std::vector<std::vector<std::size_t>> surface_tris;
  std::vector<std::vector<double>> surface_cdf;
  std::vector<SurfaceReference> surface_info;

  Impl() = default;
  Impl(const Impl&) = delete;
  Impl& operator=(const Impl&) = delete;
  ~Impl() {
    if (scene) rtcReleaseScene(scene);
    if (device) rtcReleaseDevice(device);
  }

  // Closest front-or-back hit along a unit direction within (0, tfar); -1: none.
  long intersect(const Vec3& o, const Vec3& d, double tfar, double& t) const {
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    RTCRayHit rh;
    rh.ray.org_x = static_cast<float>(o.x);
    rh.ray.org_y = static_cast<float>(o.y);
    rh.ray.org_z = static_cast<float>(o.z);
    rh.ray.dir_x = static_cast<float>(d.x);
    rh.ray.dir_y = static_cast<float>(d.y);
    rh.ray.dir_z = static_cast<float>(d.z);
    rh.ray.tnear = 0.0f;
    rh.ray.tfar = static_cast<float>(tfar);
    rh.ray.time = 0.0f;
    rh.ray.mask = 0xffffffffu;
    rh.ray.id = 0;
    rh.ray.flags = 0;
    rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rh.hit.primID = RTC_INVALID_GEOMETRY_ID;
    rtcIntersect1(scene, &ctx, &rh);
    if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return -1;
    t = rh.ray.tfar;
    return static_cast<long>(rh.hit.primID);
  }

  bool occluded(const Vec3& o, const Vec3& d, double tfar) const {
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    RTCRay r;
    r.org_x = static_cast<float>(o.x);
    r.org_y = static_cast<float>(o.y);
    r.org_z = static_cast<float>(o.z);
    r.dir_x = static_cast<float>(d.x);
    r.dir_y = static_cast<float>(d.y);
    r.dir_z = static_cast<float>(d.z);
    r.tnear = 0.0f;
    r.tfar = static_cast<float>(tfar);
    r.time = 0.0f;
    r.mask = 0xffffffffu;
    r.id = 0;
    r.flags = 0;
    rtcOccluded1(scene, &ctx, &r);
    return r.tfar < 0;  // Embree sets tfar = -inf on a hit
  }

  // Irradiance H at (x, n) from one path. `direct_only`: next-event estimation alone,
  // without the MIS weight (the whole direct term from light sampling).
  Rgb irradiance(Vec3 x, Vec3 n, Rng& rng, std::uint64_t& rays, bool direct_only) const {
    Rgb H{};
    Rgb beta{1, 1, 1};
    for (;;) {
      const Vec3 org = x + n * offset;
      // Point lights.
      // The geometry (distance, cosines) is taken at x itself; only the shadow ray
      // starts at the offset origin.
      for (const Light& L : lights) {
        const Vec3 d = L.position - x;
        const double r2 = dot(d, d);
        if (!(r2 > 0)) continue;
        const double r = std::sqrt(r2);
        const double c = dot(n, d) / r;
        if (c <= 0) continue;
        const Rgb I = meshing::light_intensity(L.source, d / -r);  // W/sr per channel
        if (!(I.sum() > 0)) continue;
        ++rays;
        const Vec3 s = L.position - org;
        const double rs = length(s);
        if (!(rs > 0) || !occluded(org, s / rs, rs)) H += beta * I * (c / (r2 * m2));
      }
      // Area emitters by their power.
      if (!emitters.empty()) {
        double u;
        const Tri& t = tris[emitters[pick(emitter_cdf, rng.uniform(), u)]];
        const Vec3 y = point_in(t, u, rng.uniform());
        const Vec3 d = y - x;
        const double r2 = dot(d, d);
        if (r2 > 0) {
          const double r = std::sqrt(r2);
          const Vec3 w = d / r;
          const double cx = dot(n, w), cy = -dot(t.normal, w);
          if (cx > 0 && cy > 0) {
            const double p_light = t.emitter_pdf_area * r2 / cy;  // per steradian
            const double p_bsdf = cx / kPi;
            const double mis = direct_only ? 1.0 : p_light * p_light / (p_light * p_light + p_bsdf * p_bsdf);
            ++rays;
            // Stop short of the emitter by a relative hair: it lies on a surface.
            const Vec3 s = y - org;
            const double rs = length(s);
            if (rs > 0 && !occluded(org, s / rs, rs * (1 - 1e-6)))
              H += beta * t.emission * (mis * cx / (kPi * p_light));
          }
        }
      }
      if (direct_only) break;
      // Continue by cosine sampling: pi L(y) = E(y) + rho(y) H(y).
      const Vec3 w = cosine_direction(n, rng);
      ++rays;
      double th = 0;
      const long hit = intersect(org, w, std::numeric_limits<float>::infinity(), th);
      if (hit < 0) break;
      const Tri& t = tris[static_cast<std::size_t>(hit)];
      const double cy = -dot(t.normal, w);
      if (cy <= 0) break;  // the back of a surface: black
      if (t.emitter_pdf_area > 0) {
        const double p_bsdf = dot(n, w) / kPi;
        const double p_light = t.emitter_pdf_area * th * th / cy;
        H += beta * t.emission * (p_bsdf * p_bsdf / (p_bsdf * p_bsdf + p_light * p_light));
      }
      beta = beta * t.rho;
      const double q = max3(beta);
      if (!(q > 0)) break;
      if (q < 1) {
        if (rng.uniform() >= q) break;
        beta = beta / q;
      }
      x = org + w * th;
      n = t.normal;
    }
    return H;
  }

  // The triangle a probe point lies on, facing its normal, or -1.
  long locate(const ProbePoint& p) const {
    const double reach = 16 * offset;
    double t = 0;
    const long hit = intersect(p.position + p.normal * reach, -p.normal, 2 * reach, t);
    if (hit < 0) return -1;
    return dot(tris[static_cast<std::size_t>(hit)].normal, p.normal) > 0.99 ? hit : -1;
  }

  std::vector<Acc> run_rounds(const Job& job, const ReferenceStop& stop, const ReferenceSettings& settings,
                              const ReferenceProgressFn& progress, ReferenceRun* run) const;
};

namespace {
void check_stop(const ReferenceStop& stop, const ReferenceSettings& settings) {
  if (!(stop.samples > 0 || stop.rel_error > 0 || stop.max_seconds > 0 || settings.cancel))
    throw std::invalid_argument("reference: no stopping rule (give samples, a relative error or a time limit)");
  if (!(stop.rel_error >= 0) || !std::isfinite(stop.rel_error))
    throw std::invalid_argument("reference: the relative error must be a finite number >= 0");
  if (!(stop.max_seconds >= 0) || !std::isfinite(stop.max_seconds))
    throw std::invalid_argument("reference: the time limit must be a finite number >= 0");
}
}  // namespace

std::vector<Acc> ReferenceTracer::Impl::run_rounds(const Job& job, const ReferenceStop& stop,
                                                   const ReferenceSettings& settings,
                                                   const ReferenceProgressFn& progress, ReferenceRun* run) const {
  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  auto elapsed = [&] { return std::chrono::duration<double>(Clock::now() - t0).count(); };
  std::vector<Acc> acc(job.items);
  std::vector<char> open(job.items, 1);
  std::uint64_t paths = 0, rays = 0;
  std::string reason;
  const double target = stop.rel_error;
  const std::uint64_t cap = stop.samples > 0 ? stop.samples : std::numeric_limits<std::uint64_t>::max();
  std::uint64_t first = job.first_round;
  if (target > 0) first = std::max(first, stop.min_samples);
  first = std::min(first, cap);

  tbb::task_arena arena(settings.threads > 0 ? settings.threads : static_cast<int>(tbb::task_arena::automatic));
  std::mutex progress_mutex;
  double last_report = -1e9;
  std::atomic<std::uint64_t> paths_live{0};
  // Paths the stage is expected to take in all: this round's, then what the 1/sqrt(n) law
  // says the open items still need; the time left in a round is read off it.
  double planned_paths = 0;
  ReferenceProgress pr;
  pr.stage = job.stage;
  pr.items = job.items;

  auto global_rel = [&] {
    double num = 0, den = 0;
    for (const Acc& a : acc)
      for (int k = 0; k < 3; ++k) {
        const double e = a.se(k), m = a.mean(k);
        num += e * e;
        den += m * m;
      }
    return den > 0 ? std::sqrt(num / den) : (num > 0 ? std::numeric_limits<double>::infinity() : 0.0);
  };
  auto worst = [&] {
    if (job.global) return global_rel();
    double w = 0;
    for (std::size_t i = 0; i < acc.size(); ++i)
      if (acc[i].q != 0) w = std::max(w, acc[i].rel());
    return w;
  };

  // Samples an item with n samples at relative error `rel` still needs to reach the
  // target, by the 1/sqrt(n) law (infinite when there is no target or no estimate yet).
  auto still_needed = [&](std::uint64_t n, double rel) {
    if (!(target > 0) || !std::isfinite(rel)) return std::numeric_limits<double>::infinity();
    return std::max(0.0, double(n) * ((rel / target) * (rel / target) - 1));
  };
  // Each item's relative error after the last round (the image's one for every pixel).
  std::vector<double> rel(job.items, std::numeric_limits<double>::infinity());

  for (;;) {
    // How many new samples each open item takes this round: the first round's count,
    // then doubling, but no more than it still needs (plus 10%), never past the cap.
    std::vector<std::uint64_t> add(job.items, 0);
    for (std::size_t i = 0; i < job.items; ++i) {
      if (!open[i]) continue;
      const std::uint64_t n = acc[i].n;
      std::uint64_t want = n == 0 ? first : n;
      // (clamped before the conversion: a mean near 0 makes the need huge)
      if (n > 0 && target > 0 && std::isfinite(rel[i]))
        want = std::min<std::uint64_t>(
            want, static_cast<std::uint64_t>(
                      std::clamp(1.1 * still_needed(n, rel[i]) + 0.1 * double(n), double(first) / 4, 1e18)));
      add[i] = std::min(want, cap - n);
    }
    // Units of at most 64 samples of one item, in item order.
    struct Unit {
      std::size_t item;
      std::uint64_t begin, end;
      Acc acc;
      std::uint64_t rays = 0;
      bool done = false;
    };
    std::vector<Unit> units;
    for (std::size_t i = 0; i < job.items; ++i)
      for (std::uint64_t b = acc[i].n; b < acc[i].n + add[i]; b += 64)
        units.push_back({i, b, std::min(b + 64, acc[i].n + add[i]), {}, 0, false});
    if (units.empty()) break;
    {
      double this_round = 0;
      for (std::uint64_t n : add) this_round += double(n);
      planned_paths = std::max(planned_paths, double(paths) + this_round);
    }
    std::atomic<bool> halt{false};
    arena.execute([&] {
      tbb::parallel_for(std::size_t(0), units.size(), [&](std::size_t u) {
        if (halt.load(std::memory_order_relaxed)) return;
        if ((settings.cancel && settings.cancel->load()) || (stop.max_seconds > 0 && elapsed() > stop.max_seconds)) {
          halt.store(true);
          return;
        }
        Unit& un = units[u];
        double v[6];
        for (std::uint64_t s = un.begin; s < un.end; ++s) {
          for (double& x : v) x = 0;
          job.sample(un.item, s, v, un.rays);
          un.acc.add(v);
        }
        un.done = true;
        paths_live.fetch_add(un.end - un.begin, std::memory_order_relaxed);
        if (progress && progress_mutex.try_lock()) {
          const double now = elapsed();
          if (now - last_report >= 1.0) {
            last_report = now;
            pr.samples = paths_live.load();
            pr.elapsed_seconds = now;
            if (pr.samples > 0 && now > 0)
              pr.eta_seconds = std::max(0.0, planned_paths - double(pr.samples)) * now / double(pr.samples);
            progress(pr);
          }
          progress_mutex.unlock();
        }
      });
    });
    // Merge in unit order (deterministic); samples are independent and each marginally
    // uniform, so a round cut short by the time limit still leaves unbiased means.
    for (Unit& un : units) {
      if (!un.done) continue;
      acc[un.item].merge(un.acc);
      paths += un.end - un.begin;
      rays += un.rays;
    }
    if (halt.load()) {
      reason = (settings.cancel && settings.cancel->load()) ? "cancelled" : "time limit";
      break;
    }
    // Close the items that met their rule.
    bool any_open = false;
    const double g = job.global ? global_rel() : 0.0;
    std::uint64_t done_items = 0;
    double needed_paths = 0;
    for (std::size_t i = 0; i < job.items; ++i) {
      if (open[i]) {
        rel[i] = job.global ? g : acc[i].rel();
        const bool by_count = acc[i].n >= cap;
        const bool by_error = target > 0 && acc[i].n >= stop.min_samples && rel[i] <= target;
        if (by_count || by_error) {
          open[i] = 0;
          if (reason.empty() || reason == "samples") reason = by_error ? "rel-error" : "samples";
        } else {
          any_open = true;
          needed_paths += std::min(double(cap - acc[i].n), still_needed(acc[i].n, rel[i]));
        }
      }
      if (!open[i]) ++done_items;
    }
    pr.items_done = done_items;
    pr.samples = paths;
    pr.elapsed_seconds = elapsed();
    pr.worst_rel_error = worst();
    pr.eta_seconds = paths > 0 && any_open ? needed_paths * pr.elapsed_seconds / double(paths) : (any_open ? -1 : 0);
    planned_paths = double(paths) + needed_paths;
    if (stop.max_seconds > 0 && pr.eta_seconds > 0)
      pr.eta_seconds = std::min(pr.eta_seconds, std::max(0.0, stop.max_seconds - pr.elapsed_seconds));
    if (progress) progress(pr);
    if (!any_open) break;
  }
  if (run) {
    run->paths = paths;
    run->rays = rays;
    run->seconds = elapsed();
    run->worst_rel_error = worst();
    run->stop_reason = reason.empty() ? "samples" : reason;
  }
  return acc;
}

ReferenceTracer::ReferenceTracer(const meshing::Scene& scene, const meshing::Hierarchy& h)
    : impl_(std::make_unique<Impl>()) {
  Impl& I = *impl_;
  if (h.triangle_vertices.size() % 3 != 0 || h.triangle_vertices.size() / 3 != h.triangle_polygon.size())
    throw std::invalid_argument("reference: the triangle soup needs 3 vertices and one polygon per triangle");
  const std::size_t nt = h.triangle_polygon.size();
  if (nt == 0) throw std::invalid_argument("reference: the scene has no triangles");
  I.m2 = scene.meters_per_unit * scene.meters_per_unit;

  // Per polygon: its Newell normal, which orients its triangles' normals.
  std::vector<Vec3> newell(scene.polygons.size(), Vec3{0, 0, 0});
  for (std::size_t p = 0; p < scene.polygons.size(); ++p) {
    const auto& v = scene.polygons[p].vertices;
    for (std::size_t k = 0; k < v.size(); ++k) newell[p] += cross(v[k], v[(k + 1) % v.size()]);
  }
  Vec3 lo{1e300, 1e300, 1e300}, hi{-1e300, -1e300, -1e300};
  I.tris.reserve(nt);
  for (std::size_t t = 0; t < nt; ++t) {
    Tri tr;
    tr.a = h.triangle_vertices[3 * t];
    tr.b = h.triangle_vertices[3 * t + 1];
    tr.c = h.triangle_vertices[3 * t + 2];
    for (const Vec3* v : {&tr.a, &tr.b, &tr.c}) {
      if (!is_finite(*v)) throw std::invalid_argument("reference: a triangle has a non-finite vertex");
      lo = {std::min(lo.x, v->x), std::min(lo.y, v->y), std::min(lo.z, v->z)};
      hi = {std::max(hi.x, v->x), std::max(hi.y, v->y), std::max(hi.z, v->z)};
    }
    const int p = h.triangle_polygon[t];
    if (p < 0 || static_cast<std::size_t>(p) >= scene.polygons.size())
      throw std::invalid_argument("reference: triangle " + std::to_string(t) + " names polygon " + std::to_string(p));
    const meshing::Polygon& poly = scene.polygons[static_cast<std::size_t>(p)];
    if (poly.material < 0 || static_cast<std::size_t>(poly.material) >= scene.materials.size() || poly.surface < 0 ||
        static_cast<std::size_t>(poly.surface) >= scene.surfaces.size())
      throw std::invalid_argument("reference: polygon " + std::to_string(p) + " has a material or surface out of range");
    const meshing::Material& m = scene.materials[static_cast<std::size_t>(poly.material)];
    for (int c = 0; c < 3; ++c)
      if (!(m.rho[c] >= 0 && m.rho[c] < 1) || !(m.emission[c] >= 0) || !std::isfinite(m.emission[c]))
        throw std::invalid_argument("reference: material '" + m.name + "' needs rho in [0,1) and finite E >= 0");
    Vec3 g = cross(tr.b - tr.a, tr.c - tr.a);
    tr.area = 0.5 * length(g);
    const Vec3 ref = dot(newell[static_cast<std::size_t>(p)], newell[static_cast<std::size_t>(p)]) > 0
                         ? newell[static_cast<std::size_t>(p)]
                         : g;
    if (dot(g, ref) < 0) g = -g;
    tr.normal = tr.area > 0 ? normalized(g) : Vec3{0, 0, 0};
    tr.polygon = p;
    tr.surface = poly.surface;
    tr.material = poly.material;
    tr.rho = m.rho;
    tr.emission = m.emission;
    I.tris.push_back(tr);
  }
  // The origin offset: far above the float rounding of the BVH and of a ray origin
  // (16 ulps of the largest coordinate), and 1e-7 of the scene's extent: a gap of that
  // size between touching surfaces is all a ray can slip through.
  const double reach = std::max({std::abs(lo.x), std::abs(lo.y), std::abs(lo.z), std::abs(hi.x), std::abs(hi.y),
                                 std::abs(hi.z)});
  I.offset = std::max(1e-7 * length(hi - lo), 16 * double(std::numeric_limits<float>::epsilon()) * reach);

  // Emitters, chosen in proportion to A (E_r + E_g + E_b), uniform by area within each.
  double power = 0;
  for (std::size_t t = 0; t < nt; ++t) {
    const double w = I.tris[t].area * sum3(I.tris[t].emission);
    if (w > 0) {
      power += w;
      I.emitters.push_back(t);
      I.emitter_cdf.push_back(power);
    }
  }
  for (std::size_t t : I.emitters) I.tris[t].emitter_pdf_area = sum3(I.tris[t].emission) / power;

  for (const meshing::PointLight& L : scene.lights) {
    if (!is_finite(L.position) || !(L.power_W >= 0) || !std::isfinite(L.power_W))
      throw std::invalid_argument("reference: a point light needs a finite position and power >= 0");
    I.lights.push_back({L.position, L});
  }

  // Surfaces: their triangles by area, and the material means the report carries.
  const std::size_t ns = scene.surfaces.size();
  I.surface_tris.assign(ns, {});
  I.surface_cdf.assign(ns, {});
  I.surface_info.assign(ns, {});
  for (std::size_t t = 0; t < nt; ++t) {
    const Tri& tr = I.tris[t];
    if (!(tr.area > 0)) continue;
    const auto s = static_cast<std::size_t>(tr.surface);
    I.surface_tris[s].push_back(t);
    I.surface_cdf[s].push_back((I.surface_cdf[s].empty() ? 0.0 : I.surface_cdf[s].back()) + tr.area);
    I.surface_info[s].rho += tr.rho * tr.area;
    I.surface_info[s].emission += tr.emission * tr.area;
  }
  for (std::size_t s = 0; s < ns; ++s) {
    SurfaceReference& info = I.surface_info[s];
    info.name = scene.surfaces[s].name;
    const double a = I.surface_cdf[s].empty() ? 0.0 : I.surface_cdf[s].back();
    if (a > 0) {
      info.rho = info.rho / a;
      info.emission = info.emission / a;
    }
    info.area_m2 = a * I.m2;
  }

  I.device = rtcNewDevice(nullptr);
  if (!I.device) throw std::runtime_error("reference: rtcNewDevice failed");
  rtcSetDeviceErrorFunction(I.device, embree_error, &I.last_error);
  I.scene = rtcNewScene(I.device);
  rtcSetSceneFlags(I.scene, RTC_SCENE_FLAG_ROBUST);
  rtcSetSceneBuildQuality(I.scene, RTC_BUILD_QUALITY_HIGH);
  RTCGeometry geom = rtcNewGeometry(I.device, RTC_GEOMETRY_TYPE_TRIANGLE);
  auto* vb = static_cast<float*>(
      rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), 3 * nt));
  auto* ib = static_cast<unsigned*>(
      rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(unsigned), nt));
  if (!vb || !ib) {
    rtcReleaseGeometry(geom);
    throw std::runtime_error("reference: could not allocate the BVH buffers: " + I.last_error);
  }
  for (std::size_t k = 0; k < 3 * nt; ++k) {
    const Vec3& v = h.triangle_vertices[k];
    vb[3 * k] = static_cast<float>(v.x);
    vb[3 * k + 1] = static_cast<float>(v.y);
    vb[3 * k + 2] = static_cast<float>(v.z);
    ib[k] = static_cast<unsigned>(k);
  }
  rtcCommitGeometry(geom);
  rtcAttachGeometry(I.scene, geom);
  rtcReleaseGeometry(geom);
  rtcCommitScene(I.scene);
  if (rtcGetDeviceError(I.device) != RTC_ERROR_NONE || !I.last_error.empty())
    throw std::runtime_error("reference: building the BVH failed: " + I.last_error);
}

ReferenceTracer::~ReferenceTracer() = default;

std::vector<SurfaceReference> ReferenceTracer::surfaces(const ReferenceStop& stop, const ReferenceSettings& settings,
                                                        const ReferenceProgressFn& progress,
                                                        ReferenceRun* run) const {
  check_stop(stop, settings);
  const Impl& I = *impl_;
  const std::size_t ns = I.surface_info.size();
  // Per surface, a random shift of the R2 sequence (Roberts 2018): its points are
  // stratified over the surface's area and each is uniform on its own, so any subset of
  // them (a round cut short) still averages without bias.
  std::vector<std::array<double, 2>> shift(ns);
  for (std::size_t s = 0; s < ns; ++s) {
    Rng r(key(settings.seed, kStageShift, s, 0));
    shift[s] = {r.uniform(), r.uniform()};
  }
  Job job;
  job.stage = "surfaces";
  job.items = ns;
  job.sample = [&](std::size_t s, std::uint64_t j, double out[6], std::uint64_t& rays) {
    if (I.surface_tris[s].empty()) return;
    const double k = double(j + 1);
    double u1 = std::fmod(shift[s][0] + k * 0.7548776662466927, 1.0);
    const double u2 = std::fmod(shift[s][1] + k * 0.5698402909980532, 1.0);
    const Tri& t = I.tris[I.surface_tris[s][pick(I.surface_cdf[s], u1, u1)]];
    const Vec3 x = point_in(t, u1, u2);
    Rng rng(key(settings.seed, kStageSurfaces, s, j));
    const Rgb refl = max3(t.rho) > 0 ? t.rho * I.irradiance(x, t.normal, rng, rays, false) : Rgb{};
    const Rgb b = t.emission + refl;
    // The first triple is what the stopping rule judges.
    const Rgb& first = stop.reflected ? refl : b;
    const Rgb& second = stop.reflected ? b : refl;
    out[0] = first.r, out[1] = first.g, out[2] = first.b, out[3] = second.r, out[4] = second.g, out[5] = second.b;
  };
  // Surfaces with no area have nothing to sample.
  const std::vector<Acc> acc = I.run_rounds(job, stop, settings, progress, run);
  std::vector<SurfaceReference> out = I.surface_info;
  for (std::size_t s = 0; s < ns; ++s) {
    out[s].radiosity = acc[s].triple(stop.reflected ? 3 : 0);
    out[s].reflected = acc[s].triple(stop.reflected ? 0 : 3);
    if (I.surface_tris[s].empty()) out[s].radiosity.se = out[s].reflected.se = Rgb{};
  }
  return out;
}

std::vector<PointReference> ReferenceTracer::points(const std::vector<ProbePoint>& pts, const ReferenceStop& stop,
                                                    const ReferenceSettings& settings,
                                                    const ReferenceProgressFn& progress, ReferenceRun* run) const {
  check_stop(stop, settings);
  const Impl& I = *impl_;
  std::vector<ProbePoint> unit(pts.size());
  std::vector<long> on(pts.size(), -1);
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const Vec3& n = pts[i].normal;
    if (!is_finite(pts[i].position) || !is_finite(n) || !(dot(n, n) > 0))
      throw std::invalid_argument("reference: point " + std::to_string(i + 1) +
                                  " needs a finite position and a finite, non-zero normal");
    unit[i] = {pts[i].position, normalized(n)};
    on[i] = I.locate(unit[i]);
  }
  Job job;
  job.stage = "points";
  job.items = pts.size();
  job.sample = [&](std::size_t i, std::uint64_t j, double out[6], std::uint64_t& rays) {
    Rng rng(key(settings.seed, kStagePoints, i, j));
    const Rgb H = I.irradiance(unit[i].position, unit[i].normal, rng, rays, false);
    Rgb b{};
    if (on[i] >= 0) {
      const Tri& t = I.tris[static_cast<std::size_t>(on[i])];
      b = t.emission + t.rho * H;
    }
    out[0] = H.r, out[1] = H.g, out[2] = H.b, out[3] = b.r, out[4] = b.g, out[5] = b.b;
  };
  const std::vector<Acc> acc = I.run_rounds(job, stop, settings, progress, run);
  std::vector<PointReference> out(pts.size());
  for (std::size_t i = 0; i < pts.size(); ++i) {
    out[i].irradiance = acc[i].triple(0);
    out[i].radiosity = acc[i].triple(3);
    out[i].surface = on[i] >= 0 ? I.tris[static_cast<std::size_t>(on[i])].surface : -1;
  }
  return out;
}

ImageReference ReferenceTracer::image(const ImageOptions& o, const ReferenceStop& stop,
                                      const ReferenceSettings& settings, const ReferenceProgressFn& progress,
                                      ReferenceRun* run) const {
  check_stop(stop, settings);
  const Impl& I = *impl_;
  const meshing::Camera& c = o.camera;
  if (o.width < 1 || o.height < 1 || o.width > 16384 || o.height > 16384)
    throw std::invalid_argument("reference: image size must be 1..16384 pixels each way");
  const Vec3 fwd0 = c.look_at - c.eye;
  if (!is_finite(c.eye) || !is_finite(c.look_at) || !is_finite(c.up) || !(dot(fwd0, fwd0) > 0))
    throw std::invalid_argument("camera '" + c.name + "': eye and look_at must be distinct finite points");
  const Vec3 fwd = normalized(fwd0);
  const Vec3 side = cross(fwd, c.up);
  if (!(length(side) > 1e-9 * length(c.up)))
    throw std::invalid_argument("camera '" + c.name + "': up must not be parallel to the view");
  if (!(c.fov_deg > 0 && c.fov_deg < 180)) throw std::invalid_argument("camera '" + c.name + "': fov_deg must be in (0, 180)");
  const Vec3 right = normalized(side);
  const Vec3 up = cross(right, fwd);
  const double tv = std::tan(0.5 * c.fov_deg * kPi / 180);
  const double th = tv * double(o.width) / double(o.height);
  auto ray_dir = [&](double px, double py) {
    const double sx = (2 * px / o.width - 1) * th, sy = (1 - 2 * py / o.height) * tv;
    return normalized(fwd + right * sx + up * sy);
  };
  const std::size_t npx = static_cast<std::size_t>(o.width) * static_cast<std::size_t>(o.height);
  Job job;
  job.stage = "image";
  job.items = npx;
  job.global = true;
  job.first_round = 16;
  job.sample = [&](std::size_t p, std::uint64_t j, double out[6], std::uint64_t& rays) {
    Rng rng(key(settings.seed, kStageImage, p, j));
    const double jx = o.antialias ? rng.uniform() : 0.5, jy = o.antialias ? rng.uniform() : 0.5;
    const Vec3 w = ray_dir(double(p % std::size_t(o.width)) + jx, double(p / std::size_t(o.width)) + jy);
    ++rays;
    double t = 0;
    const long hit = I.intersect(c.eye, w, std::numeric_limits<float>::infinity(), t);
    if (hit < 0) return;
    const Tri& tr = I.tris[static_cast<std::size_t>(hit)];
    if (dot(tr.normal, w) >= 0) return;
    Rgb L = tr.emission / kPi;
    if (max3(tr.rho) > 0) L += tr.rho * I.irradiance(c.eye + w * t, tr.normal, rng, rays, false) / kPi;
    out[0] = L.r, out[1] = L.g, out[2] = L.b;
  };
  ReferenceStop st = stop;
  st.min_samples = std::min<std::uint64_t>(stop.min_samples, 16);
  const std::vector<Acc> acc = I.run_rounds(job, st, settings, progress, run);
  ImageReference img;
  img.width = o.width;
  img.height = o.height;
  img.rgb.resize(3 * npx);
  img.se.resize(3 * npx);
  img.coverage.assign(npx, 0);
  img.emitter.assign(npx, 0);
  std::uint64_t spp = std::numeric_limits<std::uint64_t>::max();
  for (std::size_t p = 0; p < npx; ++p) {
    for (int k = 0; k < 3; ++k) {
      img.rgb[3 * p + k] = static_cast<float>(acc[p].mean(k));
      const double e = acc[p].n > 1 ? acc[p].se(k) : 0.0;
      img.se[3 * p + k] = static_cast<float>(e);
    }
    spp = std::min(spp, acc[p].n);
    double t = 0;
    const Vec3 w = ray_dir(double(p % std::size_t(o.width)) + 0.5, double(p / std::size_t(o.width)) + 0.5);
    const long hit = I.intersect(c.eye, w, std::numeric_limits<float>::infinity(), t);
    img.coverage[p] = hit >= 0 && dot(I.tris[static_cast<std::size_t>(hit)].normal, w) < 0 ? 1 : 0;
    img.emitter[p] = img.coverage[p] && I.tris[static_cast<std::size_t>(hit)].emitter_pdf_area > 0 ? 1 : 0;
  }
  img.samples_per_pixel = npx ? spp : 0;
  return img;
}

RgbEstimate ReferenceTracer::direct_irradiance(const ProbePoint& point, std::uint64_t samples,
                                               std::uint64_t seed) const {
  if (!is_finite(point.position) || !is_finite(point.normal) || !(dot(point.normal, point.normal) > 0))
    throw std::invalid_argument("reference: the point needs a finite position and a non-zero normal");
  const Vec3 n = normalized(point.normal);
  Acc a;
  std::uint64_t rays = 0;
  for (std::uint64_t j = 0; j < samples; ++j) {
    Rng rng(key(seed, kStageDirect, 0, j));
    const Rgb H = impl_->irradiance(point.position, n, rng, rays, true);
    const double v[6] = {H.r, H.g, H.b, 0, 0, 0};
    a.add(v);
  }
  return a.triple(0);
}

}  // namespace rad::solver
