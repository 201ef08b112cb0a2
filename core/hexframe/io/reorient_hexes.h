// reorient_hexes: renumber every hex of a mirrored mesh to the mirror local
// order, a relabel of each hex's own vertex list (no vertex moves, no
// connectivity between hexes changes).
//
// A file whose hexes all list their vertices in the mirror order of
// mesh/numbering.h (a mesh written by a left-handed convention, or mirrored
// without renumbering) has every hex inverted (SJ -1 for a cube) although
// its geometry is fine; see analysis/mirrored_hexes.h for the test. The
// mirror (kMirrorOrder of mesh/numbering.h) swaps local vertices 1 <-> 3 and
// 5 <-> 7, so a mirrored cube becomes a valid one.
//
// Every hex of `mesh.hexes` is relabeled, and so are the hex records of the
// source: for MSH the parsed model's type-5 blocks (decoded first when a
// binary source left them in its bytes), so an MSH write re-emits the model
// with every other section; for MEDIT and VTK the source is marked
// hexes_relabeled, so their writers write a new file from the mesh (and
// io/element_loss.h lists what that leaves out). Cost O(hexes).
#pragma once

#include "hexframe/mesh/hex_mesh.h"
#include "hexframe/mesh/numbering.h"

namespace hexframe {

void reorient_hexes(HexMesh& mesh);

}  // namespace hexframe
