// Shadow rays against the scene's input triangles with Embree 3. Embree stays in this
// file: the public class only exposes doubles and counts.
#include <embree3/rtcore.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "rad/solver/form_factor.h"

namespace rad::solver {
namespace {

// Both ends of a segment lie on surfaces (an element and a patch, or a centroid and a
// light), so the segment is trimmed by this fraction of its length at each end to step
// over the surfaces it starts and ends on. Relative rather than absolute so that it
// behaves the same in any scene unit. 1e-4 is far above the float rounding of the BVH's
// vertices (~6e-8 of the coordinates) even for rays 1e-3 rad from grazing (which carry
// cos ~ 1e-3 of weight anyway), yet small enough that only an occluder within 1e-4 of
// the segment length of either end (a contact gap, e.g. an object standing on a floor)
// is missed.
constexpr double kTrim = 1e-4;

// Ray counting from many threads: one relaxed atomic per thread slot, each on its own
// cache line, so counting costs nothing measurable even at 10^8 rays/s.
constexpr int kCounterSlots = 64;
struct alignas(64) CounterSlot {
  std::atomic<uint64_t> n{0};
};

int thread_slot() {
  static std::atomic<int> next{0};
  thread_local const int slot = next.fetch_add(1, std::memory_order_relaxed) % kCounterSlots;
  return slot;
}

void error_callback(void* user, RTCError code, const char* message) {
  auto* last = static_cast<std::string*>(user);
  *last = "Embree error " + std::to_string(static_cast<int>(code)) + ": " +
          (message ? message : "(no message)");
}

// Fills lane `i` of an Embree SoA packet (RTCRay4/8/16 share the layout) with segment a->b.
// Returns false for a zero-length segment, which is visible by definition.
// The direction is b - a itself, unnormalised: t is then the fraction of the segment and
// the relative trim needs no length (no sqrt or division per ray).
template <class Packet>
bool set_lane(Packet& ray, int i, const Vec3& a, const Vec3& b, unsigned id) {
  const Vec3 d = b - a;
  const double len2 = dot(d, d);
  if (!(len2 > 0) || !std::isfinite(len2)) return false;
  ray.org_x[i] = static_cast<float>(a.x);
  ray.org_y[i] = static_cast<float>(a.y);
  ray.org_z[i] = static_cast<float>(a.z);
  ray.dir_x[i] = static_cast<float>(d.x);
  ray.dir_y[i] = static_cast<float>(d.y);
  ray.dir_z[i] = static_cast<float>(d.z);
  ray.tnear[i] = static_cast<float>(kTrim);
  ray.tfar[i] = static_cast<float>(1.0 - kTrim);
  ray.time[i] = 0.0f;
  ray.mask[i] = 0xffffffffu;
  ray.id[i] = id;
  ray.flags[i] = 0;
  return true;
}

// Per-triangle plane, in double from the input vertices, for the coplanarity filter.
struct TrianglePlane {
  double nx, ny, nz, d;  // unit normal (zero for a degenerate triangle), offset n.x = d
};

// The context of a query that ignores triangles in up to two planes. Embree hands the
// context pointer to the filter, so the extra fields ride behind the Embree struct.
struct PlaneFilterContext {
  RTCIntersectContext embree;  // must stay the first member
  int planes = 0;              // 0: plain query, the filter accepts every hit
  double n[2][3];
  double d[2];
  double offset_tolerance = 0;
  const TrianglePlane* triangles = nullptr;
  // Per segment, a start plane of its own (indexed by the ray's id; null: none), tested
  // besides the planes above: one batch then holds the segments of many pairs. Read only
  // on a hit, which is far rarer than a ray.
  const SurfacePlane* const* segment_planes = nullptr;
};

// Two planes are "the same" when their normals agree to 1e-6 (1.4 mrad) and offsets to
// offset_tolerance (1e-6 of the scene's extent): coplanar input polygons, as a modeller
// or a mesher produces them, not surfaces that merely nearly touch.
constexpr double kCoplanarCos = 1.0 - 1e-6;

// Unit normal and offset of a surface plane for the filter; false when it has no normal.
bool filter_plane(const SurfacePlane& sp, double* n, double& d) {
  const double len2 = dot(sp.normal, sp.normal);
  const Vec3 u = std::abs(len2 - 1.0) < 1e-12 ? sp.normal : normalized(sp.normal);
  if (!(dot(u, u) > 0.5)) return false;
  n[0] = u.x;
  n[1] = u.y;
  n[2] = u.z;
  d = dot(u, sp.point);
  return true;
}

bool same_plane(const TrianglePlane& t, const double* n, double d, double tolerance) {
  const double c = t.nx * n[0] + t.ny * n[1] + t.nz * n[2];
  return std::abs(c) >= kCoplanarCos && std::abs(t.d - (c > 0 ? d : -d)) <= tolerance;
}

void coplanar_filter(const RTCFilterFunctionNArguments* args) {
  const auto* ctx = reinterpret_cast<const PlaneFilterContext*>(args->context);
  if (!ctx || (ctx->planes == 0 && !ctx->segment_planes)) return;
  for (unsigned i = 0; i < args->N; ++i) {
    if (args->valid[i] != -1) continue;
    const unsigned prim = RTCHitN_primID(args->hit, args->N, i);
    const TrianglePlane& t = ctx->triangles[prim];
    // A segment meets the plane it starts or ends on only there: not an occluder.
    bool skip = false;
    for (int k = 0; k < ctx->planes && !skip; ++k)
      skip = same_plane(t, ctx->n[k], ctx->d[k], ctx->offset_tolerance);
    if (!skip && ctx->segment_planes) {
      const SurfacePlane* sp = ctx->segment_planes[RTCRayN_id(args->ray, args->N, i)];
      double n[3], d;
      skip = sp && filter_plane(*sp, n, d) && same_plane(t, n, d, ctx->offset_tolerance);
    }
    if (skip) args->valid[i] = 0;
  }
}

}  // namespace

struct Visibility::Impl {
  RTCDevice device = nullptr;
  RTCScene scene = nullptr;
  std::string last_error;
  mutable std::array<CounterSlot, kCounterSlots> counters;
  std::vector<TrianglePlane> planes;
  double offset_tolerance = 0;

  Impl() = default;
  Impl(const Impl&) = delete;
  Impl& operator=(const Impl&) = delete;
  // Owns the Embree handles, so that a constructor that throws half-way leaks nothing.
  ~Impl() {
    if (scene) rtcReleaseScene(scene);
    if (device) rtcReleaseDevice(device);
  }

  void count(uint64_t n) const {
    counters[static_cast<size_t>(thread_slot())].n.fetch_add(n, std::memory_order_relaxed);
  }

  // One packet of up to N segments; returns the number unoccluded.
  // Lane i is segment first + i; its ray id is that index (for segment_planes).
  template <int N, class Packet, class Fn>
  int trace_packet(const Vec3* from, const Vec3* to, int first, int count, uint8_t* out,
                   PlaneFilterContext& context, Fn occluded) const {
    alignas(64) Packet ray;
    alignas(64) int valid[N];
    for (int i = 0; i < N; ++i) {
      const int k = first + i;
      valid[i] = (i < count && set_lane(ray, i, from[k], to[k], static_cast<unsigned>(k))) ? -1 : 0;
      if (!valid[i]) {  // inactive lanes must still hold sane values for some ISAs
        ray.org_x[i] = ray.org_y[i] = ray.org_z[i] = 0.0f;
        ray.dir_x[i] = 1.0f;
        ray.dir_y[i] = ray.dir_z[i] = 0.0f;
        ray.tnear[i] = 0.0f;
        ray.tfar[i] = -1.0f;
        ray.time[i] = 0.0f;
        ray.mask[i] = 0;
        ray.id[i] = 0;
        ray.flags[i] = 0;
      }
    }
    occluded(valid, &context.embree, &ray);
    int visible = 0;
    for (int i = 0; i < count; ++i) {
      // Embree sets tfar to -inf on a hit; a degenerate (invalid) lane counts as visible.
      const bool vis = !valid[i] || ray.tfar[i] >= 0.0f;
      visible += vis;
      if (out) out[first + i] = vis;
    }
    return visible;
  }

  // Traces count segments in packets of up to 16; returns the number unoccluded.
  int trace(const Vec3* from, const Vec3* to, int count, PlaneFilterContext& context,
            uint8_t* out) const {
    this->count(static_cast<uint64_t>(count));
    rtcInitIntersectContext(&context.embree);
    // Incoherent traversal, although one batch holds neighbouring elements' rays to one
    // patch: measured 1.1x faster on the benchmark scene and 1.14x on the office bake
    // than the coherent packet traversal (Embree 3.13, AVX-512 machine).
    context.embree.flags = RTC_INTERSECT_CONTEXT_FLAG_INCOHERENT;
    context.triangles = planes.data();
    context.offset_tolerance = offset_tolerance;

    RTCScene scene = this->scene;
    int visible = 0;
    for (int start = 0; start < count;) {
      const int left = count - start;
      int used;
      if (left <= 4) {
        used = left;
        visible += trace_packet<4, RTCRay4>(
            from, to, start, used, out, context,
            [scene](const int* v, RTCIntersectContext* c, RTCRay4* r) {
              rtcOccluded4(v, scene, c, r);
            });
      } else if (left <= 8) {
        used = left;
        visible += trace_packet<8, RTCRay8>(
            from, to, start, used, out, context,
            [scene](const int* v, RTCIntersectContext* c, RTCRay8* r) {
              rtcOccluded8(v, scene, c, r);
            });
      } else {
        used = std::min(left, 16);
        visible += trace_packet<16, RTCRay16>(
            from, to, start, used, out, context,
            [scene](const int* v, RTCIntersectContext* c, RTCRay16* r) {
              rtcOccluded16(v, scene, c, r);
            });
      }
      start += used;
    }
    return visible;
  }
};

Visibility::Visibility(const meshing::Hierarchy& hierarchy) : impl_(std::make_unique<Impl>()) {
  if (hierarchy.triangle_vertices.size() % 3 != 0)
    throw std::invalid_argument("Visibility: triangle_vertices must hold 3 vertices per triangle");
  // This Embree is built on TBB: the BVH build runs in the caller's task arena.
  impl_->device = rtcNewDevice(nullptr);
  if (!impl_->device) throw std::runtime_error("Visibility: rtcNewDevice failed");
  rtcSetDeviceErrorFunction(impl_->device, error_callback, &impl_->last_error);

  impl_->scene = rtcNewScene(impl_->device);
  rtcSetSceneFlags(impl_->scene, RTC_SCENE_FLAG_ROBUST);
  rtcSetSceneBuildQuality(impl_->scene, RTC_BUILD_QUALITY_HIGH);

  const size_t triangles = hierarchy.triangle_vertices.size() / 3;
  if (triangles > 0) {
    RTCGeometry geom = rtcNewGeometry(impl_->device, RTC_GEOMETRY_TYPE_TRIANGLE);
    rtcSetGeometryBuildQuality(geom, RTC_BUILD_QUALITY_HIGH);
    auto* vertices = static_cast<float*>(rtcSetNewGeometryBuffer(
        geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), 3 * triangles));
    auto* indices = static_cast<unsigned*>(rtcSetNewGeometryBuffer(
        geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(unsigned), triangles));
    if (!vertices || !indices) {
      rtcReleaseGeometry(geom);
      throw std::runtime_error("Visibility: could not allocate the BVH buffers: " +
                               impl_->last_error);
    }
    impl_->planes.resize(triangles);
    Vec3 lo{1e300, 1e300, 1e300}, hi{-1e300, -1e300, -1e300};
    for (size_t k = 0; k < 3 * triangles; ++k) {
      const Vec3& v = hierarchy.triangle_vertices[k];
      vertices[3 * k + 0] = static_cast<float>(v.x);
      vertices[3 * k + 1] = static_cast<float>(v.y);
      vertices[3 * k + 2] = static_cast<float>(v.z);
      indices[k] = static_cast<unsigned>(k);
      lo = {std::min(lo.x, v.x), std::min(lo.y, v.y), std::min(lo.z, v.z)};
      hi = {std::max(hi.x, v.x), std::max(hi.y, v.y), std::max(hi.z, v.z)};
    }
    for (size_t t = 0; t < triangles; ++t) {
      const Vec3* v = &hierarchy.triangle_vertices[3 * t];
      const Vec3 n = normalized(cross(v[1] - v[0], v[2] - v[0]));
      impl_->planes[t] = {n.x, n.y, n.z, dot(n, v[0])};
    }
    impl_->offset_tolerance = 1e-6 * length(hi - lo);
    rtcSetGeometryOccludedFilterFunction(geom, coplanar_filter);
    rtcCommitGeometry(geom);
    rtcAttachGeometry(impl_->scene, geom);
    rtcReleaseGeometry(geom);
  }
  rtcCommitScene(impl_->scene);
  if (rtcGetDeviceError(impl_->device) != RTC_ERROR_NONE || !impl_->last_error.empty())
    throw std::runtime_error("Visibility: building the BVH failed: " + impl_->last_error);
}

Visibility::~Visibility() = default;

bool Visibility::visible(const Vec3& a, const Vec3& b) const {
  impl_->count(1);
  const Vec3 d = b - a;
  const double len = length(d);
  if (!(len > 0) || !std::isfinite(len)) return true;
  const Vec3 dir = d / len;
  RTCRay ray;
  ray.org_x = static_cast<float>(a.x);
  ray.org_y = static_cast<float>(a.y);
  ray.org_z = static_cast<float>(a.z);
  ray.dir_x = static_cast<float>(dir.x);
  ray.dir_y = static_cast<float>(dir.y);
  ray.dir_z = static_cast<float>(dir.z);
  // Normalised direction: t is then a distance, and the trim is a fraction of |b - a|.
  ray.tnear = static_cast<float>(kTrim * len);
  ray.tfar = static_cast<float>((1.0 - kTrim) * len);
  ray.time = 0.0f;
  ray.mask = 0xffffffffu;
  ray.id = 0;
  ray.flags = 0;
  // The geometry's filter reads its context as a PlaneFilterContext: pass one with no
  // planes rather than a bare RTCIntersectContext.
  PlaneFilterContext context;
  rtcInitIntersectContext(&context.embree);
  rtcOccluded1(impl_->scene, &context.embree, &ray);
  return ray.tfar >= 0.0f;
}

int Visibility::count_visible(const Vec3* from, const Vec3* to, int count, uint8_t* out) const {
  return count_visible_between(from, to, count, nullptr, nullptr, out);
}

int Visibility::count_visible_between(const Vec3* from, const Vec3* to, int count,
                                      const SurfacePlane* from_plane,
                                      const SurfacePlane* to_plane, uint8_t* out) const {
  if (count <= 0) return 0;
  PlaneFilterContext context;
  for (const SurfacePlane* sp : {from_plane, to_plane}) {
    if (sp && filter_plane(*sp, context.n[context.planes], context.d[context.planes]))
      ++context.planes;
  }
  return impl_->trace(from, to, count, context, out);
}

int Visibility::count_visible_batch(const Vec3* from, const Vec3* to, int count,
                                    const SurfacePlane* const* from_planes,
                                    const SurfacePlane* to_plane, uint8_t* out) const {
  if (count <= 0) return 0;
  PlaneFilterContext context;
  if (to_plane && filter_plane(*to_plane, context.n[0], context.d[0])) context.planes = 1;
  context.segment_planes = from_planes;
  return impl_->trace(from, to, count, context, out);
}

uint64_t Visibility::rays_cast() const {
  uint64_t total = 0;
  for (const auto& c : impl_->counters) total += c.n.load(std::memory_order_relaxed);
  return total;
}

}  // namespace rad::solver
