// write_inp: a HexMesh as an Abaqus input file (.inp).
//
// With an .inp source (hexes not relabeled by io/reorient_hexes.h), the
// source bytes with only moved nodes' coordinates replaced ("x, y, z", %.17g
// each). Otherwise a new file: *HEADING, *NODE (ids 1..n), one *ELEMENT,
// TYPE=C3D8 block per hex tag (ELSET=TAG<t>, ids 1..m in hex order),
// the boundary quads as one *ELEMENT, TYPE=SFM3D4, ELSET=BOUNDARY block (ids
// after the hexes), and an *NSET, NSET=FIXED of the locked nodes, so that
// read_inp reads the quads back and locks the nodes again. A source's other
// elements are not written (io/element_loss.h names them; the front ends
// refuse the loss).
// binary: Abaqus input is text only; 1 throws hexframe::Error.
#pragma once

#include <string>

#include "hexframe/mesh/hex_mesh.h"

namespace hexframe {

std::string write_inp(const HexMesh& mesh, int binary = -1);

}  // namespace hexframe
