// Hemicube rows traced with Embree: one closest-hit ray through every pixel of the five
// faces, the pixel's exact delta form factor credited to the element it hits.
#include "hemicube.h"

#include <embree3/rtcore.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <map>
#include <atomic>
#include <limits>
#include <cmath>
#include <mutex>
#include <stdexcept>
#include <string>

#include "kernels.h"
#include "sampling.h"

namespace rad::solver::detail {

HemicubeDeltas hemicube_deltas(int res) {
  if (res < 2) throw std::invalid_argument("hemicube resolution must be >= 2");
  if (res % 2) ++res;  // the side faces are res x res/2 pixels
  HemicubeDeltas d;
  d.res = res;
  d.top.resize(static_cast<size_t>(res) * res);
  d.side.resize(static_cast<size_t>(res) * (res / 2));
  const double step = 2.0 / res;
  const Vec3 o{0, 0, 0}, up{0, 0, 1};
  double sum = 0;
  for (int iy = 0; iy < res; ++iy)
    for (int ix = 0; ix < res; ++ix) {
      const double x0 = -1 + ix * step, y0 = -1 + iy * step;
      const Vec3 px[4] = {{x0, y0, 1}, {x0 + step, y0, 1}, {x0 + step, y0 + step, 1},
                          {x0, y0 + step, 1}};
      sum += d.top[static_cast<size_t>(iy) * res + ix] = point_to_polygon(o, up, px, 4);
    }
  for (int iz = 0; iz < res / 2; ++iz)
    for (int ia = 0; ia < res; ++ia) {
      const double a0 = -1 + ia * step, z0 = iz * step;
      const Vec3 px[4] = {{1, a0, z0}, {1, a0 + step, z0}, {1, a0 + step, z0 + step},
                          {1, a0, z0 + step}};
      // Four sides share this table.
      const double f = point_to_polygon(o, up, px, 4);
      d.side[static_cast<size_t>(iz) * res + ia] = f;
      sum += 4 * f;
    }
  // The pixels tile the hemisphere's projection exactly, so sum is 1 to ~1e-12; the
  // rescale makes "the deltas sum to 1" hold to double rounding.
  for (double& v : d.top) v /= sum;
  for (double& v : d.side) v /= sum;
  return d;
}

namespace {

struct FilterContext {
  RTCIntersectContext embree;  // must stay the first member
  int polygon = -1;            // hits on this input polygon are ignored
  const int* tri_polygon = nullptr;
  const float* tri_normal = nullptr;   // 3 per triangle
  const uint8_t* tri_twin = nullptr;   // 1: a back-to-back coplanar twin exists
  const double* tri_offset = nullptr;  // n . x of each triangle's plane
  double n[3] = {0, 0, 0}, d = 0, offset_tolerance = 0;  // the shooter's plane
};

// Planes equal when normals agree to 1e-6 and offsets to 1e-7 of the scene's extent (a
// few float ulps of the BVH's coordinates; plates 1e-6 apart stay distinct): a polygon coplanar with the shooter (a floor split in two, the other
// side of a thin plate) meets its rays only at t = 0, where the hit is rounding.
constexpr double kCoplanarCos = 1.0 - 1e-6;

// A ray from a patch never sees its own (planar) polygon except at t ~ 0, where float
// rounding may report it: ignore those triangles outright rather than trusting an epsilon.
void own_polygon_filter(const RTCFilterFunctionNArguments* args) {
  const auto* ctx = reinterpret_cast<const FilterContext*>(args->context);
  if (!ctx || ctx->polygon < 0) return;
  for (unsigned i = 0; i < args->N; ++i) {
    if (args->valid[i] != -1) continue;
    const unsigned prim = RTCHitN_primID(args->hit, args->N, i);
    if (ctx->tri_polygon[prim] == ctx->polygon) {
      args->valid[i] = 0;
      continue;
    }
    {
      const float* tn = ctx->tri_normal + 3 * prim;
      const double c = tn[0] * ctx->n[0] + tn[1] * ctx->n[1] + tn[2] * ctx->n[2];
      if (std::abs(c) >= kCoplanarCos &&
          std::abs(ctx->tri_offset[prim] - (c > 0 ? ctx->d : -ctx->d)) <= ctx->offset_tolerance) {
        args->valid[i] = 0;
        continue;
      }
    }
    // The back of a surface that has a coincident back-to-back twin (the two sides of a
    // thin plate modelled as two polygons): the closest hit is then a tie between the two,
    // and the twin's front is the one that receives. Without a twin a back face blocks.
    if (ctx->tri_twin[prim]) {
      const float* n = ctx->tri_normal + 3 * prim;
      const float dx = RTCRayN_dir_x(args->ray, args->N, i), dy = RTCRayN_dir_y(args->ray, args->N, i),
                  dz = RTCRayN_dir_z(args->ray, args->N, i);
      if (n[0] * dx + n[1] * dy + n[2] * dz >= 0) args->valid[i] = 0;
    }
  }
}

void error_callback(void* user, RTCError code, const char* message) {
  *static_cast<std::string*>(user) = "Embree error " + std::to_string(static_cast<int>(code)) +
                                     ": " + (message ? message : "(no message)");
}

// Dense per-thread accumulator with a list of touched elements, so that a row costs
// O(hits), not O(elements), to collect.
struct Accumulator {
  std::vector<double> value;
  std::vector<int> touched;
  void add(int j, double w) {
    if (value[static_cast<size_t>(j)] == 0) touched.push_back(j);
    value[static_cast<size_t>(j)] += w;
  }
};

class HemicubeEngine final : public FormFactorEngine {
 public:
  HemicubeEngine(const meshing::Hierarchy& h, const FormFactorSettings& s)
      : h_(h), s_(s), vis_(h), deltas_(hemicube_deltas(s.hemicube_resolution)) {
    device_ = rtcNewDevice(nullptr);
    if (!device_) throw std::runtime_error("hemicube: rtcNewDevice failed");
    rtcSetDeviceErrorFunction(device_, error_callback, &error_);
    scene_ = rtcNewScene(device_);
    rtcSetSceneFlags(scene_, RTC_SCENE_FLAG_ROBUST);
    // Elements, fanned into triangles: the closest hit names the receiving element.
    size_t tris = 0;
    for (const auto& e : h.elements) tris += e.vertices.size() >= 3 ? e.vertices.size() - 2 : 0;
    if (tris > 0) {
      RTCGeometry g = rtcNewGeometry(device_, RTC_GEOMETRY_TYPE_TRIANGLE);
      auto* vb = static_cast<float*>(rtcSetNewGeometryBuffer(
          g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), h.vertices.size()));
      auto* ib = static_cast<unsigned*>(rtcSetNewGeometryBuffer(
          g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(unsigned), tris));
      if (!vb || !ib) {
        rtcReleaseGeometry(g);
        cleanup();
        throw std::runtime_error("hemicube: could not allocate the BVH: " + error_);
      }
      for (size_t k = 0; k < h.vertices.size(); ++k) {
        vb[3 * k] = static_cast<float>(h.vertices[k].x);
        vb[3 * k + 1] = static_cast<float>(h.vertices[k].y);
        vb[3 * k + 2] = static_cast<float>(h.vertices[k].z);
      }
      size_t t = 0;
      for (size_t j = 0; j < h.elements.size(); ++j) {
        const auto& v = h.elements[j].vertices;
        for (size_t k = 1; k + 1 < v.size(); ++k, ++t) {
          ib[3 * t] = static_cast<unsigned>(v[0]);
          ib[3 * t + 1] = static_cast<unsigned>(v[k]);
          ib[3 * t + 2] = static_cast<unsigned>(v[k + 1]);
          tri_element_.push_back(static_cast<int>(j));
          tri_polygon_.push_back(h.elements[j].polygon);
        }
      }
      mark_twins();
      rtcSetGeometryIntersectFilterFunction(g, own_polygon_filter);
      rtcCommitGeometry(g);
      rtcAttachGeometry(scene_, g);
      rtcReleaseGeometry(g);
    }
    rtcCommitScene(scene_);
    if (!error_.empty()) {
      cleanup();
      throw std::runtime_error("hemicube: building the BVH failed: " + error_);
    }
  }
  ~HemicubeEngine() override { cleanup(); }

  std::vector<FormFactorEntry> row(int patch) const override;
  uint64_t rays_cast() const override { return rays_.load(std::memory_order_relaxed); }
  const Visibility& visibility() const override { return vis_; }
  FormFactorMethod method() const override { return FormFactorMethod::hemicube; }

 private:
  void cleanup() {
    if (scene_) rtcReleaseScene(scene_);
    if (device_) rtcReleaseDevice(device_);
    scene_ = nullptr;
    device_ = nullptr;
  }
  // Flags the triangles of polygons that have a coplanar, opposite-facing polygon (planes
  // equal to 1e-7 of the scene's extent, found by hashing the quantised planes).
  void mark_twins() {
    const auto& H = h_;
    Vec3 lo{1e300, 1e300, 1e300}, hi{-1e300, -1e300, -1e300};
    for (const Vec3& v : H.vertices) {
      lo = {std::min(lo.x, v.x), std::min(lo.y, v.y), std::min(lo.z, v.z)};
      hi = {std::max(hi.x, v.x), std::max(hi.y, v.y), std::max(hi.z, v.z)};
    }
    const double q = 1e-7 * std::max(length(hi - lo), 1e-300);
    int polygons = 0;
    for (const auto& e : H.elements) polygons = std::max(polygons, e.polygon + 1);
    std::vector<int> seen(static_cast<size_t>(polygons), 0);
    std::map<std::array<long long, 4>, std::vector<int>> planes;
    std::vector<std::array<long long, 4>> key(static_cast<size_t>(polygons));
    auto quant = [&](const Vec3& n, double d) {
      return std::array<long long, 4>{std::llround(n.x * 1e6), std::llround(n.y * 1e6),
                                      std::llround(n.z * 1e6), std::llround(d / q)};
    };
    for (const auto& e : H.elements) {
      if (seen[static_cast<size_t>(e.polygon)]++) continue;
      const auto k = quant(e.normal, dot(e.normal, e.centroid));
      key[static_cast<size_t>(e.polygon)] = k;
      planes[k].push_back(e.polygon);
    }
    std::vector<uint8_t> twin(static_cast<size_t>(polygons), 0);
    for (int p = 0; p < polygons; ++p) {
      if (!seen[static_cast<size_t>(p)]) continue;
      auto k = key[static_cast<size_t>(p)];
      for (auto& c : k) c = -c;
      if (planes.count(k)) twin[static_cast<size_t>(p)] = 1;
    }
    offset_tolerance_ = q;
    tri_offset_.resize(tri_polygon_.size());
    for (size_t t = 0; t < tri_polygon_.size(); ++t) {
      const auto& e = H.elements[static_cast<size_t>(tri_element_[t])];
      tri_offset_[t] = dot(e.normal, e.centroid);
    }
    tri_twin_.resize(tri_polygon_.size());
    tri_normal_.resize(3 * tri_polygon_.size());
    for (size_t t = 0; t < tri_polygon_.size(); ++t) {
      tri_twin_[t] = twin[static_cast<size_t>(tri_polygon_[t])];
      const Vec3& n = H.elements[static_cast<size_t>(tri_element_[t])].normal;
      tri_normal_[3 * t] = static_cast<float>(n.x);
      tri_normal_[3 * t + 1] = static_cast<float>(n.y);
      tri_normal_[3 * t + 2] = static_cast<float>(n.z);
    }
  }

  // Traces one face of one placement, crediting weight * delta to the elements hit.
  void trace_face(int patch, int placement, int face, Accumulator& acc) const;

  const meshing::Hierarchy& h_;
  FormFactorSettings s_;
  Visibility vis_;
  HemicubeDeltas deltas_;
  RTCDevice device_ = nullptr;
  RTCScene scene_ = nullptr;
  std::string error_;
  std::vector<int> tri_element_, tri_polygon_;
  std::vector<uint8_t> tri_twin_;
  std::vector<double> tri_offset_;
  double offset_tolerance_ = 0;
  std::vector<float> tri_normal_;
  mutable std::atomic<uint64_t> rays_{0};
};

void HemicubeEngine::trace_face(int patch, int placement, int face, Accumulator& acc) const {
  const meshing::Patch& P = h_.patches[static_cast<size_t>(patch)];
  const meshing::Element& E = h_.elements[static_cast<size_t>(placement)];
  const double weight = E.area / P.area;
  const int res = deltas_.res;
  const uint64_t hash = hash3(s_.seed, static_cast<uint64_t>(patch), static_cast<uint64_t>(placement));
  // Frame: n the patch normal, (t, b) rotated about it by a random angle per placement so
  // that the pixel grid's aliasing does not line up with the scene's edges.
  const Vec3 n = normalized(P.normal);
  const Vec3 helper = std::abs(n.x) < 0.6 ? Vec3{1, 0, 0} : Vec3{0, 1, 0};
  const Vec3 t0 = normalized(cross(helper, n)), b0 = cross(n, t0);
  const double angle = 2 * M_PI * ((hash >> 11) * (1.0 / 9007199254740992.0));
  const Vec3 t = t0 * std::cos(angle) + b0 * std::sin(angle), b = cross(n, t);
  // face 0: top; 1..4: sides at +t, +b, -t, -b. Local (x, y, z) -> world.
  Vec3 fx, fy;  // the face's in-plane axes, and its centre direction fc
  Vec3 fc;
  switch (face) {
    case 0: fx = t, fy = b, fc = n; break;
    case 1: fc = t, fx = b; break;
    case 2: fc = b, fx = -t; break;
    case 3: fc = -t, fx = -b; break;
    default: fc = -b, fx = t; break;
  }
  const int rows = face == 0 ? res : res / 2;
  const double* delta = face == 0 ? deltas_.top.data() : deltas_.side.data();
  const double step = 2.0 / res;
  const Vec3 org = E.centroid;

  FilterContext ctx;
  rtcInitIntersectContext(&ctx.embree);
  ctx.embree.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
  ctx.polygon = P.polygon;
  ctx.tri_polygon = tri_polygon_.data();
  ctx.tri_normal = tri_normal_.data();
  ctx.tri_twin = tri_twin_.data();
  ctx.tri_offset = tri_offset_.data();
  ctx.n[0] = n.x;
  ctx.n[1] = n.y;
  ctx.n[2] = n.z;
  ctx.d = dot(n, P.centroid);
  ctx.offset_tolerance = offset_tolerance_;

  alignas(64) RTCRayHit16 rh;
  alignas(64) int valid[16];
  double lane_w[16];
  Vec3 lane_d[16];
  uint32_t jit = static_cast<uint32_t>(hash >> 32) ^ static_cast<uint32_t>(face * 0x9e3779b9u);
  for (int r = 0; r < rows; ++r) {
    for (int c0 = 0; c0 < res; c0 += 16) {
      for (int l = 0; l < 16; ++l) {
        const int c = c0 + l;
        if (c >= res) {
          valid[l] = 0;
          rh.ray.tnear[l] = 0;
          rh.ray.tfar[l] = -1;
          rh.ray.org_x[l] = rh.ray.org_y[l] = rh.ray.org_z[l] = 0;
          rh.ray.dir_x[l] = 1;
          rh.ray.dir_y[l] = rh.ray.dir_z[l] = 0;
          rh.ray.mask[l] = 0;
          rh.ray.time[l] = 0;
          rh.ray.flags[l] = 0;
          rh.ray.id[l] = 0;
          rh.hit.geomID[l] = RTC_INVALID_GEOMETRY_ID;
          continue;
        }
        double du = 0.5, dv = 0.5;
        if (s_.hemicube_jitter) {
          const uint32_t a = hash32(jit ^ static_cast<uint32_t>(r * res + c));
          du = (a + 0.5) * (1.0 / 4294967296.0);
          dv = (hash32(a) + 0.5) * (1.0 / 4294967296.0);
        }
        const double u = -1 + (c + du) * step;
        Vec3 d;
        if (face == 0) {
          const double v = -1 + (r + dv) * step;
          d = fc + fx * u + fy * v;
        } else {
          const double z = (r + dv) * step;
          d = fc + fx * u + n * z;
        }
        d = normalized(d);
        lane_d[l] = d;
        lane_w[l] = weight * delta[static_cast<size_t>(r) * res + c];
        valid[l] = -1;
        rh.ray.org_x[l] = static_cast<float>(org.x);
        rh.ray.org_y[l] = static_cast<float>(org.y);
        rh.ray.org_z[l] = static_cast<float>(org.z);
        rh.ray.dir_x[l] = static_cast<float>(d.x);
        rh.ray.dir_y[l] = static_cast<float>(d.y);
        rh.ray.dir_z[l] = static_cast<float>(d.z);
        rh.ray.tnear[l] = 0.0f;
        rh.ray.tfar[l] = std::numeric_limits<float>::infinity();
        rh.ray.mask[l] = 0xffffffffu;
        rh.ray.time[l] = 0;
        rh.ray.flags[l] = 0;
        rh.ray.id[l] = static_cast<unsigned>(l);
        rh.hit.geomID[l] = RTC_INVALID_GEOMETRY_ID;
      }
      rtcIntersect16(valid, scene_, &ctx.embree, &rh);
      for (int l = 0; l < 16; ++l) {
        if (!valid[l] || rh.hit.geomID[l] == RTC_INVALID_GEOMETRY_ID) continue;
        const int j = tri_element_[rh.hit.primID[l]];
        // Back face: the ray ends on the unlit side of a surface; absorbed, not received.
        if (dot(h_.elements[static_cast<size_t>(j)].normal, lane_d[l]) >= 0) continue;
        acc.add(j, lane_w[l]);
      }
    }
  }
  rays_.fetch_add(static_cast<uint64_t>(rows) * res, std::memory_order_relaxed);
}

std::vector<FormFactorEntry> HemicubeEngine::row(int patch) const {
  if (patch < 0 || patch >= static_cast<int>(h_.patches.size()))
    throw std::out_of_range("hemicube row: patch " + std::to_string(patch) + " out of range");
  const meshing::Patch& P = h_.patches[static_cast<size_t>(patch)];
  if (!(P.area > 0) || P.element_count <= 0) return {};
  const size_t n = h_.elements.size();
  tbb::enumerable_thread_specific<Accumulator> accs([n] {
    Accumulator a;
    a.value.assign(n, 0.0);
    return a;
  });
  const int tasks = P.element_count * 5;
  tbb::parallel_for(0, tasks, [&](int k) {
    trace_face(patch, P.first_element + k / 5, k % 5, accs.local());
  });
  // Merge into the first accumulator's storage.
  std::vector<double> total(n, 0.0);
  std::vector<int> touched;
  for (Accumulator& a : accs)
    for (int j : a.touched) {
      if (total[static_cast<size_t>(j)] == 0) touched.push_back(j);
      total[static_cast<size_t>(j)] += a.value[static_cast<size_t>(j)];
    }
  std::sort(touched.begin(), touched.end());
  std::vector<FormFactorEntry> out;
  out.reserve(touched.size());
  for (int j : touched) {
    const float v = static_cast<float>(total[static_cast<size_t>(j)]);
    if (v > 0) out.push_back({j, v});
  }
  return out;
}

}  // namespace

std::unique_ptr<FormFactorEngine> make_hemicube_engine(const meshing::Hierarchy& hierarchy,
                                                       const FormFactorSettings& settings) {
  return std::make_unique<HemicubeEngine>(hierarchy, settings);
}

}  // namespace rad::solver::detail
