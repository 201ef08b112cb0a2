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
// Minimization: block Gauss-Seidel, a 3x3 Newton step per vertex
// (eigenvalues of the Hessian made positive) restricted to the vertex's
// allowed directions, with a backtracking line search on the vertex's
// energy. A sweep colours its vertices greedily in index order so that no
// two of a colour share a hex, and visits the colours in turn, the vertices
// of one colour over a worker pool (Options::threads; the wasm build is
// serial); the result does not depend on the thread count. Only a region moves:
// the hexes with an inverted frame grown by Options::untangle_rings layers
// (one more layer after every 4 outer iterations without progress); later
// sweeps of an outer iteration revisit only neighbours of vertices that
// moved. eps follows the paper's schedule: after each outer iteration,
// sigma = max(1 - E/E_prev, 0.1), mu = (1 - sigma) chi(dmin, eps),
// eps = 2 sqrt(mu (mu - dmin)) if dmin < mu, else a floor (dmin: the
// smallest frame determinant).
// Boundary: a first pass pins every boundary vertex (a sliding vertex can
// park on the rim of its patch, where the projection stops it, and flatten
// a hex for good). If inversions remain, a second pass from that result
// lets Surface vertices move in their patch's tangent plane and Feature
// vertices along their curve, projected back onto the reference surface
// after every step (the line search judges the projected point; a step the
// projection cuts by more than a quarter is shortened). If inversions still
// remain (BoundaryMode::Features, untangle_rescue), a boundary rescue
// (the levels of optimize/boundary_release.h) releases, near the
// remaining inverted hexes only, first the Corner
// vertices (slide on their nearest patch), then the Feature vertices (leave
// their curve onto a patch), then every boundary vertex (off the surface,
// within 0.9 x max_boundary_deviation x diagonal), one more pass per level,
// each kept only if better; the note says what was released. With
// Options::untangle_rescue_slide off, corners and features never slide: the
// off-surface level takes the Surface vertices only, and a last level lets
// corners and features leave their point or curve within the same bound
// of where they are. Fixed and locked vertices never move.
// Stops (StageResult::note says which) as soon as no hex is inverted (polish
// improves quality afterwards); after untangle_max_iter outer iterations
// per pass; after 20 outer iterations without fewer inverted hexes or a 1 %
// rise of dmin (10 in the pinned pass when a sliding pass follows; the
// rescue's last level runs its whole budget); as soon as
// the pass is stuck: every inverted hex has an inverted frame of vertices
// the pass cannot move, or, while the boundary stays on the surface, is
// folded on a patch (analysis/folded_hexes.h), so only a later pass can
// help; or when StageInput::progress (called after every outer iteration)
// returns false. It returns the best iterate seen (fewest
// inverted, then highest min SJ), so it never ends with more inverted hexes
// than it started with. A mesh with nothing inverted is returned unchanged.
// Options: untangle_max_iter, untangle_sweeps (sweeps per outer iteration),
// untangle_lambda, untangle_rings. Cost per sweep O(hexes in the region);
// when it works, the note ends with its vertex solves (sweep visits, all passes).
#pragma once

#include <memory>

#include "hexframe/optimize/stage.h"

namespace hexframe {

std::unique_ptr<Stage> make_untangle_stage();

}  // namespace hexframe
