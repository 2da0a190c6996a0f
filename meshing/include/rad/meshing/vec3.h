#pragma once
// Vec3 and Rgb live in core/ (rad/core/vec3.h); the meshing names are kept for its users.
#include "rad/core/vec3.h"

namespace rad::meshing {
using core::cross;
using core::dot;
using core::is_finite;
using core::length;
using core::normalized;
using core::Rgb;
using core::Vec3;
}  // namespace rad::meshing
