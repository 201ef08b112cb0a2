// read_vtk: legacy VTK UNSTRUCTURED_GRID, ASCII or BINARY, into a HexMesh.
//
// BINARY files hold big-endian values (as the format says); their POINTS
// must be float or double. The source is then marked binary and big-endian,
// its coordinate spans are byte offsets, and `model` holds a VtkLayout.
//
// Versions 2.0 to 5.1 headers, POINTS of any type name case (float, double,
// FLOAT), CRLF, cell type 12 (other cell types are kept in `source` and their
// vertices locked when 3D). POINT_DATA and CELL_DATA are kept byte for byte;
// a POINT_DATA scalar named "fixed" locks vertices where it is nonzero.
// Throws hexframe::Error "name:line N: ..." on malformed input ("byte N" for
// bad binary values), including a file cut inside a block or a keyword.
#pragma once

#include <string>

#include "hexframe/mesh/hex_mesh.h"

namespace hexframe {

// What a BINARY source's writer needs besides the spans.
struct VtkLayout {
  int coord_bytes = 8;  // bytes per coordinate: 4 (float) or 8 (double)
};

HexMesh read_vtk(const std::string& bytes, const std::string& name);

}  // namespace hexframe
