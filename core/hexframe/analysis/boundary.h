// classify_boundary: sort boundary vertices into the paper's S / F / C classes.
//
// Input : mesh, its topology, and BoundaryOptions (feature angle in degrees,
//         mode). Output: BoundaryClasses, per vertex a class and an entity id,
//         per boundary quad a surface patch id.
//   mode Features: a boundary edge is a feature when the dihedral angle between
//         its two boundary quads' normals exceeds feature_angle_deg, or when the
//         quads lie in different tagged regions (HexMesh::quads/quad_tags, or
//         the owning hexes' tags differ). Vertices on exactly two feature
//         edges of one chain are F; vertices where feature lines meet, end or
//         turn sharply are C; other boundary vertices are S.
//   mode Corners: every boundary vertex is C (the paper's experiments).
//   mode Fixed:   every boundary vertex is Fixed.
// Locked vertices (HexMesh::locked) are Fixed in every mode; unreferenced
// vertices are Fixed too. Patches are the connected sets of boundary quads
// bounded by feature edges; curves are feature chains between corners.
// Cost O(n log n).
#pragma once

#include <cstdint>
#include <vector>

#include "hexframe/analysis/topology.h"
#include "hexframe/mesh/hex_mesh.h"

namespace hexframe {

enum class VertClass : std::uint8_t { Interior = 0, Surface = 1, Feature = 2, Corner = 3, Fixed = 4 };
enum class BoundaryMode { Features, Corners, Fixed };

struct BoundaryOptions {
  BoundaryMode mode = BoundaryMode::Features;
  double feature_angle_deg = 35.0;
};

struct BoundaryClasses {
  std::vector<VertClass> vert_class;  // per vertex
  // Surface: the patch id; Feature: the curve id; otherwise -1.
  std::vector<int> vert_entity;
  std::vector<int> quad_patch;  // per HexTopology::boundary quad
  int npatches = 0;
  int ncurves = 0;
};

BoundaryClasses classify_boundary(const HexMesh& mesh, const HexTopology& topo,
                                  const BoundaryOptions& options);

}  // namespace hexframe
