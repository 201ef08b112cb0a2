// msh_model_from_mesh: an MSH 4.1 model for a mesh that has no MSH source,
// for write_msh.
//
// msh_model_from_mesh(mesh): one volume entity per hex tag, one surface
// entity per quad tag (positive tags also become physical groups of the same
// number; others share a fresh entity tag), all nodes in one block on the
// first entity, elements numbered 1.. (hexes, then quads), entity boxes from
// their nodes. Does not throw. O(n log n).
#pragma once

#include "hexframe/io/msh_model.h"
#include "hexframe/mesh/hex_mesh.h"

namespace hexframe {

MshModel msh_model_from_mesh(const HexMesh& mesh);

}  // namespace hexframe
