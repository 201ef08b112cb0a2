// read_inp: an Abaqus input file (.inp) into a HexMesh.
//
// Input : the file's bytes and its name (for messages).
// Read  : *NODE (id, x, y, z; ids any positive order), *ELEMENT with
//         TYPE=C3D8, C3D8R, C3D8I (and their H/T variants: any C3D8 type with 8
//         nodes) as hexes in Abaqus's order (= mesh/numbering.h), *NSET and
//         *ELSET (ids, set names, or GENERATE first, last, step). Each
//         *ELEMENT block of hexes is one hex tag (1, 2, ... in file order).
//         TYPE=SFM3D4 surface elements (4 nodes) are boundary quads.
//         Other element types are kept, and the nodes of 3D ones (types
//         starting with C3D, DC3D, F3D, AC3D) are locked. A node set named
//         "fixed" in any case (*NSET, *NODE NSET=, or an element set of that
//         name) locks its nodes, like the VTK "fixed" flag. Every other
//         keyword block is kept byte for byte in `source`; coordinate spans run
//         from x to the end of z.
// Throws hexframe::Error "name:line N: cause" on malformed input: a number
// that does not parse, an element with too few nodes or an unknown node, a
// node or element id given twice (parts with their own numbering are not
// supported), a set naming an unknown set, and a file whose last line has no
// line end or whose last data line continues (a cut file). Cost O(file size).
#pragma once

#include <string>

#include "hexframe/mesh/hex_mesh.h"

namespace hexframe {

HexMesh read_inp(const std::string& bytes, const std::string& name);

}  // namespace hexframe
