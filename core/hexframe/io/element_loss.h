// What a conversion would lose: element kinds the target format's writer
// cannot carry.
//
// elements_lost(mesh, target) lists the element records of `mesh`'s source
// file that a write in format `target` leaves out, as "tetrahedra (12),
// lines (3)", or "" when nothing is lost. Writing to the source's own format
// keeps every record (the source's bytes or parsed model are re-emitted), so
// it loses nothing unless the hexes were relabeled (then the MEDIT and VTK
// writers write a new file from the mesh). A write in another format keeps
// the hexes and boundary quads (every writer carries those) and loses
// SourceFile::other_elements. Tags (references, physical groups) are not
// element records and are not listed. Cost: O(number of kinds).
//
// note_other_element(src, kind, n) adds n records of `kind` to
// src.other_elements (merging with an entry of the same kind); readers call it.
#pragma once

#include <cstddef>
#include <string>

#include "hexframe/mesh/hex_mesh.h"

namespace hexframe {

std::string elements_lost(const HexMesh& mesh, Format target);
void note_other_element(SourceFile& src, const std::string& kind, std::size_t n);

}  // namespace hexframe
