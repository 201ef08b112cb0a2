// build_topology: face adjacency, boundary quads and vertex incidence of a hex mesh.
//
// Input : a validated HexMesh (indices in range).
// Output: HexTopology with
//   hex_neighbor[h][lf]  the hex across local face lf of h, or -1 on the boundary
//                        (lf follows mesh/numbering.h: 2d / 2d+1 are the -/+ ends
//                        of frame direction d);
//   boundary             one BoundaryQuad per boundary face: owning hex, its lf, and
//                        the four vertices oriented outward;
//   hex_boundary[h][lf]  index into `boundary`, or -1 for interior faces;
//   vert_hex_start/vert_hexes   vertex -> incident hexes (CSR, sorted by hex);
//   vert_hex_corner      parallel to vert_hexes: the local corner (0..7) of the
//                        vertex in that hex, so mesh.hexes[vert_hexes[i]][vert_hex_corner[i]] == v;
//   vert_is_boundary     1 for vertices on a boundary quad.
// Throws hexframe::Error naming `name` when a face is shared by more than two
// hexes (non-manifold). Cost O(n log n) in the hex count (sort of face keys).
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "hexframe/mesh/hex_mesh.h"

namespace hexframe {

struct BoundaryQuad {
  int hex = -1;
  int lf = -1;
  std::array<int, 4> verts{};  // outward counter-clockwise
};

struct HexTopology {
  std::vector<std::array<int, 6>> hex_neighbor;
  std::vector<std::array<int, 6>> hex_boundary;
  std::vector<BoundaryQuad> boundary;
  std::vector<int> vert_hex_start;  // size nverts + 1
  std::vector<int> vert_hexes;
  std::vector<std::uint8_t> vert_hex_corner;  // parallel to vert_hexes
  std::vector<std::uint8_t> vert_is_boundary;

  int nboundary() const { return static_cast<int>(boundary.size()); }
  int vert_nhexes(int v) const { return vert_hex_start[v + 1] - vert_hex_start[v]; }
};

HexTopology build_topology(const HexMesh& mesh, const std::string& name = "mesh");

// The edges of the mesh as sorted vertex pairs (a < b), each once. O(n log n).
std::vector<std::array<int, 2>> mesh_edges(const HexMesh& mesh);

}  // namespace hexframe
