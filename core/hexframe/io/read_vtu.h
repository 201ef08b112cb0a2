// read_vtu: VTK XML UnstructuredGrid (.vtu) into a HexMesh.
//
// Input : the file's bytes and its name (for messages). One <Piece>. Arrays
//         in any of VTK's layouts: format="ascii", format="binary" (base64
//         inline) or format="appended" (<AppendedData> raw or base64), each
//         uncompressed or zlib-compressed (compressor="vtkZLibDataCompressor";
//         header_type UInt32, the default, or UInt64; byte_order Little- or
//         BigEndian). Points must be Float32 or Float64 with 3 components.
// Output: points, hexes (cell type 12, VTK's order = mesh/numbering.h),
//         quads (type 9); the points of other 3D cells are locked, and so are
//         points where a PointData array named "fixed" is nonzero (as the
//         legacy reader does). Every other cell, PointData, CellData and
//         FieldData stays in `source` byte for byte; `model` holds a VtuModel
//         so that write_vtu re-encodes only the Points array.
// Throws hexframe::Error "name:line N: cause" for the XML and for values in
// text ("byte N" for raw appended data) on malformed or truncated input: the
// XML must close (</VTKFile>), every block must lie inside the file, and
// every count must agree. A compressed array in a build without zlib throws
// "zlib-compressed VTU needs a build with zlib". Cost O(file size).
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "hexframe/io/vtu_data.h"
#include "hexframe/mesh/hex_mesh.h"

namespace hexframe {

// Where the Points array sits and how it is encoded, for write_vtu.
struct VtuModel {
  enum class Layout { Ascii, Inline, Appended };
  Layout layout = Layout::Ascii;
  VtuBlockFormat block;          // header size, byte order, compression
  bool base64 = false;           // Inline, or Appended with encoding="base64"
  bool header_apart = false;     // base64: header and data encoded separately
  std::size_t block_size = 0;    // compressed: the source's block size
  int coord_bytes = 8;           // 4 (Float32) or 8 (Float64)
  // The encoded Points block in the file: base64 text (Inline, without the
  // surrounding whitespace) or the appended block's bytes or text.
  std::size_t begin = 0, end = 0;
  // Appended arrays after the Points block: their offset="N" attribute value
  // (the digits' span in the file) and N, shifted when the block changes size.
  struct Offset {
    std::size_t value_begin = 0, value_end = 0;
    unsigned long long offset = 0;
  };
  std::vector<Offset> later_offsets;
};

HexMesh read_vtu(const std::string& bytes, const std::string& name);

}  // namespace hexframe
