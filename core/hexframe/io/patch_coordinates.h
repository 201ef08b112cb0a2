// patch_coordinates: the source file's bytes with moved vertices rewritten.
//
// Input : a mesh whose `source` is set and holds one CoordSpan per vertex.
// Output: the source bytes, where every vertex whose position differs from
//         source->points has its span replaced: text spans by "x y z" printed
//         with %.17g (exact round trip of doubles), binary spans by three
//         doubles in the source's byte order. Unmoved vertices and every other
//         byte are copied as they were, so a mesh that did not move comes out
//         byte-identical. Cost O(file size).
#pragma once

#include <string>

#include "hexframe/mesh/hex_mesh.h"

namespace hexframe {

// `separator` goes between a text triple's numbers (", " for Abaqus).
std::string patch_coordinates(const HexMesh& mesh, const char* separator = " ");

// "x y z" with %.17g each, the text every writer uses for a coordinate triple.
std::string format_point(const Eigen::Vector3d& p, const char* separator = " ");

// The three doubles of p in the given byte order, into out[0..24): what a
// binary MSH or VTK coordinate triple holds.
void point_bytes(const Eigen::Vector3d& p, bool big_endian, char out[24]);

// Appends the decimal text of `value` to `out` (the writers' integers).
void append_int(std::string& out, long long value);

}  // namespace hexframe
