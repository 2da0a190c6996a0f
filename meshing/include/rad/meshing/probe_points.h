#pragma once
// Points at which a value is asked for (`radiosity reference --points`): a position and
// the normal of the side it is seen from, read from CSV.
#include <filesystem>
#include <vector>

#include "rad/meshing/vec3.h"

namespace rad::meshing {

struct ProbePointRow {
  Vec3 position;  ///< scene units
  Vec3 normal;    ///< as written (not normalised)
  int line = 0;   ///< 1-based line in the file, for messages
};

/// Reads `x,y,z,nx,ny,nz` rows. An optional first line that is exactly that header, blank
/// lines and lines starting with '#' are skipped; spaces around fields are allowed.
/// Throws InputError naming the file and line for a row without six fields, a field that
/// is not a finite number, a zero normal, a file that cannot be read, or a file with no
/// point at all.
std::vector<ProbePointRow> read_probe_points(const std::filesystem::path& path);

}  // namespace rad::meshing
