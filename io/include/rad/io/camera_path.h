#pragma once
// Camera paths for image sequences (`radiosity render --path cams.toml`) and camera files
// (the window's `s`): a TOML list of [[camera]] keyframes, the keys of a scene's [[camera]]
// plus where on the timeline each one is (docs/scene-format.md, "Camera paths").
#include <filesystem>
#include <string>
#include <vector>

#include "rad/meshing/scene.h"

namespace rad::io {

struct CameraKeyframe {
  meshing::Camera camera;
  int frame = 0;  ///< the frame it is exactly at
  int line = 0;   ///< its [[camera]] line in the file (for messages)
};

enum class PathInterpolation { linear, catmull_rom };

struct CameraPath {
  std::vector<CameraKeyframe> keys;  ///< frames strictly increasing
  PathInterpolation interpolation = PathInterpolation::linear;
};

/// Parses a camera path. Top level: optional `interpolation` ("linear", default, or
/// "catmull-rom") and `fps` (> 0, needed when keyframes give `time`); one or more
/// [[camera]] with `eye`, `look_at` (required), `up` (default [0, 1, 0]), `fov_deg`
/// (default 45), `name`, and either `frame` (integer >= 0) or `time` (seconds >= 0,
/// frame = round(time x fps)); a single keyframe may give neither (frame 0).
/// Keyframes in increasing frame order, each camera valid (io::check_camera's rules).
/// Throws core::InputError "FILE:LINE: what is wrong" (unknown keys, wrong types,
/// frames not increasing, a degenerate camera, a TOML syntax error, no [[camera]]).
CameraPath parse_camera_path(const std::string& text, const std::string& file);
/// parse_camera_path of the file's text (InputError "FILE: cannot open file").
CameraPath read_camera_path(const std::filesystem::path& path);

/// The camera at `frame` (clamped to the first..last keyframe): exactly the keyframe's
/// camera at its frame; between two, eye, look_at, up and fov_deg interpolated by the
/// path's interpolation (Catmull-Rom: uniform, the end keyframes repeated as neighbours).
/// Named "<first key's name or 'path'> frame N".
meshing::Camera camera_at(const CameraPath& path, int frame);

/// The frame file for `frame` of an output pattern: "out.png" -> "out_0007.png" (stem,
/// '_', the frame number zero-padded to 4 digits, the extension); a pattern holding '#'s
/// has its run of '#' replaced by the frame zero-padded to their count ("f_###.png").
std::filesystem::path frame_file(const std::filesystem::path& pattern, int frame);

/// Writes `camera` as a camera file (a one-keyframe path, readable by read_camera_path and
/// pasteable into a scene), atomically. Throws std::runtime_error.
void write_camera_file(const meshing::Camera& camera, const std::filesystem::path& path);

}  // namespace rad::io
