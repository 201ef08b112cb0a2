// make_untangle_stage: removes inverted hexes with an elliptic barrier.
//
// Energy (Garanzha, Kaporin, Kudryavtseva, Protais, Ray, Sokolov 2021, in
// its 3D form): for every hex h and each of its nine Verdict frames k (eight
// corner tetrahedra and the centre frame, optimize/hex_jacobian.h),
//   J = M_k / s_h                       (s_h: the hex's target edge length)
//   f = tr(J^T J) / chi(det J)^(2/3) + lambda (det^2 J + 1) / chi(det J)
//   chi(D) = (D + sqrt(eps^2 + D^2)) / 2,
// finite for inverted frames while eps > 0. Because Verdict's scaled
// Jacobian is the minimum of the same nine frames' scaled determinants,
// positive determinants on all nine frames are exactly "SJ > 0".
// s_h is the mean, over the hex's vertices, of their mean incident edge
// length when the stage starts (so graded meshes keep their grading).
// Minimization: block Gauss-Seidel, one vertex at a time in index order
// (deterministic, no threads), a 3x3 Newton step (eigenvalues of the
// Hessian made positive) restricted to the vertex's allowed directions, with
// a backtracking line search on the vertex's energy. Interior vertices move
// freely, Surface vertices in the patch's tangent plane and Feature vertices
// along the curve tangent, then are projected back onto the reference
// surface (the line search judges the projected point); Corner and Fixed
// vertices never move. eps follows the paper's schedule: after each outer
// iteration, sigma = max(1 - E/E_prev, 0.1), mu = (1 - sigma) chi(dmin, eps),
// eps = 2 sqrt(mu (mu - dmin)) if dmin < mu, else a floor (dmin: the
// smallest frame determinant).
// Stops (StageResult::note says which) when no hex is inverted and the
// smallest frame determinant is at least Options::untangle_min_det or eps is
// at its floor; after untangle_max_iter outer iterations; when no progress is
// made; or when StageInput::progress returns false (cancelled). A mesh with
// nothing inverted is returned unchanged. Options: untangle_max_iter,
// untangle_sweeps (vertex sweeps per outer iteration), untangle_lambda,
// untangle_min_det. Cost per sweep O(hexes).
#pragma once

#include <memory>

#include "hexframe/optimize/stage.h"

namespace hexframe {

std::unique_ptr<Stage> make_untangle_stage();

}  // namespace hexframe
