// snap_to_model / apply_updates: put optimized positions back into Gmsh.
//
// snap_to_model(mm, points, cad, input): for every vertex whose position in
//   `points` differs from `input`, the node update to write: on an entity
//   with CAD, the position is snapped onto it and given its parametric
//   coordinates (surface: getClosestPoint, then getParametrization for uv
//   (4.8.4's getClosestPoint returns uv = 0), then xyz = getValue(uv); curve:
//   getClosestPoint's t, xyz = getValue(t); model point: its own position),
//   so that getValue(param) == xyz and a later relocateNodes keeps the node.
//   Volume nodes and mesh-only (discrete) entities keep the position with no
//   parametric coordinates. Periodic slaves are then set to the master's
//   snapped position through the affine transform (chains followed), and get
//   their own uv/t from getParametrization on their entity. Queries are
//   batched per entity; when a batch fails (a point past a trimmed face's
//   bounds), its vertices go one by one through CadSurface's queries, and a
//   vertex Gmsh still cannot parametrize is written without parametric
//   coordinates (counted in *unparametrized). `points` is updated to the written positions.
// apply_updates: gmsh::model::mesh::setNode for each update.
// Gmsh failures throw hexframe::Error. Cost: O(moved) Gmsh evaluations.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "hexframe_gmsh/cad_surface.h"
#include "hexframe_gmsh/model_mesh.h"

namespace hexframe::gmsh {

struct NodeUpdate {
  int v = -1;
  Eigen::Vector3d xyz;
  std::vector<double> param;  // u,v (surface), t (curve) or empty
};

std::vector<NodeUpdate> snap_to_model(const ModelMesh& mm, std::vector<Eigen::Vector3d>& points,
                                      const CadSurface& cad,
                                      const std::vector<Eigen::Vector3d>& input,
                                      int* unparametrized = nullptr);

void apply_updates(const ModelMesh& mm, const std::vector<NodeUpdate>& updates);

// The slave positions implied by the masters' positions in `points`
// (periodic links, chains followed); returns how many slaves moved.
int follow_periodic_masters(const ModelMesh& mm, std::vector<Eigen::Vector3d>& points);

}  // namespace hexframe::gmsh
