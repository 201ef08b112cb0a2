// mirrored_hexes: how many hexes are inverted only because their vertex list
// is in the mirror order, and whether that makes the whole mesh mirrored.
//
// A hex counts when its scaled Jacobian is <= 0 and that of the same
// corners in kMirrorOrder (mesh/numbering.h) is > 0. A mesh is mirrored when
// at least kMirroredFraction of its hexes count: then the file follows the
// other handedness (or was mirrored without renumbering), and optimizing it
// would move every vertex, boundary included, to "untangle" hexes whose
// geometry is fine; io/reorient_hexes.h is the fix. Cost: up to two SJ
// evaluations per hex, one thread.
#pragma once

#include <vector>

#include <Eigen/Core>

#include "hexframe/mesh/hex_mesh.h"

namespace hexframe {

inline constexpr double kMirroredFraction = 0.9;

int mirrored_hexes(const HexMesh& mesh);
// Stops as soon as more than 1 - kMirroredFraction of the hexes do not
// count, so a valid mesh costs a tenth of a pass.
bool mesh_is_mirrored(const HexMesh& mesh);

}  // namespace hexframe
