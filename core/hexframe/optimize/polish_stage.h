// make_polish_stage: raises the worst hexes by moving one vertex at a time.
//
// Active region, rebuilt every sweep: the "bad" hexes (Verdict scaled
// Jacobian below Options::polish_sj_threshold, or among the worst
// polish_worst_fraction of all hexes), every hex sharing a vertex with one,
// and the vertices of those hexes that may move (Interior, Surface, Feature).
// Sweeps visit them worst first (by the lowest SJ among their hexes, then by
// index: deterministic, no threads).
// Per vertex v the objective is a soft minimum, of sharpness beta
// (polish_softmin_beta), of the scaled determinants of the hex frames that
// depend on v (optimize/hex_jacobian.h; Verdict's SJ is their hard minimum):
//   S(x) = -1/beta log sum_i exp(-beta q_i(x)).
// The vertex tries steps along the gradient of S (restricted to the tangent
// plane of its patch for Surface vertices, to the curve tangent for Feature
// vertices, then projected back onto the reference surface), first of length
// polish_step times its mean edge length, halved up to 12 times; up to 3
// accepted steps per visit. A step is accepted only when, with the exact SJ
// of every incident hex:
//   - the lowest SJ among them does not decrease, and
//   - no incident hex with SJ > 0 drops to SJ <= 0, and
//   - the lowest SJ or S rises.
// So every accepted move is monotone in the local minimum: the global
// minimum SJ never decreases and the inverted count never increases, also
// when the input is still tangled (up to a 1e-13 tie tolerance, never below
// the starting minimum). Fixed and locked vertices never move; Corner
// vertices move only when released: when the sweeps stall below
// polish_sj_threshold (polish_release, BoundaryMode::Features), the Corner
// and Feature vertices of the worst hexes slide on their nearest patch, then
// their boundary vertices may leave the surface within 0.9 x
// max_boundary_deviation x diagonal, then the soft-min sharpens to beta 100
// (docs/UNTANGLE_POLISH.md). Trial points lie on a lattice of 2^-30 of the
// diagonal, so results do not depend on the mesh's scale.
// Stops when no vertex moved in a sweep (and nothing is left to release); when two sweeps in a row raise
// neither the global minimum SJ nor the mean SJ of the worst
// polish_worst_fraction of hexes by polish_tol; after polish_max_iter
// sweeps; or when StageInput::progress (called after every sweep with the
// min SJ and inverted count) returns false. A perfect grid does not move.
// Cost per sweep O(active vertices x their hexes).
#pragma once

#include <memory>

#include "hexframe/optimize/stage.h"

namespace hexframe {

std::unique_ptr<Stage> make_polish_stage();

}  // namespace hexframe
