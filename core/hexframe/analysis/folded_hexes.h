// folded_hexes: hexes that cannot be made valid while their boundary stays on
// its surface.
//
// A hex is folded on a patch when two of its boundary faces share an edge and
// lie on the same surface patch (BoundaryClasses::quad_patch: no feature edge
// separates them). At both ends of that edge, the corner's three edges then
// run along the patch: while those vertices stay on the surface, the corner's
// scaled Jacobian is 0 on a plane and within about (edge length x curvature)
// of 0 on a curved patch, below 0 where the surface is concave seen from the
// volume. Only moving the boundary off the surface (or remeshing) changes
// that; Gmsh's subdivision of a tetrahedron with two faces on one surface
// makes such hexes.
// Input : a mesh, its topology and boundary classes (quad_patch per boundary
//         quad; quads with patch -1 never count).
// Output: the folded hexes' indices, ascending. Cost O(hexes).
#pragma once

#include <vector>

#include "hexframe/analysis/boundary.h"
#include "hexframe/analysis/topology.h"
#include "hexframe/mesh/hex_mesh.h"

namespace hexframe {

std::vector<int> folded_hexes(const HexMesh& mesh, const HexTopology& topo, const BoundaryClasses& classes);

}  // namespace hexframe
