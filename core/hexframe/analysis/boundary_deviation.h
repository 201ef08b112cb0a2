// boundary_deviation: how far the boundary has moved off its reference
// surface, the quantity --max-boundary-deviation bounds.
//
// A boundary vertex's deviation is its distance to the closest point over
// the patches of its boundary quads (BoundaryClasses::quad_patch), less its
// input position's distance (its distance from its input position when no
// patch is known); 0 for an interior vertex or one at its input position.
// Absolute length. With make_mesh_surface's reference (the CLI, wasm and
// Python paths), the patches are the input's boundary faces as bilinear
// quads: the input's vertices lie on them, so this is the plain distance to
// the surface the input mesh describes (not to a triangulation of it). A
// caller's reference (the Gmsh path's inner reference, with an input
// snapped onto the CAD) may be off the input, and only the optimizer's
// share is counted.
// The pipeline bounds measure() after every stage; a stage that moves the
// boundary checks at() per trial, so that its moves never break the bound
// (the reference it projects onto may differ from the patches here: the
// Gmsh path answers curves and patches separately).
// Input : mesh, topology, classes, the reference surface and the input
//         positions, all of which must outlive the object; a pool for the
//         construction's queries.
// Cost  : construction one closest-point query per patch of each boundary
//         vertex; at() one per patch of the vertex (on the mesh reference,
//         a BVH walk that solves the few quads it cannot rule out, see
//         reference_surface.h); measure() runs on a pool and its result does
//         not depend on the thread count.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "hexframe/analysis/boundary.h"
#include "hexframe/analysis/reference_surface.h"
#include "hexframe/analysis/topology.h"
#include "hexframe/mesh/hex_mesh.h"
#include "hexframe/util/worker_pool.h"

namespace hexframe {

class BoundaryDeviation {
 public:
  BoundaryDeviation(const HexMesh& mesh, const HexTopology& topo, const BoundaryClasses& classes,
                    const ReferenceSurface& surface, const std::vector<Eigen::Vector3d>& input,
                    WorkerPool& pool);
  // The largest deviation over the vertices at p.
  double measure(const std::vector<Eigen::Vector3d>& p, WorkerPool& pool) const;
  // The deviation of vertex v at p[v].
  double vertex(int v, const std::vector<Eigen::Vector3d>& p) const { return at(v, p[v]); }
  // The deviation of vertex v if it were at x.
  double at(int v, const Eigen::Vector3d& x) const;

 private:
  double distance(int v, const Eigen::Vector3d& x) const;

  const HexTopology& topo_;
  const ReferenceSurface& surface_;
  const std::vector<Eigen::Vector3d>& input_;
  std::vector<std::vector<int>> vert_patches_;
  std::vector<double> input_distance_;  // distance(v, input[v])
};

}  // namespace hexframe
