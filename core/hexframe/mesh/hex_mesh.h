// HexMesh: the in-memory model every reader fills and every stage works on.
//
// points   all vertices of the file, dense 0-based, in file order (a sparse or
//          unordered tag numbering is kept by the reader in `source`).
// hexes    8-node hexahedra, local order of mesh/numbering.h, 0-based indices.
// hex_tags one region/reference/physical tag per hex (0 where the file has none).
// quads    boundary quads the file lists itself (MEDIT Quadrilaterals, Gmsh
//          type 3), with quad_tags; used to split the boundary into regions.
// locked   per vertex, 1 = must not move (a node shared with a non-hex 3D
//          element, or a VTK "fixed" flag). Empty means none is locked.
// source   the file as read, so that a writer of the same format copies every
//          byte it does not change (lossless output). Null for meshes built in
//          memory.
//
// Unreferenced vertices are allowed and are never moved.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace hexframe {

enum class Format { Unknown, Msh, Medit, Vtk, Vtu, Inp, Exodus };

// Where a vertex's coordinates sit in the source bytes, so they can be
// overwritten in place. For text: [offset, offset + length) holds "x y z"
// (separated as the file had them). For binary: offset of three doubles.
struct CoordSpan {
  std::size_t offset = 0;
  std::size_t length = 0;
};

// The file a mesh came from. Writers of the same format and variant copy
// `bytes` and replace only the spans of vertices that moved.
struct SourceFile {
  std::string path;
  Format format = Format::Unknown;
  std::string bytes;                   // the whole file as read
  bool binary = false;                 // binary coordinates (else text)
  bool big_endian = false;             // binary byte order
  int msh_version_major = 0;           // 2 or 4, for MSH
  int msh_version_minor = 0;           // 2, 0 or 1
  std::vector<CoordSpan> coord_spans;  // one per vertex
  std::vector<Eigen::Vector3d> points; // positions as read, to tell what moved
  // Format-specific parsed model (e.g. MshModel), for writers that re-emit
  // another version or mode of the same format. May be null.
  std::shared_ptr<const void> model;
  // Element records of kinds HexMesh does not hold (all but 8-node hexes
  // and 4-node quads), per kind in order of first appearance, e.g.
  // {"tetrahedra", 12}: what a writer of another format would drop
  // (io/element_loss.h). Every reader fills it; MEDIT sections hexframe
  // skips count here too.
  std::vector<std::pair<std::string, std::size_t>> other_elements;
  // The hexes' local order was changed after reading (reorient_hexes), so a
  // writer must not copy the source's element records.
  bool hexes_relabeled = false;
};

struct HexMesh {
  std::vector<Eigen::Vector3d> points;
  std::vector<std::array<int, 8>> hexes;
  std::vector<int> hex_tags;
  std::vector<std::array<int, 4>> quads;
  std::vector<int> quad_tags;
  std::vector<std::uint8_t> locked;
  std::shared_ptr<const SourceFile> source;

  int nverts() const { return static_cast<int>(points.size()); }
  int nhexes() const { return static_cast<int>(hexes.size()); }
  bool vert_is_locked(int v) const { return !locked.empty() && locked[v] != 0; }
  // The eight corner positions of hex h.
  std::array<Eigen::Vector3d, 8> hex_corners(int h) const {
    std::array<Eigen::Vector3d, 8> c;
    for (int lv = 0; lv < 8; ++lv) c[lv] = points[hexes[h][lv]];
    return c;
  }
};

// Throws hexframe::Error naming `name` on: a vertex index out of range, a
// non-finite coordinate, a hex with a repeated vertex, two hexes with the same
// vertex set. (Faces shared by more than two hexes are refused by
// build_topology.) Cost O(n) (hexes bucketed by their smallest vertex).
void validate_mesh(const HexMesh& mesh, const std::string& name);

}  // namespace hexframe
