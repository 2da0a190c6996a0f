#pragma once
// Calculation grids evaluated on a solution (meshing/grid.h): the irradiance at each
// point, split into the direct part from point lights (exact: one shadow ray each) and
// the inter-reflected part gathered from every element's radiosity (exact point-to-
// element factors past the occluders), the illuminance, and the statistics lighting
// standards ask for (Emin, Eavg, Emax, uniformity U0 = Emin/Eavg, Emin/Emax).
#include <vector>

#include "rad/meshing/grid.h"
#include "rad/meshing/hierarchy.h"
#include "rad/meshing/scene.h"
#include "rad/solver/form_factor.h"
#include "rad/solver/solve.h"

namespace rad::solver {

struct GridSettings {
  int threads = 0;  ///< 0: TBB's default (all cores)
  /// Candidate occluders (input triangles) of a point/element pair above which the pair
  /// is gathered with shadow rays instead of the exact occluded factor.
  int max_exact_occluders = 32;
  /// Shadow rays per element where the exact occluded factor is not taken (more than
  /// max_exact_occluders candidates, or a shadow too fragmented to follow): the
  /// unoccluded factor F times the kernel-weighted visible fraction of stratified points
  /// on the element, about fallback_rays x sqrt(F / 0.01) of them, clamped to [4, fallback_rays].
  int fallback_rays = 64;
};

/// Values at one grid point, per channel, W/m^2 (irradiance on the front of the point's
/// normal), and the illuminance in lx.
struct GridPointValue {
  Rgb direct;     ///< from point lights
  Rgb indirect;   ///< inter-reflected: from every element's B (area emitters included)
  Rgb total;      ///< direct + indirect
  double illuminance_lx = 0;  ///< core::photometric(total)
};

/// Statistics of the illuminance over a grid's points, lx.
struct GridStatistics {
  double min_lx = 0, avg_lx = 0, max_lx = 0;
  double u0 = 0;            ///< Emin / Eavg (0 when Eavg is 0)
  double min_over_max = 0;  ///< Emin / Emax (0 when Emax is 0)
  std::size_t points = 0;
};

struct GridResult {
  std::vector<GridPointValue> values;  ///< one per grid point, the grid's order
  GridStatistics statistics;
  /// Elements gathered by shadow rays instead of the exact occluded factor, over all points.
  std::size_t ray_gathered = 0;
};

/// The statistics of a list of illuminances (an empty list: all 0).
GridStatistics grid_statistics(const std::vector<double>& lux);

/// Direct irradiance at (p, unit n) from the scene's point lights, W/m^2 per channel:
/// sum over lights I(w) cos / d^2 (d in metres), one shadow ray each, started on the plane
/// (p, n) so that a point on a surface is not shadowed by that surface.
Rgb grid_direct_irradiance(const meshing::Scene& scene, const Visibility& visibility, const Vec3& p, const Vec3& n);

/// The irradiance at every point of `grid` from `solution` (radiosity per element). The
/// points cast no shadow. Parallel over points (TBB). Throws std::invalid_argument when
/// the solution does not fit the hierarchy.
GridResult evaluate_grid(const meshing::Scene& scene, const meshing::Hierarchy& hierarchy, const Solution& solution,
                         const meshing::CalculationGrid& grid, const GridSettings& settings = {});

/// evaluate_grid with a visibility the caller already has (over the hierarchy's triangles).
GridResult evaluate_grid(const meshing::Scene& scene, const meshing::Hierarchy& hierarchy, const Solution& solution,
                         const meshing::CalculationGrid& grid, const Visibility& visibility,
                         const GridSettings& settings = {});

/// The radiant flux per channel a point light emits, W: its intensity power_W x color /
/// (4 pi) times the integral of its factor (the cone) over the sphere, by the midpoint
/// rule on 4096 bands of cos(angle to the light's axis) x 64 of azimuth -- power_W x color
/// exactly for an isotropic light (factor 1), the spot's smaller flux otherwise.
Rgb light_flux(const meshing::PointLight& light);

/// Flux per channel, W (scene areas in m^2): what the emitters put on the surfaces
/// (sum over elements of (E + direct H from point lights) A, the bake's "emitted") and
/// what the surfaces absorb (sum of (1 - rho) H A) -- the per-channel split of the bake's
/// energy line, for its luminous flux in lm (core::photometric).
struct ChannelFlux {
  Rgb emitted, absorbed;
};
ChannelFlux channel_flux(const meshing::Scene& scene, const meshing::Hierarchy& hierarchy, const Solution& solution,
                         const Visibility& visibility);

}  // namespace rad::solver
