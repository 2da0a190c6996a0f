// Headless rendering by ray casting (rad/render/trace.h).
//
// One Embree BVH over every cell's display triangles (io::cell_triangles), primID ->
// triangle -> cell. A primary ray per sub-sample through a pinhole camera built exactly as
// VTK builds io::render's (vtkCamera with OrthogonalizeViewUp, a vertical view angle,
// aspect = width / height, GL pixel centres); the nearest hit of either face (VTK draws
// both, unlit) takes the linear interpolation of the triangle's three vertex radiances
// at Embree's barycentrics -- displayed_radiosity of the hit's own cell, without finding
// the triangle again -- so no value crosses an edge.
#include "rad/render/trace.h"

#include <embree3/rtcore.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace rad::render {
namespace {

using meshing::Rgb;
using meshing::Vec3;

constexpr double kPi = 3.14159265358979323846;
constexpr int kMaxImageSide = 16384;  // as io::render
constexpr int kMaxSamplesPerAxis = 16;


void check_inputs(const io::BakedSolution& s, const io::RenderOptions& o, int samples,
                  int threads) {
  const int w = o.width, h = o.height;
  if (w < 1 || h < 1 || w > kMaxImageSide || h > kMaxImageSide)
    throw std::runtime_error("trace_render: image size " + std::to_string(w) + "x" +
                             std::to_string(h) + " is outside 1.." + std::to_string(kMaxImageSide));
  if (samples < 1 || samples > kMaxSamplesPerAxis)
    throw std::runtime_error("trace_render: samples_per_axis " + std::to_string(samples) +
                             " is outside 1.." + std::to_string(kMaxSamplesPerAxis));
  if (threads < 0)
    throw std::runtime_error("trace_render: threads " + std::to_string(threads) +
                             " must be 0 (all cores) or more");
  io::check_camera(o.camera);  // the same refusals as the VTK render
  if (s.point_radiosity.size() != s.points.size())
    throw std::runtime_error("trace_render: point_radiosity does not match points");
  for (std::size_t c = 0; c < s.cells.size(); ++c)
    for (int v : s.cells[c])
      if (v < 0 || static_cast<std::size_t>(v) >= s.points.size())
        throw std::runtime_error("trace_render: cell " + std::to_string(c) + " refers to point " +
                                 std::to_string(v) + " of " + std::to_string(s.points.size()));
}

// vtkCamera's frame: view direction d, sideways = normalize(d x up) (VTK's
// cross(viewUp, viewPlaneNormal) with the plane normal -d), up orthogonalised = sideways x d
// (OrthogonalizeViewUp), and the projection's half extents tan(fov/2) (vertical) and
// aspect x that (horizontal).
struct PinholeCamera {
  Vec3 eye, forward, right, up;
  double half_h = 0, half_w = 0;
  int width = 0, height = 0;

  PinholeCamera(const meshing::Camera& c, int w, int h, const Vec3& origin)
      : eye(c.eye - origin), width(w), height(h) {
    forward = normalized(c.look_at - c.eye);
    right = normalized(cross(forward, c.up));
    up = cross(right, forward);
    half_h = std::tan(0.5 * c.fov_deg * kPi / 180);
    half_w = half_h * static_cast<double>(w) / static_cast<double>(h);
  }
  // Direction through image position (px, py) in pixels, (0, 0) the top-left corner of the
  // picture, (w, h) the bottom-right: GL's window x = px, window y = h - py.
  Vec3 direction(double px, double py) const {
    const double ndc_x = 2 * px / width - 1;
    const double ndc_y = 1 - 2 * py / height;
    return forward + right * (ndc_x * half_w) + up * (ndc_y * half_h);
  }
};

struct Triangle {
  int cell;
  std::array<Rgb, 3> radiance;  // L = B / pi at its corners
  std::array<int, 3> corners;   // indices into the solution's points
};

class Tracer {
 public:
  explicit Tracer(const io::BakedSolution& s) {
    // Coordinates relative to the box centre: Embree traces in float, and a room far from
    // the origin would otherwise lose its low bits.
    if (!s.points.empty()) {
      Vec3 lo = s.points.front(), hi = lo;
      for (const Vec3& p : s.points) {
        lo = {std::min(lo.x, p.x), std::min(lo.y, p.y), std::min(lo.z, p.z)};
        hi = {std::max(hi.x, p.x), std::max(hi.y, p.y), std::max(hi.z, p.z)};
      }
      origin_ = (lo + hi) * 0.5;
    }
    std::vector<std::array<int, 3>> corners;
    for (std::size_t c = 0; c < s.cells.size(); ++c)
      for (const auto& t : io::cell_triangles(s, c)) {
        corners.push_back(t);
        Triangle tri{static_cast<int>(c), {}, t};
        for (int k = 0; k < 3; ++k)
          tri.radiance[static_cast<std::size_t>(k)] =
              s.point_radiosity[static_cast<std::size_t>(t[static_cast<std::size_t>(k)])] / kPi;
        triangles_.push_back(tri);
      }

    device_ = rtcNewDevice(nullptr);
    if (!device_) throw std::runtime_error("trace_render: rtcNewDevice failed");
    rtcSetDeviceErrorFunction(device_, &Tracer::on_error, &error_);
    scene_ = rtcNewScene(device_);
    // Robust: watertight edges, so a ray through a shared edge or a T-junction's corner
    // hits one of the triangles there (as the rasteriser's fill rule covers every pixel).
    rtcSetSceneFlags(scene_, RTC_SCENE_FLAG_ROBUST);
    rtcSetSceneBuildQuality(scene_, RTC_BUILD_QUALITY_HIGH);
    if (!triangles_.empty()) {
      RTCGeometry geom = rtcNewGeometry(device_, RTC_GEOMETRY_TYPE_TRIANGLE);
      auto* vertices = static_cast<float*>(rtcSetNewGeometryBuffer(
          geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), s.points.size()));
      auto* indices = static_cast<unsigned*>(rtcSetNewGeometryBuffer(
          geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(unsigned), corners.size()));
      if (!vertices || !indices) {
        rtcReleaseGeometry(geom);
        fail("cannot allocate the geometry");
      }
      for (std::size_t i = 0; i < s.points.size(); ++i) {
        const Vec3 p = s.points[i] - origin_;
        vertices[3 * i] = static_cast<float>(p.x);
        vertices[3 * i + 1] = static_cast<float>(p.y);
        vertices[3 * i + 2] = static_cast<float>(p.z);
      }
      for (std::size_t i = 0; i < corners.size(); ++i)
        for (std::size_t k = 0; k < 3; ++k) indices[3 * i + k] = static_cast<unsigned>(corners[i][k]);
      rtcCommitGeometry(geom);
      rtcAttachGeometry(scene_, geom);
      rtcReleaseGeometry(geom);
    }
    rtcCommitScene(scene_);
    if (error_ != RTC_ERROR_NONE) fail("Embree could not build the scene");
  }
  ~Tracer() {
    if (scene_) rtcReleaseScene(scene_);
    if (device_) rtcReleaseDevice(device_);
  }
  Tracer(const Tracer&) = delete;
  Tracer& operator=(const Tracer&) = delete;

  const Vec3& origin() const { return origin_; }

  // Eight rays at once (an Embree packet): lanes [0, count) from eye along dirs[i];
  // tri[i] the triangle hit or -1, u[i], v[i] its barycentrics.
  void intersect8(const Vec3& eye, const Vec3* dirs, int count, int* tri, float* u, float* v) const {
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;  // neighbouring primary rays
    alignas(32) int valid[8];
    alignas(32) RTCRayHit8 rh;
    for (int i = 0; i < 8; ++i) {
      valid[i] = i < count ? -1 : 0;
      const Vec3& d = dirs[i < count ? i : 0];
      rh.ray.org_x[i] = static_cast<float>(eye.x);
      rh.ray.org_y[i] = static_cast<float>(eye.y);
      rh.ray.org_z[i] = static_cast<float>(eye.z);
      rh.ray.dir_x[i] = static_cast<float>(d.x);
      rh.ray.dir_y[i] = static_cast<float>(d.y);
      rh.ray.dir_z[i] = static_cast<float>(d.z);
      rh.ray.tnear[i] = 0;
      rh.ray.tfar[i] = std::numeric_limits<float>::infinity();
      rh.ray.time[i] = 0;
      rh.ray.mask[i] = 0xFFFFFFFFu;
      rh.ray.id[i] = static_cast<unsigned>(i);
      rh.ray.flags[i] = 0;
      rh.hit.geomID[i] = RTC_INVALID_GEOMETRY_ID;
      rh.hit.instID[0][i] = RTC_INVALID_GEOMETRY_ID;
    }
    rtcIntersect8(valid, scene_, &context, &rh);
    for (int i = 0; i < count; ++i) {
      const bool hit = rh.hit.geomID[i] != RTC_INVALID_GEOMETRY_ID;
      tri[i] = hit ? static_cast<int>(rh.hit.primID[i]) : -1;
      u[i] = hit ? rh.hit.u[i] : 0;
      v[i] = hit ? rh.hit.v[i] : 0;
    }
  }

  const Triangle& triangle(int i) const { return triangles_[static_cast<std::size_t>(i)]; }

 private:
  static void on_error(void* user, RTCError code, const char*) {
    if (code != RTC_ERROR_NONE) *static_cast<RTCError*>(user) = code;
  }
  [[noreturn]] void fail(const std::string& what) const {
    throw std::runtime_error("trace_render: " + what + " (Embree error " +
                             std::to_string(static_cast<int>(error_)) + ")");
  }

  RTCDevice device_ = nullptr;
  RTCScene scene_ = nullptr;
  RTCError error_ = RTC_ERROR_NONE;
  Vec3 origin_{};
  std::vector<Triangle> triangles_;
};

// Runs fn() in `threads` workers (0: TBB's default): the BVH build (Embree builds with TBB)
// and the rows alike.
template <class Fn>
void with_threads(int threads, const Fn& fn) {
  if (threads > 0) {
    tbb::task_arena arena(threads);
    arena.execute(fn);
  } else {
    fn();
  }
}

// Runs body(first_row, end_row) over the rows in parallel. Every pixel is written by
// exactly one call from values of its own rays: the result does not depend on the
// partition or the thread count.
template <class Body>
void for_rows(int height, const Body& body) {
  tbb::parallel_for(tbb::blocked_range<int>(0, height, 4),
                    [&](const tbb::blocked_range<int>& r) { body(r.begin(), r.end()); });
}

// The hits of the rays of pixels [x0, x1) of row y, n x n per pixel, pixel by pixel (each
// pixel's sub-samples row by row): traced as packets of 8 neighbouring rays. Rows go in
// spans of kSpan pixels, so the buffers stay small at any width and sample count.
constexpr int kSpan = 64;
struct RowHits {
  std::vector<int> tri;
  std::vector<float> u, v;
  std::vector<Vec3> dirs;
};
void trace_span(const Tracer& tracer, const PinholeCamera& camera, int y, int x0, int x1, int n,
                RowHits& out) {
  const std::size_t count = static_cast<std::size_t>(x1 - x0) * static_cast<std::size_t>(n * n);
  out.tri.resize(count);
  out.u.resize(count);
  out.v.resize(count);
  out.dirs.resize(count);
  std::size_t k = 0;
  for (int x = x0; x < x1; ++x)
    for (int sy = 0; sy < n; ++sy)
      for (int sx = 0; sx < n; ++sx)
        out.dirs[k++] = camera.direction(x + (sx + 0.5) / n, y + (sy + 0.5) / n);
  for (std::size_t i = 0; i < count; i += 8) {
    const int lanes = static_cast<int>(std::min<std::size_t>(8, count - i));
    tracer.intersect8(camera.eye, &out.dirs[i], lanes, &out.tri[i], &out.u[i], &out.v[i]);
  }
}

// Traces every pixel's n x n sub-samples, kSpan pixels of a row at a time, rows in
// parallel, and calls pixel(x, y, hits, first): the pixel's samples are hits.tri/u/v
// [first, first + n * n).
template <typename Pixel>
void for_each_pixel(const Tracer& tracer, const PinholeCamera& camera, int w, int h, int n, const Pixel& pixel) {
  const std::size_t per_pixel = static_cast<std::size_t>(n) * static_cast<std::size_t>(n);
  for_rows(h, [&](int row_begin, int row_end) {
    RowHits hits;
    for (int y = row_begin; y < row_end; ++y)
      for (int x0 = 0; x0 < w; x0 += kSpan) {
        const int x1 = std::min(w, x0 + kSpan);
        trace_span(tracer, camera, y, x0, x1, n, hits);
        for (int x = x0; x < x1; ++x) pixel(x, y, hits, static_cast<std::size_t>(x - x0) * per_pixel);
      }
  });
}

// The linear interpolation of three corner values at barycentric (u, v).
template <typename T>
T barycentric(const T& a, const T& b, const T& c, double u, double v) {
  return a * (1 - u - v) + b * u + c * v;
}

}  // namespace

io::Image trace_render(const io::BakedSolution& solution,
                           const io::RenderOptions& options, const TraceOptions& trace) {
  const int n = trace.samples_per_axis;
  check_inputs(solution, options, n, trace.threads);
  const int w = options.width, h = options.height;
  io::Image image;
  image.width = w;
  image.height = h;
  const std::size_t n_pixels = static_cast<std::size_t>(w) * static_cast<std::size_t>(h);
  image.rgb.assign(n_pixels * 3, 0.0f);
  image.coverage.assign(n_pixels, 0);
  if (solution.cells.empty()) return image;

  with_threads(trace.threads, [&] {
    const Tracer tracer(solution);
    const PinholeCamera camera(options.camera, w, h, tracer.origin());
    const double inv_samples = 1.0 / (static_cast<double>(n) * n);
    const std::size_t per_pixel = static_cast<std::size_t>(n) * static_cast<std::size_t>(n);
    for_each_pixel(tracer, camera, w, h, n, [&](int x, int y, const RowHits& hits, std::size_t first) {
      Rgb sum{};
      bool hit_any = false;
      for (std::size_t k = first; k < first + per_pixel; ++k) {
        if (hits.tri[k] < 0) continue;  // a miss adds 0, like the background
        hit_any = true;
        const auto& L = tracer.triangle(hits.tri[k]).radiance;
        sum += barycentric(L[0], L[1], L[2], hits.u[k], hits.v[k]);
      }
      const std::size_t p = static_cast<std::size_t>(y) * static_cast<std::size_t>(w) + static_cast<std::size_t>(x);
      image.coverage[p] = hit_any ? 1 : 0;
      for (int c = 0; c < 3; ++c)
        image.rgb[p * 3 + static_cast<std::size_t>(c)] = static_cast<float>(sum[c] * inv_samples);
    });
  });
  return image;
}

std::vector<int> trace_cell_ids(const io::BakedSolution& solution,
                                const io::RenderOptions& options, int threads) {
  check_inputs(solution, options, 1, threads);
  const int w = options.width, h = options.height;
  std::vector<int> ids(static_cast<std::size_t>(w) * static_cast<std::size_t>(h), -1);
  if (solution.cells.empty()) return ids;
  with_threads(threads, [&] {
    const Tracer tracer(solution);
    const PinholeCamera camera(options.camera, w, h, tracer.origin());
    for_each_pixel(tracer, camera, w, h, 1, [&](int x, int y, const RowHits& hits, std::size_t first) {
      const int t = hits.tri[first];
      if (t >= 0)
        ids[static_cast<std::size_t>(y) * static_cast<std::size_t>(w) + static_cast<std::size_t>(x)] =
            tracer.triangle(t).cell;
    });
  });
  return ids;
}

io::Picture8 trace_false_colour(const io::BakedSolution& solution, const io::RenderOptions& options,
                                const FalseColourOptions& colour, const TraceOptions& trace) {
  const int n = trace.samples_per_axis;
  check_inputs(solution, options, n, trace.threads);
  io::check_false_colour_scale(colour.scale);
  const int w = options.width, h = options.height;
  io::Picture8 picture(w, h, colour.background);
  if (solution.cells.empty()) return picture;
  // Flat: one value (and colour) per cell, computed once. Smooth: per hit, from the
  // interpolated B and the hit cell's own E and rho (io::quantity_at).
  const std::vector<double> cell_values = io::cell_quantity(solution, colour.quantity);
  std::vector<io::Colour8> cell_colours(cell_values.size());
  for (std::size_t c = 0; c < cell_values.size(); ++c) cell_colours[c] = io::false_colour(cell_values[c], colour.scale);

  with_threads(trace.threads, [&] {
    const Tracer tracer(solution);
    const PinholeCamera camera(options.camera, w, h, tracer.origin());
    const double inv_samples = 1.0 / (static_cast<double>(n) * n);
    const std::size_t per_pixel = static_cast<std::size_t>(n) * static_cast<std::size_t>(n);
    for_each_pixel(tracer, camera, w, h, n, [&](int x, int y, const RowHits& hits, std::size_t first) {
      double sum[3] = {0, 0, 0};
      for (std::size_t k = first; k < first + per_pixel; ++k) {
        io::Colour8 c = colour.background;
        if (hits.tri[k] >= 0) {
          const Triangle& t = tracer.triangle(hits.tri[k]);
          const auto cell = static_cast<std::size_t>(t.cell);
          if (colour.flat) {
            c = cell_colours[cell];
          } else {
            const Rgb b = barycentric(t.radiance[0], t.radiance[1], t.radiance[2], hits.u[k], hits.v[k]) * kPi;
            c = io::false_colour(io::quantity_at(solution, colour.quantity, cell, b), colour.scale);
          }
        }
        for (int ch = 0; ch < 3; ++ch) sum[ch] += c[static_cast<std::size_t>(ch)];
      }
      std::uint8_t* out = picture.at(x, y);
      for (int ch = 0; ch < 3; ++ch) out[ch] = static_cast<std::uint8_t>(std::lround(sum[ch] * inv_samples));
    });
  });
  return picture;
}

SurfaceHit trace_point(const io::BakedSolution& solution, const io::RenderOptions& options, double px,
                       double py) {
  check_inputs(solution, options, 1, 0);
  if (!std::isfinite(px) || !std::isfinite(py))
    throw std::runtime_error("trace_point: the image position is not finite");
  SurfaceHit hit;
  if (solution.cells.empty()) return hit;
  const Tracer tracer(solution);
  const PinholeCamera camera(options.camera, options.width, options.height, tracer.origin());
  const Vec3 dir = camera.direction(px, py);
  int tri = -1;
  float u = 0, v = 0;
  tracer.intersect8(camera.eye, &dir, 1, &tri, &u, &v);
  if (tri < 0) return hit;
  const Triangle& t = tracer.triangle(tri);
  hit.cell = t.cell;
  const double bu = u, bv = v;
  hit.point = barycentric(solution.points[static_cast<std::size_t>(t.corners[0])],
                          solution.points[static_cast<std::size_t>(t.corners[1])],
                          solution.points[static_cast<std::size_t>(t.corners[2])], bu, bv);
  hit.radiosity = barycentric(t.radiance[0], t.radiance[1], t.radiance[2], bu, bv) * kPi;
  return hit;
}

}  // namespace rad::render
