// The local numbering of a hexahedron, drawn once.
//
//          7 -------- 6          local faces (lf), outward-oriented:
//         /|         /|            0 x-: 0 4 7 3     1 x+: 1 2 6 5
//        / |        / |            2 y-: 0 1 5 4     3 y+: 3 7 6 2
//       4 -------- 5  |            4 z-: 0 3 2 1     5 z+: 4 5 6 7
//       |  3 ------|- 2
//       | /        | /           reference corners: 0 (-1,-1,-1) 1 (1,-1,-1)
//       |/         |/            2 (1,1,-1) 3 (-1,1,-1), then 4..7 the same
//       0 -------- 1             at z = +1: vertex i is joined to i + 4.
//
// Gmsh (element type 5), VTK (cell type 12) and MEDIT (Hexahedra) all use
// this order, so readers and writers copy vertex lists without permuting.
// Faces 2d and 2d+1 are opposite: they carry the hex's frame direction d
// (x = 0, y = 1, z = 2), with lf 2d the "-" end and 2d+1 the "+" end.
#pragma once

#include <array>

namespace hexframe {

// kHexFaces[lf] lists the four local vertices of face lf, counter-clockwise
// seen from outside the hex.
inline constexpr std::array<std::array<int, 4>, 6> kHexFaces = {{
    {0, 4, 7, 3}, {1, 2, 6, 5}, {0, 1, 5, 4}, {3, 7, 6, 2}, {0, 3, 2, 1}, {4, 5, 6, 7}}};

// kHexEdges[le]: the twelve edges as pairs of local vertices.
inline constexpr std::array<std::array<int, 2>, 12> kHexEdges = {{
    {0, 1}, {1, 2}, {2, 3}, {3, 0}, {4, 5}, {5, 6}, {6, 7}, {7, 4}, {0, 4}, {1, 5}, {2, 6}, {3, 7}}};

// kHexCornerFrame[lv] = {a, b, c}: the three neighbours of corner lv whose
// edge vectors, in this order, form Verdict's right-handed corner frame.
inline constexpr std::array<std::array<int, 3>, 8> kHexCornerFrame = {{
    {1, 3, 4}, {2, 0, 5}, {3, 1, 6}, {0, 2, 7}, {7, 5, 0}, {4, 6, 1}, {5, 7, 2}, {6, 4, 3}}};

// kMirrorOrder: the mirror local order (the reference cube reflected in the
// plane x = y: 1 <-> 3, 5 <-> 7). A hex listed as kMirrorOrder of a valid
// hex is inverted at every frame; io/reorient_hexes.h undoes it.
inline constexpr std::array<int, 8> kMirrorOrder = {0, 3, 2, 1, 4, 7, 6, 5};

}  // namespace hexframe
