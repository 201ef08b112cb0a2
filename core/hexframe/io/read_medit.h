// read_medit: INRIA MEDIT .mesh (ASCII) into a HexMesh.
//
// Accepts "Dimension 3" and "Dimension" with 3 on the next line, CRLF line
// ends, a missing End, "Quadrilaterals" and the non-standard "Quads", and
// skips sections it does not use (kept byte for byte in `source`). Indices
// are 1-based in the file. hex_tags and quad_tags are the references.
// Throws hexframe::Error "name:line N: ..." on malformed input.
#pragma once

#include <string>

#include "hexframe/mesh/hex_mesh.h"

namespace hexframe {

HexMesh read_medit(const std::string& bytes, const std::string& name);

}  // namespace hexframe
