#pragma once
// The scene as read from disk: input polygons grouped into named surfaces, their
// materials, point lights, cameras, the length unit and the settings the file asks for.
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "rad/core/photometry.h"
#include "rad/meshing/grid.h"
#include "rad/meshing/luminaire.h"
#include "rad/meshing/vec3.h"

namespace rad::meshing {

/// A diffuse material. `rho` is the diffuse reflectance per channel, each in [0,1).
/// `emission` is the emitted exitance E in W/m^2 (an OBJ `Ke` radiance becomes pi*Ke).
struct Material {
  std::string name;
  Rgb rho{0.5, 0.5, 0.5};
  Rgb emission{};
};

/// One planar input polygon, vertices in scene units, counter-clockwise seen from the
/// side its normal points to (the lit side). May be non-convex; never self-intersecting.
struct Polygon {
  std::vector<Vec3> vertices;
  int material = 0;  ///< index into Scene::materials
  int surface = 0;   ///< index into Scene::surfaces
  std::string file;  ///< where it came from, for messages
  int line = 0;
};

/// A named group of polygons (an OBJ `o`/`g`). Reports are made per surface.
struct Surface {
  std::string name;
};

/// A point light: isotropic, a spot, or a luminaire with an intensity distribution
/// (light_intensity gives each one's W/sr). The radiant power of channel c is
/// `power_W * color[c]`: a white light (1,1,1) with power_W = 100 carries 100 W in each of the three channels
/// (the same convention as E and B, which are per-channel too).
struct PointLight {
  Vec3 position;  ///< scene units
  double power_W = 0;
  Rgb color{1, 1, 1};
  /// A spot cone (glTF KHR_lights_punctual "spot"): the intensity power_W / (4 pi) x color
  /// holds within spot_inner_rad of spot_direction, falls off as glTF's smooth curve to 0
  /// at spot_outer_rad and is 0 beyond (spot_attenuation). spot_outer_rad >= pi (the
  /// default): no cone, an isotropic light. power_W stays the power of the isotropic light
  /// of the same intensity; the spot emits less.
  Vec3 spot_direction{0, 0, -1};  ///< unit
  double spot_inner_rad = 0;
  double spot_outer_rad = 3.14159265358979323846;
  /// A luminaire (IES/LDT, `[[luminaire]]`): when set, the intensity towards w is
  /// I_cd(C, gamma) x distribution_multiplier / 683 x color / Y(color) W/sr per channel
  /// (luminous intensity I_cd x multiplier; docs/conventions.md, "Luminaires"), gamma and C
  /// taken in the frame (nadir, c0): gamma = angle between w and `nadir`, C from `c0`
  /// counter-clockwise seen from above (looking along nadir): C90 = cross(c0, nadir), the
  /// luminaire's +Y when nadir is its -Z and c0 its +X. The spot cone is then unused;
  /// power_W is the distribution's radiant power, distribution_lumens x multiplier /
  /// (683 Y(color)) as the TOML reader sets it, so power_W x color stays the power per
  /// channel (for reports: the direct term takes the table itself).
  std::shared_ptr<const IntensityDistribution> distribution = nullptr;
  double distribution_multiplier = 1;
  Vec3 nadir{0, 0, -1};  ///< unit: the luminaire's gamma = 0 axis, in scene coordinates
  Vec3 c0{1, 0, 0};      ///< unit, orthogonal to nadir: the luminaire's C = 0 direction
};

/// Radiant intensity (W/sr per channel) of the light towards the unit direction
/// `to_point` (from the light to the lit point): power_W x color / (4 pi) x
/// spot_attenuation for isotropic lights and spots; the distribution's, rotated into the
/// scene by (nadir, c0), for a luminaire. The solver's direct term and the reference's
/// next-event estimation both call this.
Rgb light_intensity(const PointLight& light, const Vec3& to_point);

/// The luminaire angles of `to_point` (unit, scene coordinates) in the light's frame:
/// gamma = acos(dot(w, nadir)) and C = atan2(dot(w, cross(c0, nadir)), dot(w, c0)), degrees,
/// C in [0, 360).
void luminaire_angles(const PointLight& light, const Vec3& to_point, double& c_deg,
                      double& gamma_deg);

/// Where and how a luminaire is installed (the keys of a TOML [[luminaire]]).
struct LuminairePlacement {
  Vec3 position;
  Vec3 aim{0, -1, 0};      ///< the nadir's direction (non-zero; normalised)
  double rotate_deg = 0;   ///< spins C0 about the aim towards C90
  double tilt_deg = 0;     ///< then leans the nadir towards C0
  double multiplier = 1;   ///< on every candela, >= 0
  Rgb color{1, 1, 1};      ///< luminance Y > 0 (the table's candela are Y)
};

/// The light of a luminaire installed as `placement` (docs/scene-format.md, [[luminaire]]):
/// nadir = aim; C0 = the scene's +X made perpendicular to it (+Z when the aim is within
/// 26 degrees of X), spun by rotate_deg, then the tilt; an IES tilt block's factor at the
/// installed tilt (the nadir's angle from -Y) folded into the multiplier; power_W = the
/// table's flux x multiplier / (683 Y(color)). Throws std::invalid_argument for a zero or
/// non-finite aim, a multiplier < 0, a colour with Y <= 0 or a null distribution.
PointLight luminaire_light(std::shared_ptr<const IntensityDistribution> distribution,
                           const LuminairePlacement& placement);

/// The factor in [0, 1] the light's intensity is multiplied by towards the unit direction
/// `to_point` (from the light to the lit point): 1 for an isotropic light; for a spot
/// (with a = cos angle to spot_direction, co = cos outer, ci = cos inner)
/// clamp((a - co) / max(1e-3, ci - co), 0, 1)^2, the curve glTF's specification gives.
double spot_attenuation(const PointLight& light, const Vec3& to_point);

struct Camera {
  std::string name;
  Vec3 eye, look_at, up{0, 1, 0};
  double fov_deg = 45;  ///< vertical field of view
};

/// The ranges a bake accepts for its settings, from a flag, a scene file or a script alike.
inline constexpr double kMinTolerance = 1e-12, kMaxTolerance = 1;
inline constexpr int kMaxVisibilityRays = 4096;
/// The largest emission (W/m^2) and light power per channel (W) a scene may have: the
/// solver squares radiosities in its norms, and 1e300 overflowed them to a NaN residual.
inline constexpr double kMaxRadiometricValue = 1e100;

/// Settings a scene file may give. Unset ones fall back to the defaults of the stage.
struct SceneSettings {
  std::optional<double> patch_size;    ///< scene units
  std::optional<double> element_size;  ///< scene units
  std::optional<double> tolerance;
  std::optional<int> max_iterations;
  std::optional<int> visibility_rays;
};

struct Scene {
  std::vector<Polygon> polygons;
  std::vector<Surface> surfaces;
  std::vector<Material> materials;
  std::vector<PointLight> lights;
  std::vector<Camera> cameras;
  std::string unit = "m";         ///< name of the length unit of every coordinate
  double meters_per_unit = 1.0;   ///< e.g. 0.001 for "mm"
  SceneSettings settings;
  /// `[scene] quantities`: the unit system the reports lead with (docs/conventions.md,
  /// "Photometry"). Values inside stay radiometric, per channel.
  core::QuantitySystem quantities = core::QuantitySystem::radiometric;
  std::vector<CalculationGrid> grids;  ///< `[[grid]]` tables (meshing/grid.h)
  std::string source;             ///< the file it was read from
  std::vector<std::string> warnings;  ///< e.g. dropped degenerate faces, with file:line

  /// Index of the surface named `name`, created when it does not exist yet.
  int surface_index(const std::string& name);
};

/// Metres per unit for a unit name ("m", "cm", "mm", "km", "in", "ft"); nullopt if unknown.
std::optional<double> meters_per_unit(const std::string& unit);

/// Reads a `.toml` scene file, a bare `.obj` (with its `.mtl`) or a bare `.gltf`/`.glb`
/// (mesh_formats.h; extensions in any case; a bare `.ply`/`.stl` is refused: it needs a
/// material from a `.toml`). Throws InputError
/// naming the file and line on any problem; degenerate (zero-area) faces and faces that
/// duplicate an earlier one (drop_duplicate_faces) are dropped and reported in
/// Scene::warnings. `default_unit` is the scene unit of a bare OBJ (its coordinates) or
/// glTF (its metres are converted to it).
Scene load_scene(const std::filesystem::path& path, const std::string& default_unit = "m");

/// Drops every polygon whose corners all lie within 1e-6 of the scene's size of an
/// earlier polygon's corners, on the same side (a face modelled twice: the two would
/// z-fight in a render and double the surface in the solve), with a warning naming both
/// lines. The same face on the other side (a two-sided plate) is kept.
void drop_duplicate_faces(Scene& scene);

/// Reads an OBJ file (and the MTL files it names) into `scene`, applying `transform`
/// (row-major 3x4 affine, applied to every vertex; nullptr: identity) as it goes. A
/// mirroring transform reverses each face's vertex order, so normals keep their side.
/// Surfaces already in `scene` are never merged with this file's: a clashing name is
/// prefixed with this file's stem ("box/wall"). Non-planar faces are split into
/// triangles and degenerate ones dropped, each with a line in Scene::warnings.
/// Throws InputError naming the OBJ or MTL file and line. docs/scene-format.md has the
/// accepted subset.
void load_obj(const std::filesystem::path& path, Scene& scene, const double transform[12]);

/// Checks the scene as the solver needs it: finite coordinates, rho in [0,1),
/// emission >= 0, finite and at most kMaxRadiometricValue (the light powers too), at least one polygon of at least 3 vertices, material and
/// surface indices in range, light positions finite, powers and colours finite and
/// >= 0, luminaires' distributions finite and >= 0 with a unit, orthogonal frame and a
/// colour of Y > 0. Throws InputError (the polygon's file:line where it has one).
void validate_scene(const Scene& scene);

}  // namespace rad::meshing
