// write_msh: a HexMesh as Gmsh MSH, losslessly.
//
// version: 0 = the source's (4.1 when the mesh has no MSH source), 22, 40, 41.
// binary : -1 = the source's (text when none), 0, 1.
// Same version and mode as the source: the source bytes with only the moved
// nodes' coordinates replaced (%.17g in text). Another version or mode: the
// source's parsed model re-emitted (entities, physical names, periodic links,
// every element and data section kept). No MSH source: one volume entity with
// the hexes and the quads. Returns the file's bytes.
#pragma once

#include <string>

#include "hexframe/io/file_io.h"
#include "hexframe/mesh/hex_mesh.h"

namespace hexframe {

std::string write_msh(const HexMesh& mesh, int version = 0, int binary = -1);

// The same bytes, handed to `sink` in pieces: a binary source written in its
// own version and mode goes out in pieces of about 1 MB from one reused
// buffer (no copy of the file in memory); anything else as one piece.
void write_msh_to(const HexMesh& mesh, int version, int binary, const ByteSink& sink);

}  // namespace hexframe
