// make_frame_stage: the paper's local-frame optimization (docs/FRAME_ENERGY.md).
//
// Unknowns: the center c_h of every hex, the position of every movable
// boundary vertex (Surface, Feature, and Corner when the boundary mode is
// Features) and one scalar a per Feature vertex. Each hex h has six frame
// vectors v_{h,lf} = c_{neighbour across lf} - c_h, or f - c_h across a
// boundary face (f: mean of that face's four vertices). One iteration:
//   1. target lengths L_{h,lf} from the current mesh (hex extents between
//      opposite face centers, smoothed along frame lines, floored);
//   2. minimize the linearized, dimensionless energy
//        w_o E_o + w_s E_s + w_align E_align + E_conformity + w_reg E_reg
//      (in each dot product one factor is the current mesh's unit frame
//      direction; lengths are the targets), a sparse SPD system (lower
//      triangle stored) solved by linear_solve (diagonal-preconditioned CG,
//      warm-started);
//   3. rebuild: the interior vertices by least squares between the paper's
//      rule "vertex = mean of its hexes' solved centers" (plus the current
//      mesh's smoothed offset from that rule, so a mesh whose centers do not
//      move stays put) and "the new hex centers are the solved ones"
//      (Options::frame_rebuild_weight); boundary vertices take their solved
//      positions, projected back onto the reference (Surface: its patch,
//      Feature: its curve, Corner: its input position). Fixed (and, in
//      Corners mode, Corner) vertices never move. With frame_step_control,
//      moves that would invert a valid hex are shortened when that helps.
// Repeats until no hex is inverted, Options::max_iter is reached, the
// inverted count has not gone down in 3 iterations, at most
// Options::frame_handoff_fraction of the hexes are left inverted (a few on a
// big mesh: the untangle stage finishes them locally, while each iteration
// here is a whole-mesh solve), or the progress callback returns false. The stage returns the best iterate
// (fewest inverted hexes, then highest min SJ) of those it computed, so a
// stage that ran at least once reports what the method did (the pipeline,
// not the stage, keeps the input when that is worse).
// Options: w_orthogonality, w_straightness, w_align, alpha, beta,
// w_regularization, max_iter, frame_length_smoothing, frame_length_floor,
// frame_solver_tolerance, frame_rebuild_weight, frame_surface_smoothing,
// frame_step_control, frame_handoff_fraction, boundary.mode.
// Bad input: classes or topology of another mesh throw hexframe::Error; a
// mesh whose edges all have zero length is returned unchanged with a note.
// Cancellation: besides the per-iteration report, StageInput::progress is
// polled with Progress::poll set every 4096 hexes or nodes while the system
// is built and assembled and at every CG iteration; false stops the stage
// inside the iteration (cancelled; it returns its best completed iterate,
// or the input unchanged). StageResult::solver_iterations has the CG
// iterations of each iteration's frame solve.
// Threads (Options::threads; the wasm build is serial): the hexes' local
// systems, their scatter into the matrix (by column blocks, every entry in
// hex order), the closest-point queries and CG's matrix product
// (optimize/linear_solve.h) run on a worker pool; the result has the same
// bits on any number of threads.
// Cost per iteration O(hexes) to assemble plus the CG solve (O(nnz) per CG
// iteration; on the Gmsh flange meshes 66-74 iterations at any size).
// Memory: the system is stored as one triangle; a whole `--method frame`
// run peaks at 2.6 GB RSS for 949k hexes (2.7 KB per hex, mesh included).
// Files: frame_terms.h (the unknowns, targets and energy terms),
// frame_system.h (the sparse system: pattern, assembly, solve, rebuild,
// step control), frame_stage.cpp (the iteration and frame_energies).
#pragma once

#include <Eigen/Core>
#include <memory>
#include <vector>

#include "hexframe/optimize/stage.h"

namespace hexframe {

std::unique_ptr<Stage> make_frame_stage();

// The frame energies of the mesh with its vertices at `points`, for tests
// and diagnostics. Frame vectors as above, with centers = mean of the eight
// vertices and boundary-face centers = mean of the four.
//   orthogonality: eq. 1 as printed, sum over hexes, cross-direction pairs
//     and both signs of <v_i, v_j>^2 (units: length^4);
//   orthogonality_cos: the same on unit vectors (dimensionless);
//   straightness: eq. 2, sum of (<v_i-/|v_i-|, v_i+/|v_i+|> + 1)^2;
//   align: E_align as printed, sum over boundary faces of
//     (<(f - c)/|f - c|, n> - 1)^2, n the reference normal at f;
//   linearized: the value, at the current unknowns, of the quadratic energy
//     the stage would minimize from this mesh (all terms, weighted).
// Zero-length frame vectors contribute nothing to the normalized terms.
struct FrameEnergies {
  double orthogonality = 0;
  double orthogonality_cos = 0;
  double straightness = 0;
  double align = 0;
  double linearized = 0;
};
FrameEnergies frame_energies(const StageInput& in, const std::vector<Eigen::Vector3d>& points);

}  // namespace hexframe
