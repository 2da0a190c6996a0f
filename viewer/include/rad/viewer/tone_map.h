#pragma once
// Moved to io/ (rad/io/tone_map.h); the viewer names are kept for its users.
#include "rad/io/tone_map.h"

namespace rad::viewer {
using namespace rad::io;
}  // namespace rad::viewer
