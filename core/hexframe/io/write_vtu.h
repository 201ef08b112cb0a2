// write_vtu: a HexMesh as VTK XML UnstructuredGrid (.vtu).
//
// With a VTU source, the source bytes with only the Points array changed,
// in the source's own layout: ascii points have their "x y z" replaced
// (%.17g); raw uncompressed appended points have their bytes replaced in
// place; base64 or zlib-compressed points are re-encoded as one block (same
// header type, byte order, block size and base64 split as the source), and
// when an appended block changes length the offset="N" of the arrays after it
// are shifted. Float32 points store the moved coordinates rounded to float.
// Nothing changes when no point moved (byte-identical output).
// Otherwise (no VTU source, or its hexes were relabeled by
// io/reorient_hexes.h) a new file: little-endian, UInt64 headers, Float64
// points, Int64 connectivity and offsets, the hexes then the boundary quads
// (types 12 and 9), plus a PointData UInt8 "fixed" when some vertices are
// locked; base64 inline ("binary") or ascii. A source's other elements are
// not written (io/element_loss.h names them; the front ends refuse the loss).
//
// binary: -1 = the source's variant (binary for a non-VTU source), 0 = ascii,
// 1 = binary. A variant other than a VTU source's throws hexframe::Error
// (its other arrays would not follow). Re-encoding compressed points in a
// build without zlib throws "zlib-compressed VTU needs a build with zlib".
#pragma once

#include <string>

#include "hexframe/mesh/hex_mesh.h"

namespace hexframe {

std::string write_vtu(const HexMesh& mesh, int binary = -1);

}  // namespace hexframe
