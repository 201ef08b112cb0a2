// read_msh: Gmsh MSH 2.2, 4.0 and 4.1, ASCII and binary, into a HexMesh.
//
// Input : the file's bytes and its name (for messages).
// Output: a HexMesh whose points are all nodes (dense, in file order), hexes
//         the 8-node hexahedra (type 5), hex_tags their volume entity (4.x) or
//         first (physical) tag (2.2), quads the 4-node quadrangles (type 3) with
//         their entity/physical tag, locked the nodes of any other 3D element
//         (so hex-dominant meshes optimize only their hexes). `source` keeps
//         every byte and a parsed MshModel so write_msh is lossless.
// Throws hexframe::Error "name:line N: ..." (ASCII) or "name:byte N: ..."
// (binary) on malformed input; declared counts are checked against the
// remaining size before any allocation.
#pragma once

#include <string>

#include "hexframe/mesh/hex_mesh.h"

namespace hexframe {

HexMesh read_msh(const std::string& bytes, const std::string& name);
// The same, taking the bytes over as SourceFile::bytes instead of copying
// them (a whole file less of fresh memory; `bytes` is left empty on success).
HexMesh read_msh(std::string&& bytes, const std::string& name);

}  // namespace hexframe
