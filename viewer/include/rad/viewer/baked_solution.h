#pragma once
// Moved to io/ (rad/io/baked_solution.h); the viewer names are kept for its users.
#include "rad/io/baked_solution.h"

namespace rad::viewer {
using namespace rad::io;
}  // namespace rad::viewer
