#pragma once
// Moved to io/ (rad/io/lightmap.h); the viewer names are kept for its users.
#include "rad/io/lightmap.h"

namespace rad::viewer {
using namespace rad::io;
}  // namespace rad::viewer
