// read_exodus: an Exodus II file (.exo, .e; Cubit/Coreform, SEACAS) into a
// HexMesh, through Debian's libexodusii (an optional component: without it,
// HEXFRAME_HAVE_EXODUS unset, every call throws "Exodus II needs a build with
// libexodusii").
//
// Input : the file's bytes and its name (for messages). The library reads
//         files, so the bytes go to a private temporary file first.
// Output: points (3D coordinates, as doubles whatever the file stores),
//         hexes from element blocks of type HEX8 / HEX / HEXAHEDRON with 8
//         nodes (Exodus's order = mesh/numbering.h), hex_tags the block id.
//         Nodes of other 3D blocks (TETRA, WEDGE, PYRAMID, HEX20, HEX27, ...)
//         and of a node set named "fixed" (any case) are locked. `source`
//         keeps the file's bytes (node sets, side sets, variables, maps, names
//         all stay); coordinate spans hold the node index (length 0), as
//         write_exodus rewrites coordinates through the library.
// Throws hexframe::Error "name:byte N: ..." when the netCDF header does not
// fit the file (io/check_netcdf.h, checked before the library sees it);
// "name: ..." when the header does not hold what libexodusii would read
// into fixed buffers (a block's connect<k> or elem_type, the variables'
// value counts, ex_open's one-value attributes: damaged files made the
// library overrun them), when the library cannot read the file (netCDF
// names no place), or on a block whose nodes are out of range.
#pragma once

#include <string>

#include "hexframe/mesh/hex_mesh.h"

namespace hexframe {

HexMesh read_exodus(const std::string& bytes, const std::string& name);

// True when this build has Exodus II support.
bool have_exodus();

}  // namespace hexframe
