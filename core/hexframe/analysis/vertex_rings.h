// vertex_rings: the vertices around a set of hexes.
//
// Input : a mesh, its topology, some hexes (indices, any order, repeats
//         allowed) and a ring count.
// Output: per vertex, 1 when it is a vertex of one of the hexes or can be
//         reached from one in at most `rings` steps through a shared hex
//         (each ring adds the vertices of every hex touching the region),
//         else 0.
// The optimizer's stages work on such regions around inverted hexes; the
// Gmsh path counts what the untangler could release there.
// Cost O(vertices + hexes touched per ring); no allocation per ring beyond
// the frontier.
#pragma once

#include <cstdint>
#include <vector>

#include "hexframe/analysis/topology.h"
#include "hexframe/mesh/hex_mesh.h"

namespace hexframe {

std::vector<std::uint8_t> vertex_rings(const HexMesh& mesh, const HexTopology& topo,
                                       const std::vector<int>& hexes, int rings);

}  // namespace hexframe
