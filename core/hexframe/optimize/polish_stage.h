// make_polish_stage: raises the worst hexes by moving one vertex at a time,
// only where hexes are bad.
//
// Work queue, not sweeps: a hex is "bad" when its Verdict scaled Jacobian
// is below the bad level, max(polish_sj_threshold, global min + 0.02); the
// level follows the minimum up (never down, at most 1). The queue starts
// with the vertices that may move (Interior, Surface, Feature, not locked)
// of the bad hexes. Each round visits the queued vertices worst first (by
// the lowest SJ among their hexes, then by index), greedily coloured in that
// order so that no two vertices of one colour share a hex; a moved vertex
// queues the vertices of its hexes that are still bad and the "stuck"
// vertices of the others; a vertex of a bad hex that cannot move is stuck
// and queues the vertices of its hexes once (its neighbours may make room),
// then waits until a neighbour moves. Hexes that become bad as the level
// rises join the queue. polish_worst_fraction is not used.
// Per vertex v the objective is a soft minimum, of sharpness beta
// (polish_softmin_beta), of the scaled determinants of the hex frames that
// depend on v (optimize/hex_jacobian.h; Verdict's SJ is their hard minimum):
//   S(x) = -1/beta log sum_i exp(-beta q_i(x)).
// The vertex tries steps along the gradient of S (restricted to the tangent
// plane of its patch for Surface vertices, to the curve tangent for Feature
// vertices, then projected back onto the reference surface), first of twice
// its last accepted step (at most polish_step times its mean edge length),
// halved up to 12 times (2 after a first accepted step, 3 when the vertex
// was stuck at its last visit); up to 3 accepted
// steps per visit. A step is accepted only when, with the exact SJ of every
// incident hex (the 5 frames that use v recomputed, bit-identical to
// hex_scaled_jacobian):
//   - the lowest SJ among them does not decrease, and
//   - no incident hex with SJ > 0 drops to SJ <= 0, and
//   - no incident hex's edge ratio (shortest / longest edge) falls below
//     min(its ratio before, Options::min_edge_ratio), and
//   - the lowest SJ or S rises.
// S also holds one term per incident hex, its edge ratio times bad level /
// min_edge_ratio, so that the direction turns away from collapsing edges
// (the SJ cannot see them; docs/UNTANGLE_POLISH.md).
// So every accepted move is monotone in the local minimum: the global
// minimum SJ never decreases and the inverted count never increases, also
// when the input is still tangled (up to a 1e-13 tie tolerance, never below
// the starting minimum). Fixed and locked vertices never move; Corner
// vertices move only when released: when the rounds stall below
// polish_sj_threshold (polish_release, BoundaryMode::Features), the Corner
// and Feature vertices of the worst hexes slide on their nearest patch, then
// their boundary vertices may leave the surface within 0.9 x
// max_boundary_deviation x diagonal (optimize/boundary_release.h), then
// the soft-min sharpens to beta 100 (docs/UNTANGLE_POLISH.md). Trial points lie on a lattice of 2^-30 of the
// diagonal, so results do not depend on the mesh's scale.
// Threads (Options::threads, 0 = all cores; the wasm build is serial): the
// vertices of one colour go to a worker pool (util/worker_pool.h) in small
// ranges (they share no hex; the reference surface is thread-safe, as its
// contract says); the round's sort keys, its sort (util/parallel_sort.h)
// and colour 0's visits, which start while the later colours are still
// being assigned (analysis/vertex_colouring.h), use the pool too. The
// result does not depend on the thread count or on which thread visits
// which vertex.
// Stops when the queue is empty or nothing moved in a round (and nothing is
// left to release); when three rounds in a row raise the global minimum by
// less than polish_tol and lower the bad hexes' deficit below the level by
// less than 5% (or polish_tol); after polish_max_iter rounds; or when
// StageInput::progress (called after every round with the min SJ and
// inverted count) returns false. A perfect grid does not move.
// Cost per round O(queued vertices x their hexes) plus an O(hexes) scan
// (minimum, deficit, level).
// Mean phase (polish_mean_sweeps > 0, a valid mesh, after the min phase):
// sweeps of the same rounds whose per-vertex objective is the sum over its
// hexes of a soft minimum (beta = polish_softmin_beta) of each hex's nine
// frames; a step is accepted when that sum rises by more than 1e-6 and no
// incident hex's SJ falls below min(its SJ, L) (L the min phase's final bad
// level), nor below the global minimum the phase started from, so the
// minimum the min phase secured stays. The same edge-ratio bound holds;
// Surface and Feature vertices slide on their patch and curve as above.
// Up to 3 accepted steps per visit in the first sweep, 1 in the later ones.
// The first sweep visits every movable vertex, each later one the vertices
// of the hexes of the visits that gained more than 5e-4 in the sweep
// before. Ends after polish_mean_sweeps sweeps, when that set is empty, or
// when a sweep raises the mean SJ by less than polish_tol (its own budget:
// polish_max_iter bounds the min phase only; progress counts the two
// phases' rounds together, out of their sum).
// Files: polish_objective.h (what is measured around a vertex: frames and
// their gradients, the edge-ratio guard, the soft minima), polisher.h (the
// state, a vertex's visit, a round), polish_stage.cpp (the min phase with
// its releases, the mean phase).
#pragma once

#include <memory>

#include "hexframe/optimize/stage.h"

namespace hexframe {

std::unique_ptr<Stage> make_polish_stage();

}  // namespace hexframe
