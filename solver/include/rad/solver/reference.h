#pragma once
// An independent reference: an unbiased Monte Carlo path tracer (Embree) of the same
// physics the radiosity solver models, to measure the solver's error against. It shares
// no approximation with the solver: no mesh, no form factors, no patches -- only the
// scene (materials, point lights) and its input triangle soup.
//
// The physics (docs/conventions.md, "The reference"): Lambertian surfaces with the
// reflectance of their material, emitting exitance E (radiance E/pi) from the front side;
// isotropic point lights of intensity power*colour/(4 pi); surfaces are one-sided as the
// solver treats them: light arrives at and leaves only the front (the side the normal
// points to), and a back face is black and opaque.
//
// Estimator of the radiosity at a surface point x: B(x) = E(x) + rho(x) H(x), with the
// irradiance H by a diffuse path tracer: next-event estimation to every point light and to
// the emissive triangles (chosen by power, point uniform by area), cosine-weighted
// continuation, multiple importance sampling (power heuristic) between the two for the
// emitters, Russian roulette on the path throughput (survival = its largest channel, so
// the estimator stays unbiased at rho -> 1: no depth cap, no clamping).
//
// Every sample draws its random numbers from its own counter-based stream, keyed by
// (seed, what is estimated, item, sample index): results are identical for one seed
// whatever the thread count, and a run that stops at a sample count is reproducible.
#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "rad/meshing/hierarchy.h"
#include "rad/meshing/scene.h"

namespace rad::solver {

using meshing::Rgb;
using meshing::Vec3;

/// When an estimate stops. At least one of `samples`, `rel_error`, `max_seconds` or a
/// cancel flag must be able to end it. The sample count is per item: per surface (points
/// on it, one path each), per point (paths) or per pixel (paths).
struct ReferenceStop {
  std::uint64_t samples = 0;      ///< stop each item at this many samples (0: no count)
  /// Stop an item when its relative standard error is at most this (0: off). Per
  /// surface and per point: the standard error of the mean of r+g+b over that mean (an
  /// item whose mean is 0 stops at `min_samples`); for an image: the relative L2 noise
  /// sqrt(sum se^2) / sqrt(sum L^2) over all pixels and channels.
  double rel_error = 0;
  std::uint64_t min_samples = 256;  ///< with rel_error: never judge an item on fewer
  double max_seconds = 0;           ///< wall-clock limit (0: none); the result says so
  /// Surfaces: judge rel_error on the reflected part B - E (what a solver computes) rather
  /// than on B. An emitter's B is mostly its own E, so its reflected part would otherwise
  /// stop far noisier than the target.
  bool reflected = false;
};

struct ReferenceSettings {
  std::uint64_t seed = 1;
  int threads = 0;                            ///< 0: all cores
  const std::atomic<bool>* cancel = nullptr;  ///< set from a signal handler to stop early
};

/// Reported between rounds of samples.
struct ReferenceProgress {
  std::string stage;            ///< "surfaces", "points" or "image"
  std::uint64_t samples = 0;    ///< paths traced so far in this stage
  std::uint64_t items_done = 0; ///< items that met their stopping rule
  std::uint64_t items = 0;
  double worst_rel_error = 0;   ///< largest relative standard error among the open items
  double elapsed_seconds = 0;
  double eta_seconds = -1;      ///< estimate of the time left; < 0: unknown
};
using ReferenceProgressFn = std::function<void(const ReferenceProgress&)>;

/// One estimated value: the mean of `samples` samples and its standard error (the sample
/// standard deviation over sqrt(samples)); with stratified points this overestimates the
/// error a little, never underestimates it in expectation.
struct RgbEstimate {
  Rgb mean;
  Rgb se;
  std::uint64_t samples = 0;
};

/// Per surface (Scene::surfaces order): the area-weighted mean over the whole surface,
/// hidden parts included (they count with the radiosity they have, 0 under an object).
struct SurfaceReference {
  std::string name;
  double area_m2 = 0;
  Rgb rho, emission;      ///< area-weighted means of the material values
  RgbEstimate radiosity;  ///< B, W/m^2
  RgbEstimate reflected;  ///< B - E = rho H, the part a solver computes
};

/// A point and the normal of the side it is seen from, scene units.
struct ProbePoint {
  Vec3 position;
  Vec3 normal;
};

struct PointReference {
  RgbEstimate irradiance;  ///< H(x): flux arriving on the front of (x, n), W/m^2
  /// The surface x lies on (its front side within a tolerance facing n), or -1: then
  /// rho = E = 0 and B is not defined (radiosity holds H with rho 0, i.e. 0).
  int surface = -1;
  RgbEstimate radiosity;   ///< B = E + rho H at x
};

/// A pinhole camera picture of radiance L = B/pi, row 0 at the top, width*height*3
/// floats; the camera conventions of `radiosity render` (vertical fov, eye, look-at, up).
struct ImageReference {
  int width = 0, height = 0;
  std::vector<float> rgb;        ///< mean radiance per pixel
  std::vector<float> se;         ///< its standard error per pixel and channel
  std::vector<unsigned char> coverage;  ///< 1 where the pixel centre sees a front face
  std::vector<unsigned char> emitter;   ///< 1 where the pixel centre sees an emitting front face
  std::uint64_t samples_per_pixel = 0;  ///< (its noise sqrt(sum se^2) / sqrt(sum L^2): ReferenceRun)
};

/// What a stage did, for its summary line.
struct ReferenceRun {
  std::uint64_t paths = 0;
  std::uint64_t rays = 0;
  double seconds = 0;
  double worst_rel_error = 0;  ///< among the items (surfaces with a non-zero mean / points / image)
  std::string stop_reason;     ///< "samples", "rel-error", "time limit" or "cancelled"
};

struct ImageOptions {
  meshing::Camera camera;
  int width = 256, height = 256;
  /// true: each pixel's samples are spread over its square (box filter, antialiased);
  /// false: every sample goes through the pixel centre, as `radiosity render` samples it.
  bool antialias = true;
};

/// The path tracer over a scene's input triangles (Hierarchy::triangle_vertices and
/// triangle_polygon; nothing else of the hierarchy is read).
class ReferenceTracer {
 public:
  /// Throws std::invalid_argument for a scene it cannot trace (no triangles, a material
  /// or surface index out of range, reflectance outside [0,1)).
  ReferenceTracer(const meshing::Scene& scene, const meshing::Hierarchy& triangles);
  ~ReferenceTracer();
  ReferenceTracer(const ReferenceTracer&) = delete;
  ReferenceTracer& operator=(const ReferenceTracer&) = delete;

  std::vector<SurfaceReference> surfaces(const ReferenceStop& stop, const ReferenceSettings& settings,
                                         const ReferenceProgressFn& progress = {},
                                         ReferenceRun* run = nullptr) const;
  std::vector<PointReference> points(const std::vector<ProbePoint>& points, const ReferenceStop& stop,
                                     const ReferenceSettings& settings, const ReferenceProgressFn& progress = {},
                                     ReferenceRun* run = nullptr) const;
  ImageReference image(const ImageOptions& options, const ReferenceStop& stop, const ReferenceSettings& settings,
                       const ReferenceProgressFn& progress = {}, ReferenceRun* run = nullptr) const;

  /// The direct part of H alone (emitters and point lights, no bounce), at a point: for
  /// validating the next-event estimator against closed forms.
  RgbEstimate direct_irradiance(const ProbePoint& point, std::uint64_t samples, std::uint64_t seed) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace rad::solver
