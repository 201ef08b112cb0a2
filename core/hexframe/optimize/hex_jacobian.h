// hex_jacobian: the nine Jacobian frames of a hexahedron, as linear maps of
// its corners, and the gradient of a frame's scaled determinant.
//
// Verdict's hex scaled Jacobian (analysis/quality.h) is the minimum over nine
// frames of det[a, b, c] / (|a| |b| |c|): the eight corner tetrahedra of
// mesh/numbering.h (kHexCornerFrame; frame lv has the columns
// p[a] - p[lv], p[b] - p[lv], p[c] - p[lv]) and the centre frame of principal
// axes (frame 8; here its columns X1/4, X2/4, X3/4, so that a unit cube gives
// the identity; the factor does not change the scaled determinant). Every
// column is a fixed linear combination of the corners, so frame k is
//   M_k = sum_lv p[lv] * hex_frame_coeff(k, lv)^T      (3x3, columns a, b, c)
// and moving corner lv by dx changes M_k by dx * hex_frame_coeff(k, lv)^T, a
// rank-one update. The stages use this to get exact gradients cheaply.
//
// The second part serves both stages when they move one vertex at a time:
// the directions a vertex may move in given its boundary class, the
// projection back onto its surface patch or feature curve, and a local
// length scale per vertex.
//
// All functions are pure and thread safe; the frame functions cost a
// constant, vertex_mean_edge_length O(n) on its pool. Zero-length columns
// are the caller's concern for frame_scaled_det_gradient (it returns false).
#pragma once

#include <Eigen/Core>
#include <array>
#include <vector>

#include "hexframe/analysis/boundary.h"
#include "hexframe/analysis/reference_surface.h"
#include "hexframe/analysis/topology.h"
#include "hexframe/mesh/hex_mesh.h"
#include "hexframe/util/worker_pool.h"

namespace hexframe {

inline constexpr int kHexNumFrames = 9;  // 8 corner frames, then the centre frame

// The coefficients of corner lv in the three columns of frame k (k in 0..8,
// lv in 0..7). Zero for the four corners a corner frame does not use.
const Eigen::Vector3d& hex_frame_coeff(int k, int lv);

// Whether frame k depends on corner lv (5 of the 9 frames do, for each lv).
bool hex_frame_uses(int k, int lv);

// Frame k of the hex with corners p (columns a, b, c).
Eigen::Matrix3d hex_frame_matrix(const std::array<Eigen::Vector3d, 8>& p, int k);

// det[a, b, c] / (|a| |b| |c|) of a frame; -1 when a column has zero length
// (the convention of hex_scaled_jacobian).
double frame_scaled_det(const Eigen::Matrix3d& m);

// The scaled determinant q of frame m and its derivative dq/dm (3x3, entry
// (i, j) = dq / dm(i, j)). Returns false (and leaves the outputs unspecified)
// when a column has zero length.
bool frame_scaled_det_gradient(const Eigen::Matrix3d& m, double& q, Eigen::Matrix3d& dq_dm);

// The cofactor matrix of m: d det(m) / dm.
Eigen::Matrix3d cofactor(const Eigen::Matrix3d& m);

// The local frame of hex corner lv: position of lv in hexes[h], or -1.
int hex_local_vertex(const std::array<int, 8>& hex, int v);

// Where a vertex of class `cls` at x may move: `dims` directions (0 for
// Corner and Fixed, 1 for Feature: the curve tangent, 2 for Surface: the
// tangent plane of the patch, 3 for Interior), orthonormal, in the first
// `dims` columns of `basis`. Surface and feature directions come from the
// reference surface's closest point to x. A Surface or Feature vertex with
// entity < 0 (no patch or curve) gets dims 0.
struct VertexMotion {
  int dims = 0;
  Eigen::Matrix3d basis = Eigen::Matrix3d::Identity();
};
VertexMotion vertex_motion(VertClass cls, int entity, const ReferenceSurface& surface,
                           const Eigen::Vector3d& x);

// x moved back onto the vertex's patch (Surface) or curve (Feature); x
// itself for Interior (Corner and Fixed do not move, callers skip them).
Eigen::Vector3d vertex_project(VertClass cls, int entity, const ReferenceSurface& surface,
                               const Eigen::Vector3d& x);

// Per vertex, the mean length of its incident hex edges at `points` (0 for
// a vertex of no hex), each edge counted once, summed in increasing order of
// the other vertex (so the value is the same bits as a pass over
// analysis/topology.h's mesh_edges). Vertex ranges go to `pool`; the result
// does not depend on its size.
std::vector<double> vertex_mean_edge_length(const HexMesh& mesh, const HexTopology& topo,
                                            const std::vector<Eigen::Vector3d>& points,
                                            WorkerPool& pool);

}  // namespace hexframe
