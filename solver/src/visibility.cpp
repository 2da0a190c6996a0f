// Shadow rays against the scene's input triangles with Embree 3. Embree stays in this
// file: the public class only exposes doubles and counts.
#include <embree3/rtcore.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <limits>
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

// The context of a query whose segments start and end on surfaces: a hit on a triangle
// lying in the plane a segment starts or ends on -- that surface itself, or a coplanar
// neighbour the segment grazes -- is not an occluder. Embree hands the context pointer
// to the filter, so the extra fields ride behind the Embree struct.
struct PlaneFilterContext {
  RTCIntersectContext embree;  // must stay the first member
  int planes = 0;              // planes shared by every segment (start and/or end)
  double n[2][3];
  double d[2];
  double tolerance = 0;
  // Per segment, a start plane of its own (indexed by the ray's id; null: none), tested
  // besides the planes above: one batch then holds the segments of many pairs.
  const SurfacePlane* const* segment_planes = nullptr;
};

// "In the plane": the triangle's normal parallel to the plane's to 1e-6 in the cosine
// (1.4 mrad) and the hit point within the tolerance of it -- coplanar input polygons as a
// modeller or a mesher writes them, not a wall standing on the floor, whose foot also
// touches the floor's plane.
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

// The filter, set on the query's context only for the segments that can come within the
// tolerance of one of their planes inside their trimmed length (Impl::trace): for the
// others no hit can be in those planes, and Embree then calls nothing.
void plane_filter(const RTCFilterFunctionNArguments* args) {
  const auto* ctx = reinterpret_cast<const PlaneFilterContext*>(args->context);
  const unsigned N = args->N;
  for (unsigned i = 0; i < N; ++i) {
    if (args->valid[i] != -1) continue;
    // The hit point, from the ray as Embree traced it (tfar holds the hit's t), and the
    // triangle's (unnormalised) geometric normal.
    const double t = RTCRayN_tfar(args->ray, N, i);
    const double x = RTCRayN_org_x(args->ray, N, i) + t * double(RTCRayN_dir_x(args->ray, N, i));
    const double y = RTCRayN_org_y(args->ray, N, i) + t * double(RTCRayN_dir_y(args->ray, N, i));
    const double z = RTCRayN_org_z(args->ray, N, i) + t * double(RTCRayN_dir_z(args->ray, N, i));
    const double gx = RTCHitN_Ng_x(args->hit, N, i), gy = RTCHitN_Ng_y(args->hit, N, i),
                 gz = RTCHitN_Ng_z(args->hit, N, i);
    const double g2 = gx * gx + gy * gy + gz * gz;
    auto in_plane = [&](const double* n, double d) {
      const double c = n[0] * gx + n[1] * gy + n[2] * gz;
      return c * c >= kCoplanarCos * kCoplanarCos * g2 &&
             std::abs(n[0] * x + n[1] * y + n[2] * z - d) <= ctx->tolerance;
    };
    bool skip = false;
    for (int k = 0; k < ctx->planes && !skip; ++k) skip = in_plane(ctx->n[k], ctx->d[k]);
    if (!skip && ctx->segment_planes) {
      const SurfacePlane* sp = ctx->segment_planes[RTCRayN_id(args->ray, N, i)];
      double n[3], d;
      skip = sp && filter_plane(*sp, n, d) && in_plane(n, d);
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
  double tolerance = 0;  // how far from its plane a hit still counts as on it
  const float* vertices = nullptr;  // the BVH's vertex buffer (owned by the geometry)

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

  // One packet of up to N segments, first .. first + count - 1; returns the number
  // unoccluded. Lane i's ray id is its segment's index (for segment_planes).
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

  // Whether any of segments first .. first + count - 1 can pass within the tolerance of
  // one of its planes inside its trimmed length: its signed distance at either trimmed
  // end within the tolerance plus a margin for the float ray (t and the direction are
  // floats: ~1e-6 of the segment), or of opposite signs. A packet of segments that cannot
  // is traced without the filter: no hit of theirs can lie in those planes.
  bool near_planes(const Vec3* from, const Vec3* to, int first, int count,
                   const PlaneFilterContext& context) const {
    const double tol = 2 * tolerance;
    const SurfacePlane* last = nullptr;  // a pair's segments come together: its plane once
    double sn[3] = {0, 0, 0}, sd = 0;
    bool s_ok = false;
    for (int k = first; k < first + count; ++k) {
      const Vec3 a = from[k], d = to[k] - a;
      const double margin = tol + 1e-6 * (std::abs(d.x) + std::abs(d.y) + std::abs(d.z));
      auto near = [&](const double* n, double off) {
        const double s = n[0] * a.x + n[1] * a.y + n[2] * a.z - off;
        const double r = n[0] * d.x + n[1] * d.y + n[2] * d.z;
        const double s0 = s + kTrim * r, s1 = s + (1.0 - kTrim) * r;
        return (s0 > 0) != (s1 > 0) || std::min(std::abs(s0), std::abs(s1)) <= margin;
      };
      for (int q = 0; q < context.planes; ++q)
        if (near(context.n[q], context.d[q])) return true;
      if (context.segment_planes && context.segment_planes[k]) {
        if (context.segment_planes[k] != last) {
          last = context.segment_planes[k];
          s_ok = filter_plane(*last, sn, sd);
        }
        if (s_ok && near(sn, sd)) return true;
      }
    }
    return false;
  }

  // Traces count segments in packets of up to 16; returns the number unoccluded. Each
  // packet gets the plane filter only if one of its segments comes near its planes
  // (near_planes): 7% of the rays of the benchmark box and 25% of the office's do, and
  // three quarters of the packets (both scenes) go through Embree with no filter call.
  int trace(const Vec3* from, const Vec3* to, int count, PlaneFilterContext& context,
            uint8_t* out) const {
    this->count(static_cast<uint64_t>(count));
    rtcInitIntersectContext(&context.embree);
    // Incoherent traversal, although one batch holds neighbouring elements' rays to one
    // patch: measured 1.1x faster on the benchmark scene and 1.14x on the office bake
    // than the coherent packet traversal (Embree 3.13, AVX-512 machine).
    context.embree.flags = RTC_INTERSECT_CONTEXT_FLAG_INCOHERENT;
    context.tolerance = tolerance;
    const bool any_planes = context.planes > 0 || context.segment_planes;

    RTCScene scene = this->scene;
    int visible = 0;
    for (int start = 0; start < count;) {
      const int left = count - start;
      const int used = left <= 8 ? left : std::min(left, 16);
      context.embree.filter =
          any_planes && near_planes(from, to, start, used, context) ? plane_filter : nullptr;
      if (used <= 4) {
        visible += trace_packet<4, RTCRay4>(
            from, to, start, used, out, context,
            [scene](const int* v, RTCIntersectContext* c, RTCRay4* r) {
              rtcOccluded4(v, scene, c, r);
            });
      } else if (used <= 8) {
        visible += trace_packet<8, RTCRay8>(
            from, to, start, used, out, context,
            [scene](const int* v, RTCIntersectContext* c, RTCRay8* r) {
              rtcOccluded8(v, scene, c, r);
            });
      } else {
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

Visibility::Visibility(const meshing::Hierarchy& hierarchy) : Visibility(hierarchy.triangle_vertices) {}

Visibility::Visibility(const std::vector<Vec3>& triangle_vertices) : impl_(std::make_unique<Impl>()) {
  if (triangle_vertices.size() % 3 != 0)
    throw std::invalid_argument("Visibility: triangle_vertices must hold 3 vertices per triangle");
  // This Embree is built on TBB: the BVH build runs in the caller's task arena.
  impl_->device = rtcNewDevice(nullptr);
  if (!impl_->device) throw std::runtime_error("Visibility: rtcNewDevice failed");
  rtcSetDeviceErrorFunction(impl_->device, error_callback, &impl_->last_error);

  impl_->scene = rtcNewScene(impl_->device);
  // The plane filter is set per query, on the context (only where a segment needs it).
  rtcSetSceneFlags(impl_->scene, RTC_SCENE_FLAG_ROBUST | RTC_SCENE_FLAG_CONTEXT_FILTER_FUNCTION);
  rtcSetSceneBuildQuality(impl_->scene, RTC_BUILD_QUALITY_HIGH);

  const size_t triangles = triangle_vertices.size() / 3;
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
    Vec3 lo{1e300, 1e300, 1e300}, hi{-1e300, -1e300, -1e300};
    for (size_t k = 0; k < 3 * triangles; ++k) {
      const Vec3& v = triangle_vertices[k];
      vertices[3 * k + 0] = static_cast<float>(v.x);
      vertices[3 * k + 1] = static_cast<float>(v.y);
      vertices[3 * k + 2] = static_cast<float>(v.z);
      indices[k] = static_cast<unsigned>(k);
      lo = {std::min(lo.x, v.x), std::min(lo.y, v.y), std::min(lo.z, v.z)};
      hi = {std::max(hi.x, v.x), std::max(hi.y, v.y), std::max(hi.z, v.z)};
    }
    // On a plane: within 1e-6 of the scene's extent (coplanar polygons as written, not
    // surfaces that merely nearly touch) plus the float rounding of the BVH's vertices
    // and of the traced ray (4 ulps of the largest coordinate), which dominates only in a
    // scene far from its origin.
    const double reach = std::max({std::abs(lo.x), std::abs(lo.y), std::abs(lo.z), std::abs(hi.x),
                                   std::abs(hi.y), std::abs(hi.z)});
    impl_->tolerance = 1e-6 * length(hi - lo) + 4 * std::numeric_limits<float>::epsilon() * reach;
    impl_->vertices = vertices;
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
  // No planes: no filter (rtcInitIntersectContext leaves the context's filter null).
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  rtcOccluded1(impl_->scene, &context, &ray);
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

namespace {

struct BoxQuery {
  const float* vertices;  // the BVH's own vertex buffer (3 floats per vertex, 3 per triangle)
  double lo[3], hi[3];
  std::vector<int>* out;
};

bool box_query(RTCPointQueryFunctionArguments* args) {
  const auto* q = static_cast<const BoxQuery*>(args->userPtr);
  const float* v = q->vertices + 9 * static_cast<size_t>(args->primID);
  for (int a = 0; a < 3; ++a) {
    const double mn = std::min({double(v[a]), double(v[3 + a]), double(v[6 + a])});
    const double mx = std::max({double(v[a]), double(v[3 + a]), double(v[6 + a])});
    if (mn > q->hi[a] || mx < q->lo[a]) return false;
  }
  q->out->push_back(static_cast<int>(args->primID));
  return false;  // the query's radius is unchanged
}

}  // namespace

void Visibility::triangles_in_box(const Vec3& lo, const Vec3& hi, std::vector<int>& out) const {
  if (!impl_->vertices) return;
  // The point query visits every primitive whose bounds meet a sphere: the box's
  // circumscribed one; the callback keeps those whose own box meets the query box.
  const double pad = 2 * impl_->tolerance;
  BoxQuery q{impl_->vertices, {lo.x - pad, lo.y - pad, lo.z - pad}, {hi.x + pad, hi.y + pad, hi.z + pad}, &out};
  const Vec3 c = (lo + hi) * 0.5;
  RTCPointQuery query;
  query.x = static_cast<float>(c.x);
  query.y = static_cast<float>(c.y);
  query.z = static_cast<float>(c.z);
  query.time = 0.0f;
  // Widened by a relative ulp margin: the sphere is in float.
  const double r = 0.5 * length(hi - lo) + pad;
  query.radius = static_cast<float>(r * (1 + 1e-6) + 1e-6 * length(c));
  RTCPointQueryContext context;
  rtcInitPointQueryContext(&context);
  rtcPointQuery(impl_->scene, &query, &context, box_query, &q);
}

void Visibility::triangle(int index, Vec3 out[3]) const {
  for (int k = 0; k < 3; ++k) {
    const float* v = impl_->vertices + 3 * (3 * static_cast<size_t>(index) + static_cast<size_t>(k));
    out[k] = {v[0], v[1], v[2]};
  }
}

double Visibility::plane_tolerance() const { return impl_->tolerance; }

uint64_t Visibility::rays_cast() const {
  uint64_t total = 0;
  for (const auto& c : impl_->counters) total += c.n.load(std::memory_order_relaxed);
  return total;
}

}  // namespace rad::solver
