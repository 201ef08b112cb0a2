// run_pipeline: the stages in order, with the never-worse guard.
//
// Input : mesh (connectivity and input points), options, optional boundary
//         classes and reference surface (null: the core classifies the
//         boundary and uses the input boundary as reference), progress.
// Output: `points` holds the result (the input's positions when the guard
//         kept them), and the Report describes every stage.
// Order for method "auto": frame; untangle only if hexes are still inverted;
// polish. A single method runs that stage alone.
// Auto policy for the frame stage (docs/FRAME_ENERGY.md "Auto policy"): it
// always runs on an input with an inverted hex (the paper's method is the
// core of untangling). On an input with no inverted hex it runs only when at
// least half of the interior vertices have 8 hexes (a structured or block
// mesh, where it can regularize); on an irregular mesh (Gmsh tet-subdivision
// meshes are mostly irregular) it is skipped with the note "not run: ...",
// because there its straight frame lines do not exist and it only costs
// time (bench/results/experiments.md). Either way the guard below still rolls back a
// stage that makes the mesh worse. Never worse: if the result is worse than
// the input by quality_order.h (more hexes inverted or collapsed, else more
// inverted, else a lower min SJ), or has a boundary vertex beyond
// max_boundary_deviation, the input is kept (kept_input). A result with
// fewer inverted hexes and no new collapsed one is returned even when its
// min SJ is lower.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "hexframe/analysis/boundary.h"
#include "hexframe/analysis/reference_surface.h"
#include "hexframe/analysis/topology.h"
#include "hexframe/mesh/hex_mesh.h"
#include "hexframe/optimize/options.h"

namespace hexframe {

// `topology`: the mesh's, when the caller has built it (read_mesh), or null.
Report run_pipeline(const HexMesh& mesh, std::vector<Eigen::Vector3d>& points,
                    const Options& options, const ProgressFn& progress,
                    const BoundaryClasses* classes, const ReferenceSurface* surface,
                    const HexTopology* topology = nullptr);

}  // namespace hexframe
