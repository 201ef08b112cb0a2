// write_exodus: a HexMesh as an Exodus II file, through libexodusii.
//
// With an Exodus source (hexes not relabeled by io/reorient_hexes.h), the
// source file with only the coordinates rewritten (ex_put_coord on a copy; a
// file storing floats gets the moved coordinates rounded to float);
// byte-identical when nothing moved. Otherwise a new file (double
// coordinates): one HEX8 block per hex tag (id = the tag, 1 for tag 0, hexes
// in mesh order within a block) and a node set 1 named "fixed" of the locked
// nodes; boundary quads and a source's other elements are not written
// (io/element_loss.h names them; the front ends refuse the loss). binary is
// ignored (Exodus is binary). Throws hexframe::Error without libexodusii, or
// when the library fails.
#pragma once

#include <string>

#include "hexframe/mesh/hex_mesh.h"

namespace hexframe {

std::string write_exodus(const HexMesh& mesh);

}  // namespace hexframe
