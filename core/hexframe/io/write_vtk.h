// write_vtk: a HexMesh as legacy VTK ASCII. With a VTK source, the source
// bytes with only moved points' coordinates replaced (%.17g); otherwise
// POINTS, CELLS and CELL_TYPES of the hexes, plus a POINT_DATA "fixed" array
// when some vertices are locked (so they stay locked when read back).
// Returns the bytes.
#pragma once

#include <string>

#include "hexframe/mesh/hex_mesh.h"

namespace hexframe {

std::string write_vtk(const HexMesh& mesh);

}  // namespace hexframe
