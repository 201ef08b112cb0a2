// snap_to_model / apply_updates: put optimized positions back into Gmsh.
//
// snap_to_model(mm, points, cad, input): for every vertex whose position in
//   `points` differs from `input`, the node update to write: on an entity
//   with CAD, the position is snapped onto it and given its parametric
//   coordinates (surface: Newton steps from the uv Gmsh stores for the
//   node, kept inside the face's parametric box, batched per surface,
//   xyz = getValue(uv); a node whose closest point is on the box's edge
//   ends there, on the face, where 4.8.4's getClosestPoint may answer on a
//   periodic surface's extension or, on a trimmed half-cylinder, on the far
//   side of the face; a node that does not converge: getClosestPoint, then
//   getParametrization for uv (4.8.4's getClosestPoint returns uv = 0),
//   then xyz = getValue(uv); curve:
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

// keep_off_cad: where snapping onto the CAD made hexes worse than the
// optimizer left them, put their nodes back at the optimizer's positions,
// off the CAD, when that is within `bound` (absolute length) of the snapped
// point. A hex qualifies when its SJ in `written` is <= 0 or below
// `floor_sj`, and lower than in `optimized`; each of its vertices whose
// snapped position differs from the optimized one by at most `bound` goes
// back to the optimized one (its update keeps the parametric coordinates of
// the snapped point, so getValue(param) is the closest CAD point, at most
// `bound` away). Hexes around every vertex moved back are checked again,
// until no hex qualifies. A hex with two faces on one CAD patch cannot be
// valid with all its nodes on that patch: this is how such hexes end valid.
// Input: `optimized`, `written` (from snap_to_model) and `updates` with one
// entry per vertex of `written` that differs from the input. Output:
// `written` and the xyz of `updates` changed; returns, per vertex left off
// the CAD, its index and its distance from the snapped point, in ascending
// vertex order. Cost: O(hexes) plus O(affected) per round.
struct OffCadNode {
  int v = -1;
  double distance = 0;
};
std::vector<OffCadNode> keep_off_cad(const ModelMesh& mm, const std::vector<Eigen::Vector3d>& optimized,
                                     std::vector<Eigen::Vector3d>& written,
                                     std::vector<NodeUpdate>& updates, double bound, double floor_sj);

// The slave positions implied by the masters' positions in `points`
// (periodic links, chains followed); returns how many slaves moved.
int follow_periodic_masters(const ModelMesh& mm, std::vector<Eigen::Vector3d>& points);

}  // namespace hexframe::gmsh
