#pragma once
// Surface-to-surface view factors (what thermal engineers use View3D for): the form
// factors of the element hierarchy summed up to the scene's named surfaces.
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "rad/meshing/hierarchy.h"
#include "rad/meshing/scene.h"
#include "rad/solver/form_factors.h"

namespace rad::solver {

struct ViewFactorMatrix {
  std::vector<std::string> surfaces;  ///< Scene::surfaces names, in order
  std::vector<double> area;           ///< per surface, scene units^2 (sum of its elements)
  /// F[i][j] = F(surface i -> surface j) = (1 / A_i) sum_{p in i} A_p sum_{e in j} F_pe,
  /// the fraction of the diffuse energy leaving i that reaches j, obstructed by every
  /// other surface of the scene. 0 for a surface without area.
  std::vector<std::vector<double>> F;
  uint64_t rays_cast = 0;
  double seconds = 0;  ///< wall time of the rows, BVH build included
};

/// Every patch's row with the engine for `settings`, summed per surface. Rows run in
/// parallel (the caller's task arena).
ViewFactorMatrix compute_view_factors(const meshing::Scene& scene,
                                      const meshing::Hierarchy& hierarchy,
                                      const FormFactorSettings& settings);

/// CSV: a header `surface,<name>,...`, then one line per surface `<name>,F_i0,F_i1,...`
/// (9 significant digits; names quoted when they hold a comma, quote or newline).
/// Written atomically (meshing::write_atomically). Throws std::runtime_error on I/O errors.
void write_view_factors_csv(const ViewFactorMatrix& m, const std::filesystem::path& path);

}  // namespace rad::solver
