// What a conversion would lose: element kinds the target format's writer
// cannot carry, and the one refusal every front end uses.
//
// elements_lost(mesh, target) lists the element records of `mesh` that a
// write in format `target` leaves out, as "tetrahedra (12), lines (3)", or ""
// when nothing is lost. Writing to the source's own format keeps every record
// (the source's bytes or parsed model are re-emitted), so it loses nothing
// unless the hexes were relabeled (then every writer but MSH writes a new
// file from the mesh). A write in another format keeps the hexes, keeps the
// boundary quads except in Exodus II (its writer holds hexes only:
// "boundary quadrangles (N)" is listed), and loses
// SourceFile::other_elements. Tags (references, physical groups) are not
// element records and are not listed. Cost: O(number of kinds).
//
// refuse_element_loss(mesh, target, out) throws hexframe::Error "OUT: a(n)
// FORMAT file written by hexframe cannot hold IN's KINDS (...)" when
// elements_lost is not empty; api.h's writers call it unless
// WriteOptions::drop_unsupported.
//
// note_other_element(src, kind, n) adds n records of `kind` to
// src.other_elements (merging with an entry of the same kind); readers call it.
#pragma once

#include <cstddef>
#include <string>

#include "hexframe/mesh/hex_mesh.h"

namespace hexframe {

std::string elements_lost(const HexMesh& mesh, Format target);
void refuse_element_loss(const HexMesh& mesh, Format target, const std::string& out);
void note_other_element(SourceFile& src, const std::string& kind, std::size_t n);

}  // namespace hexframe
