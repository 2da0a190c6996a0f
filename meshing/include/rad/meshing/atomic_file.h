#pragma once
// write_atomically lives in core/ (rad/core/atomic_file.h); the meshing name is kept.
#include "rad/core/atomic_file.h"

namespace rad::meshing {
using core::write_atomically;
}  // namespace rad::meshing
