#pragma once
// What several subcommands share: vector flags, CSV quoting, and the Ctrl-C flag that
// stops a long run early (its result written, marked as stopped).
#include <atomic>

#include <CLI/CLI.hpp>
#include <optional>
#include <string>

#include "rad/core/csv.h"
#include "rad/core/format.h"
#include "rad/io/baked_solution.h"
#include "rad/io/export.h"
#include "rad/meshing/hierarchy.h"
#include "rad/meshing/scene.h"
#include "rad/meshing/vec3.h"
#include "rad/solver/form_factor.h"

namespace CLI {
class App;
class Option;
}

namespace rad::app {

/// "X,Y,Z" -> Vec3 (--eye, --look-at, --up); throws CLI::ValidationError naming `flag`.
meshing::Vec3 parse_vec3(const std::string& flag, const std::string& text);

using core::csv_field;
using core::format_g;
using core::parse_finite;

/// How the pairs of a ray-cast matrix got their visibility, for the bake and viewfactors
/// summaries: "N pairs clear (V = 1), N hidden (V = 0), N exact past occluders, N by rays
/// (R rays a pair); row error bound max B"; empty when no pair was counted.
std::string visibility_counts(const solver::RowVisibilityStats& v);

/// The summary line of the parts meshing found hidden (against a contact: a floor under a
/// block, a wall's foot inside another wall): "  hidden area       A m^2 in N pieces (F% of
/// the scene's area; no elements, radiosity 0)\n"; empty when there are none.
std::string hidden_line(const meshing::Scene& scene, const meshing::Hierarchy& hierarchy);

/// The camera flags render and view share: --camera NAME, or --eye/--look-at [--up] [--fov].
struct CameraFlags {
  std::string camera;
  std::string eye, look_at, up = "0,1,0";
  double fov = 0;
};
void add_camera_flags(CLI::App& command, CameraFlags& flags);

/// The camera --eye/--look-at (with --up, --fov; default fov 45) describe, named "command
/// line"; nullopt when neither is given; CLI::ValidationError when only one is.
std::optional<meshing::Camera> command_line_camera(const CameraFlags& flags);

/// The camera the flags ask for: --eye/--look-at (both, else CLI::ValidationError), else
/// --camera by name (unknown: CLI::ValidationError listing the names: bad input), else the
/// solution's first camera, else io::default_camera(aspect); --fov overrides the angle.
meshing::Camera pick_camera(const CameraFlags& flags, const io::BakedSolution& solution, double aspect);

/// The exposure flags render and export share (io::Exposure): --exposure EV on top of the
/// automatic exposure (the default, EV 0), or one fixed exposure: --ev EV (absolute: L x
/// 2^EV), --white B (the radiosity B, W/m^2, shown as white) or --exposure-scale S.
struct ExposureFlags {
  double relative_ev = 0, absolute_ev = 0, white = 0, scale = 0;
  CLI::Option *relative = nullptr, *absolute = nullptr, *white_opt = nullptr, *scale_opt = nullptr;
};
void add_exposure_flags(CLI::App& command, ExposureFlags& flags);
io::Exposure exposure_from_flags(const ExposureFlags& flags);

/// Set by the first Ctrl-C once install_cancel_handler() ran; a second Ctrl-C kills the
/// process as usual.
std::atomic<bool>& cancel_flag();

/// Clears cancel_flag() and installs the handler; the returned token restores the
/// previous handler when it goes out of scope.
class CancelScope {
 public:
  CancelScope();
  ~CancelScope();
  CancelScope(const CancelScope&) = delete;
  CancelScope& operator=(const CancelScope&) = delete;

 private:
  void (*previous_)(int);
};

/// Flag validators that name the value and the range in plain words (CLI11's own print
/// DBL_MAX as 309 digits) and refuse NaN and infinities: a number > 0, a number >= 0.
CLI::Validator positive_number();
CLI::Validator non_negative_number();

}  // namespace rad::app
