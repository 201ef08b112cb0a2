// write_vtk: a HexMesh as legacy VTK, ASCII or BINARY.
//
// With a VTK source of the same variant whose hexes were not relabeled
// (io/reorient_hexes.h), the source bytes with only moved points'
// coordinates replaced (%.17g in ASCII; big-endian values of the file's own
// POINTS type in BINARY, so a float file stores the moved point rounded to
// float). Otherwise POINTS, CELLS and CELL_TYPES of the hexes and boundary
// quads (types 12 and 9), plus a POINT_DATA "fixed" array when some vertices
// are locked (so they stay locked when read back), as text or as big-endian
// binary. Other elements of a source are not written: io/element_loss.h says
// which, and the front ends refuse such a write unless asked to drop them.
//
// binary: -1 = the source's variant (ASCII for a non-VTK source), 0 = ASCII,
// 1 = BINARY. Throws hexframe::Error when the variant asked for differs from a
// VTK source's: the file's data sections are not rewritten in another
// encoding, and dropping them would lose data. Returns the bytes.
#pragma once

#include <string>

#include "hexframe/mesh/hex_mesh.h"

namespace hexframe {

std::string write_vtk(const HexMesh& mesh, int binary = -1);

}  // namespace hexframe
