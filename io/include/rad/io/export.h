#pragma once
// Meshes for other tools: the baked solution as vertex-coloured meshes.
#include <filesystem>

#include "rad/io/baked_solution.h"

namespace rad::io {

/// Vertex-coloured PLY (binary little endian): x y z, float radiosity_r/g/b (W/m^2)
/// and uchar red/green/blue (sRGB after exposure). Atomic.
void export_ply(const BakedSolution& solution, const std::filesystem::path& path,
                double exposure_ev);

}  // namespace rad::io
