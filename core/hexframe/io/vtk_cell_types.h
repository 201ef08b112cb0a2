// The VTK cell types shared by the legacy and XML readers: how many points
// each has, what a message calls them, and which are 3D cells other than
// the 8-node hexahedron (their points are locked). Type numbers are VTK's vtkCellType.h values.
#pragma once

#include <string>

namespace hexframe {

constexpr int kVtkVariable = -1;
constexpr int kVtkUnknown = -2;

// Number of points of VTK cell type `type` (kVtkVariable for polygons,
// polylines, polyhedra and arbitrary-order cells; kVtkUnknown if VTK has no such
// type).
inline int vtk_cell_nodes(long long type) {
  switch (type) {
    case 0: return 0;            // empty cell
    case 1: return 1;            // vertex
    case 3: return 2;            // line
    case 5: return 3;            // triangle
    case 8: case 9: return 4;    // pixel, quad
    case 10: return 4;           // tetra
    case 11: case 12: return 8;  // voxel, hexahedron
    case 13: return 6;           // wedge
    case 14: return 5;           // pyramid
    case 15: return 10;          // pentagonal prism
    case 16: return 12;          // hexagonal prism
    case 21: return 3;           // quadratic edge
    case 22: return 6;           // quadratic triangle
    case 23: return 8;           // quadratic quad
    case 24: return 10;          // quadratic tetra
    case 25: return 20;          // quadratic hexahedron
    case 26: return 15;          // quadratic wedge
    case 27: return 13;          // quadratic pyramid
    case 28: return 9;           // biquadratic quad
    case 29: return 27;          // triquadratic hexahedron
    case 30: return 6;           // quadratic-linear quad
    case 31: return 12;          // quadratic-linear wedge
    case 32: return 18;          // biquadratic-quadratic wedge
    case 33: return 24;          // biquadratic-quadratic hexahedron
    case 34: return 7;           // biquadratic triangle
    case 35: return 4;           // cubic line
    case 37: return 19;          // triquadratic pyramid
    case 2: case 4: case 6: case 7: case 36: case 42: return kVtkVariable;
    default:
      if (type >= 68 && type <= 81) return kVtkVariable;  // Lagrange and Bezier cells
      return kVtkUnknown;
  }
}

// What a cell type is called in a message about cells a conversion drops
// (io/element_loss.h).
inline std::string vtk_kind(long long type) {
  switch (type) {
    case 1: return "vertices";
    case 3: return "lines";
    case 5: return "triangles";
    case 10: return "tetrahedra";
    case 13: return "wedges";
    case 14: return "pyramids";
    case 42: return "polyhedra";
    default: return "cells of VTK type " + std::to_string(type);
  }
}

// 3D cells other than the 8-node hexahedron: their points are locked.
inline bool vtk_cell_is_other_3d(long long type) {
  switch (type) {
    case 10: case 11: case 13: case 14: case 15: case 16: case 24: case 25: case 26:
    case 27: case 29: case 31: case 32: case 33: case 37: case 42:
    case 71: case 72: case 73: case 74: case 78: case 79: case 80: case 81:
      return true;
    default:
      return false;
  }
}

}  // namespace hexframe
