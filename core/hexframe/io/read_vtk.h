// read_vtk: legacy VTK ASCII UNSTRUCTURED_GRID into a HexMesh.
//
// Versions 2.0 to 5.1 headers, POINTS of any type name case (float, double,
// FLOAT), CRLF, cell type 12 (other cell types are kept in `source` and their
// vertices locked when 3D). POINT_DATA and CELL_DATA are kept byte for byte;
// a POINT_DATA scalar named "fixed" locks vertices where it is nonzero.
// Throws hexframe::Error "name:line N: ..." on malformed input.
#pragma once

#include <string>

#include "hexframe/mesh/hex_mesh.h"

namespace hexframe {

HexMesh read_vtk(const std::string& bytes, const std::string& name);

}  // namespace hexframe
