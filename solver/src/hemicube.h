#pragma once
// The hemicube form-factor engine (Cohen & Greenberg 1985), its pixels traced with Embree
// instead of rasterised: internal to the solver, reached through make_form_factor_engine.
#include <memory>
#include <vector>

#include "rad/meshing/hierarchy.h"
#include "rad/solver/form_factors.h"

namespace rad::solver::detail {

/// Exact delta form factors of one hemicube of `res` pixels along the top face's edge
/// (res even, >= 2): the form factor from the differential area at the cube's centre to
/// each pixel (Lambert's contour integral over the pixel square, not the usual
/// cos/(pi r^4) midpoint value), so they sum to 1 over the five faces up to rounding, and
/// are then scaled to sum to 1 in double. `top` is res x res (row-major, [iy * res + ix],
/// the face z = 1 over [-1,1]^2); `side` is res x res/2 ([iz * res + ia], the face x = 1,
/// a = y in [-1,1], z in [0,1]); the other three sides are `side` rotated about z.
struct HemicubeDeltas {
  int res = 0;
  std::vector<double> top, side;
};
HemicubeDeltas hemicube_deltas(int res);

/// The engine: at every element centroid of the shooting patch (weight A_e / A_p: the
/// midpoint rule over the shooter) a hemicube about the patch normal, rotated about it by
/// a random angle per (seed, patch, element), each pixel traced to its closest hit among
/// the scene's elements. F_pj = sum over placements of weight * sum of the deltas of the
/// pixels whose closest hit is element j's front. Hits on a back face, and on elements of
/// the patch's own polygon, are dropped (the energy is absorbed there or was never sent).
std::unique_ptr<FormFactorEngine> make_hemicube_engine(const meshing::Hierarchy& hierarchy,
                                                       const FormFactorSettings& settings);

}  // namespace rad::solver::detail
