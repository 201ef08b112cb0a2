// explain_inverted: why each hex left inverted could not be fixed under the
// options given, for the report (issue 17: "the report lists each remaining
// inverted hex with the reason").
//
// Input : the mesh, its topology and boundary classes, the final points,
//         the per-hex SJ of those points, whether Corner vertices could move
//         (BoundaryMode::Features with the release rules on), and per vertex
//         its distance from the reference surface together with the bound
//         (absolute lengths; bound < 0: no bound).
// Output: one InvertedHex per hex with SJ <= 0, ascending, with the first
//         reason that applies:
//   Pinned     a frame with det <= 0 whose vertices cannot move at all
//              (Fixed vertices, or Corner vertices that may not slide): no
//              option short of freeing the boundary changes it;
//   Folded     two faces on one surface patch (analysis/folded_hexes.h):
//              valid only once the boundary leaves the surface;
//   AtBound    a boundary vertex of the hex is within 10 % of the deviation
//              bound: more --max-boundary-deviation may help;
//   NotReached none of these: the stages stopped (iterations, time, no
//              progress) before fixing it.
// Cost O(hexes).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "hexframe/analysis/boundary.h"
#include "hexframe/analysis/topology.h"
#include "hexframe/mesh/hex_mesh.h"
#include "hexframe/optimize/options.h"

namespace hexframe {

std::vector<InvertedHex> explain_inverted(const HexMesh& mesh, const HexTopology& topo,
                                          const BoundaryClasses& classes,
                                          const std::vector<Eigen::Vector3d>& points,
                                          const std::vector<double>& sj, bool corners_move,
                                          const std::vector<double>& vert_deviation, double bound);

// Whether some frame of hex h (Verdict's nine) with SJ <= 0 has only
// vertices with still[v] != 0: no move of the other vertices changes it.
// The untangler stops a pass when every inverted hex has one.
bool has_still_inverted_frame(const HexMesh& mesh, const std::vector<Eigen::Vector3d>& points, int h,
                              const std::vector<std::uint8_t>& still);

}  // namespace hexframe
