#pragma once
// Moved to io/ (rad/io/export.h); the viewer names are kept for its users.
#include "rad/io/export.h"

namespace rad::viewer {
using namespace rad::io;
}  // namespace rad::viewer
