// Cameras and exposure shared by every picture of a solution (no rendering here).
#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "rad/io/image.h"
#include "rad/io/tone_map.h"

namespace rad::io {
namespace {
constexpr double kPi = 3.14159265358979323846;
}  // namespace

void check_camera(const meshing::Camera& c) {
  const Vec3 dir = c.look_at - c.eye;
  if (!is_finite(c.eye) || !is_finite(c.look_at) || !is_finite(c.up) || !(length(dir) > 0))
    throw std::runtime_error("camera '" + c.name + "': eye and look_at must be distinct points");
  if (!(length(cross(dir, c.up)) > 1e-12 * length(dir) * length(c.up)))
    throw std::runtime_error("camera '" + c.name + "': up must not be parallel to the view");
  if (!(c.fov_deg > 0 && c.fov_deg < 180))
    throw std::runtime_error("camera '" + c.name + "': fov_deg must be in (0, 180)");
}

double solution_exposure_scale(const BakedSolution& solution) {
  std::vector<double> lum;
  lum.reserve(solution.cell_radiosity.size());
  for (const Rgb& b : solution.cell_radiosity) lum.push_back(luminance(b / kPi));
  return auto_exposure_scale(std::move(lum));
}

meshing::Camera find_camera(const BakedSolution& solution, const std::string& name) {
  for (const meshing::Camera& c : solution.cameras)
    if (c.name == name) return c;
  std::ostringstream msg;
  msg << "no camera named '" << name << "'";
  if (solution.cameras.empty()) {
    msg << " (the solution has no cameras)";
  } else {
    msg << " (cameras:";
    for (std::size_t i = 0; i < solution.cameras.size(); ++i)
      msg << (i ? ", '" : " '") << solution.cameras[i].name << "'";
    msg << ")";
  }
  throw std::runtime_error(msg.str());
}

meshing::Camera default_camera(const BakedSolution& solution, double aspect) {
  meshing::Camera c;
  c.name = "default";
  c.fov_deg = 45;
  c.up = {0, 1, 0};
  if (solution.points.empty()) {
    c.eye = {0, 0, -1};
    c.look_at = {0, 0, 0};
    return c;
  }
  Vec3 lo = solution.points.front(), hi = lo;
  for (const Vec3& p : solution.points) {
    lo = {std::min(lo.x, p.x), std::min(lo.y, p.y), std::min(lo.z, p.z)};
    hi = {std::max(hi.x, p.x), std::max(hi.y, p.y), std::max(hi.z, p.z)};
  }
  const Vec3 centre = (lo + hi) * 0.5;
  double radius = 0.5 * length(hi - lo);
  if (!(radius > 0)) radius = 1;
  // Looking along +z with y up: the classic Cornell-box view (its open side faces -z).
  // Back off until the bounding sphere fits the narrower of the two view angles.
  const double half_v = 0.5 * c.fov_deg * kPi / 180;
  const double a = aspect > 0 && std::isfinite(aspect) ? aspect : 1.0;
  const double half_h = std::atan(std::tan(half_v) * a);
  const double half = std::min(half_v, half_h);
  const double distance = radius / std::sin(half);
  c.look_at = centre;
  c.eye = centre - Vec3{0, 0, distance};
  return c;
}

}  // namespace rad::io
