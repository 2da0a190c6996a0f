#pragma once
// Surface-to-surface view factors (what thermal engineers use View3D for): the form
// factors of the element hierarchy summed up to the scene's named surfaces.
#include <cstdint>
#include <filesystem>
#include <functional>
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
  RowVisibilityStats visibility;  ///< how the pairs got their visibility (raycast)
  double seconds = 0;  ///< wall time of the rows, BVH build included
};

/// Checks that need no reference: row sums (1 for a surface of a closed scene) and
/// reciprocity, |A_i F_ij - A_j F_ji| / max(A_i F_ij, A_j F_ji) over the pairs whose
/// larger side is above 1e-9 of the smaller area (and weighted by the exchange).
struct ViewFactorChecks {
  double max_row_sum = 0, min_row_sum = 0;  ///< over surfaces with area
  double max_reciprocity_error = 0, weighted_reciprocity_error = 0;
  std::string worst_pair[2];
};
ViewFactorChecks view_factor_checks(const ViewFactorMatrix& m);

/// Enclosure correction for a closed scene (View3D's and EnergyPlus's practice): the
/// exchange matrix G_ij = A_i F_ij is made symmetric ((G + G^T) / 2) and then scaled
/// symmetrically, G_ij <- G_ij / sqrt(r_i r_j) with r_i = sum_j G_ij / A_i, until every
/// row sums to 1 within `tolerance`: reciprocity and closure both hold, zeros stay zero,
/// entries stay non-negative. Surfaces without area are left out. `iterations` (may be
/// null) receives the sweeps taken. Meant for closed scenes only: an open one has rows
/// below 1 by nature, and scaling them up would be wrong.
ViewFactorMatrix enclosure_corrected(const ViewFactorMatrix& m, double tolerance = 1e-12,
                                     int* iterations = nullptr);

/// Every patch's row with the engine for `settings`, summed per surface. Rows run in
/// parallel (the caller's task arena).
/// `progress` (may be empty) is called from the calling thread with (rows done, rows).
ViewFactorMatrix compute_view_factors(const meshing::Scene& scene,
                                      const meshing::Hierarchy& hierarchy,
                                      const FormFactorSettings& settings,
                                      const std::function<void(int, int)>& progress = {});

/// CSV: a header `surface,area,<name>,...`, then one line per surface
/// `<name>,A_i,F_i0,F_i1,...` (A_i in scene units^2; 9 significant digits; names quoted
/// when they hold a comma, quote or newline).
/// Written atomically (meshing::write_atomically). Throws std::runtime_error on I/O errors.
void write_view_factors_csv(const ViewFactorMatrix& m, const std::filesystem::path& path);

}  // namespace rad::solver
