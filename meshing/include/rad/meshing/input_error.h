#pragma once
// InputError lives in core/ (rad/core/input_error.h); the meshing name is kept for its users.
#include "rad/core/input_error.h"

namespace rad::meshing {
using core::InputError;
}  // namespace rad::meshing
