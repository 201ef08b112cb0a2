// run_pipeline: the stages in order, with the never-worse guard.
//
// Input : mesh (connectivity and input points), options, optional boundary
//         classes and reference surface (null: the core classifies the
//         boundary and uses the input boundary as reference), progress.
// Output: `points` holds the result (the input's positions when the guard
//         kept them), and the Report describes every stage.
// Order for method "auto": frame; untangle only if hexes are still inverted;
// polish. A single method runs that stage alone. Never worse: if the result
// has a lower min SJ or more inverted hexes than the input, or a boundary
// vertex beyond max_boundary_deviation, the input is kept (kept_input).
#pragma once

#include <Eigen/Core>
#include <vector>

#include "hexframe/analysis/boundary.h"
#include "hexframe/analysis/reference_surface.h"
#include "hexframe/mesh/hex_mesh.h"
#include "hexframe/optimize/options.h"

namespace hexframe {

Report run_pipeline(const HexMesh& mesh, std::vector<Eigen::Vector3d>& points,
                    const Options& options, const ProgressFn& progress,
                    const BoundaryClasses* classes, const ReferenceSurface* surface);

}  // namespace hexframe
