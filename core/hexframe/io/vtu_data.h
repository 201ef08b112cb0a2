// vtu_data: the binary blocks of VTK XML DataArrays, both ways.
//
// A block is a header of UInt32 or UInt64 words (`header_bytes` 4 or 8, in
// the file's byte order) and the array's bytes:
//   uncompressed: [nbytes] then nbytes of data;
//   zlib:         [nblocks, block_size, last_block_size, csize_1..csize_n]
//                 then the n zlib streams; each inflates to block_size bytes,
//                 the last to last_block_size (block_size when that is 0).
// Inline ("binary") and base64-appended blocks are base64 text; writers
// encode the header and the data either as one base64 stream or as two
// (VTK and meshio do both), and base64_decode reads both (each 4-character
// group decodes on its own, '=' padding may end any group).
//
// Errors throw hexframe::Error with the message prefix given by the caller
// (the file and the place of the array). Inflating needs zlib: without it
// (HEXFRAME_HAVE_ZLIB unset, the wasm build) a compressed block throws
// "zlib-compressed VTU needs a build with zlib". Cost O(block size).
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

namespace hexframe {

// Decodes base64 text (ASCII whitespace ignored). Returns false on a
// character outside the alphabet or a group cut short.
bool base64_decode(std::string_view text, std::string* out);
std::string base64_encode(std::string_view bytes);

struct VtuBlockFormat {
  int header_bytes = 4;        // 4 (UInt32) or 8 (UInt64)
  bool little_endian = true;   // the VTKFile byte_order
  bool compressed = false;     // vtkZLibDataCompressor
};

// The array bytes of the block at the start of `block`; *used is set to the
// block's length (header included). `where` prefixes error messages.
std::string vtu_block_decode(std::string_view block, const VtuBlockFormat& format,
                             const std::string& where, std::size_t* used);

// The block (header and data) holding `data`. Compressed: blocks of
// `block_size` bytes, zlib level 6, deterministic for one zlib version.
// `header_apart`: the header and the data as two base64 streams (only with
// base64; the raw bytes are the same either way).
struct VtuEncoded {
  std::string header;
  std::string data;  // after the header: the array bytes or the zlib streams
};
VtuEncoded vtu_block_encode(std::string_view data, const VtuBlockFormat& format,
                            std::size_t block_size, const std::string& where);

// An unsigned header word of `size` bytes in the given byte order.
std::uint64_t vtu_word(const char* p, int size, bool little_endian);
void vtu_put_word(std::string& out, std::uint64_t value, int size, bool little_endian);

bool vtu_have_zlib();

}  // namespace hexframe
