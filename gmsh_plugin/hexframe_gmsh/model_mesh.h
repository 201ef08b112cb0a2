// read_model_mesh: the hexahedra of the current Gmsh model as a HexMesh, with
// Gmsh's own node classification turned into hexframe's BoundaryClasses.
//
// Input : the current model of an initialized Gmsh API (gmsh::model), meshed.
// Output: ModelMesh with
//   mesh      every 8-node hexahedron (element type 5) and the nodes they use,
//             dense 0-based in ascending node-tag order; hex_tags = the volume
//             entity (its parent's tag in a partitioned model); locked = nodes
//             also used by a non-hex 3D element (tets, prisms, pyramids, ...).
//   classes   per vertex from the entity its node is classified on: model
//             point -> Corner, curve -> Feature (vert_entity = dense curve id),
//             surface -> Surface (dense patch id), volume -> Interior. Locked
//             nodes, periodic slaves and boundary nodes classified on a volume
//             are Fixed. quad_patch per boundary quad of `topo` = the surface
//             its surface nodes lie on; for quads whose four nodes all lie on
//             curves/points, the surface adjacent to all of them (nearest to
//             the quad's centre when several are); a quad with no candidate
//             gets an "orphan" patch with patch_tag -1 (no CAD reference).
//   entity    per vertex the (dim, tag) of its entity, partition entities
//             resolved to their parents with getParent.
//   periodic  for periodic curves/surfaces/points (getPeriodicNodes): each
//             slave vertex with its master vertex and the master->slave
//             affine transform (4x4, row-major).
// Throws hexframe::Error when Gmsh is not initialized, when the model has no
// 8-node hexahedra (a high-order-only hex mesh is named as such), or when the
// hexes are non-manifold. Cost: O(n log n) plus one Gmsh query per entity and
// a few adjacency/closest-point queries per curve-only boundary quad.
#pragma once

#include <array>
#include <cstddef>
#include <string>
#include <vector>

#include "hexframe/analysis/boundary.h"
#include "hexframe/analysis/topology.h"
#include "hexframe/mesh/hex_mesh.h"

namespace hexframe::gmsh {

struct EntityRef {
  int dim = -1;  // -1: node found in no entity
  int tag = -1;
};

struct PeriodicLink {
  int slave = -1;
  int master = -1;
  int transform = -1;  // index into ModelMesh::transforms
};

struct ModelMesh {
  HexMesh mesh;
  HexTopology topo;
  BoundaryClasses classes;
  std::vector<std::size_t> node_tags;  // per vertex, Gmsh node tag
  std::vector<EntityRef> entity;       // per vertex, resolved (parent) entity
  std::vector<int> patch_tag;          // patch id -> Gmsh surface tag (-1: orphan)
  std::vector<int> curve_tag;          // curve id -> Gmsh curve tag
  std::vector<PeriodicLink> periodic;
  std::vector<std::array<double, 16>> transforms;
  int nlocked = 0;
  bool partitioned = false;
  double diagonal = 0;  // bounding-box diagonal of the hex nodes
};

ModelMesh read_model_mesh();

// The entity a partition entity was cut from (itself when it has no parent).
EntityRef resolve_parent(int dim, int tag);

}  // namespace hexframe::gmsh
