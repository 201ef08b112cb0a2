// classify_boundary: sort boundary vertices into the paper's S / F / C classes.
//
// Input : mesh, its topology (build_topology of the same mesh), and
//         BoundaryOptions (feature angle in degrees, mode). Geometry is read
//         from mesh.points. Output: BoundaryClasses, per vertex a class and an
//         entity id, per boundary quad a surface patch id, and the feature
//         edges with their curve ids.
// Feature edges (computed in every mode, so patches and curves exist for the
// reference surface even when the vertex classes ignore them): a boundary
// edge is a feature when
//   - the dihedral angle between its two boundary quads' normals (cross
//     product of the quad diagonals, outward) exceeds feature_angle_deg;
//     a degenerate quad (zero normal) never makes an angle feature;
//   - the two quads lie in different tagged regions: their tags in
//     HexMesh::quads/quad_tags differ (a boundary quad is matched to a file
//     quad by its sorted vertex set; "not listed in the file" counts as a
//     region of its own, so the rim of a partly listed boundary is a feature;
//     quads without quad_tags have tag 0), or the owning hexes' hex_tags differ;
//   - it is non-manifold: not exactly two boundary quads share it.
// Patches are the connected sets of boundary quads across non-feature edges.
// A boundary vertex on 0 feature edges is S (entity: its patch; a vertex
// touching several patches without a feature edge, possible only at a
// non-manifold vertex, takes the smallest patch id); on exactly two feature
// edges is F, unless the feature line turns there by more than
// feature_angle_deg from straight; on 1, >= 3, or a sharp turn it is C.
// Curves are the chains of feature edges between C vertices (a closed loop
// without a corner is one curve).
//   mode Features: the classes above (the default).
//   mode Corners: every boundary vertex is C (the paper's experiments).
//   mode Fixed:   every boundary vertex is Fixed.
// Locked vertices (HexMesh::vert_is_locked) are Fixed in every mode;
// vertices of no hex are Fixed too. Interior vertices are Interior. Entity
// ids other than S (patch) and F (curve) are -1. Patch ids are dense from 0
// in order of their first boundary quad, curve ids dense from 0 in order of
// their first feature edge: the result depends only on the input.
// Bad input: a topology of another mesh, or a feature angle outside [0, 180],
// throws hexframe::Error. Cost O(n log n) in the boundary size (edge sort).
#pragma once

#include <array>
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
  // The feature edges as vertex pairs (a < b), in increasing order, and the
  // curve id of each; make_mesh_surface builds the curves from them.
  std::vector<std::array<int, 2>> feature_edges;
  std::vector<int> edge_curve;
};

BoundaryClasses classify_boundary(const HexMesh& mesh, const HexTopology& topo,
                                  const BoundaryOptions& options);

}  // namespace hexframe
