// write_medit: a HexMesh as MEDIT .mesh. With a MEDIT source, the source bytes
// with only moved vertices' coordinates replaced (%.17g); otherwise vertices,
// hexahedra and quadrilaterals with their references. Returns the bytes.
#pragma once

#include <string>

#include "hexframe/mesh/hex_mesh.h"

namespace hexframe {

std::string write_medit(const HexMesh& mesh);

}  // namespace hexframe
