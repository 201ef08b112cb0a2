// hex_jacobian: the nine Jacobian frames of a hexahedron, as linear maps of
// its corners, and the gradient of a frame's scaled determinant.
//
// Verdict's hex scaled Jacobian (analysis/quality.h) is the minimum over nine
// frames of det[a, b, c] / (|a| |b| |c|), numbered as there (the one frame
// numbering of the code base): frame 0 the centre frame of principal axes
// (here its columns X1/4, X2/4, X3/4, so that a unit cube gives the
// identity; the factor does not change the scaled determinant), frame
// 1 + lv the corner tetrahedron of lv of mesh/numbering.h (kHexCornerFrame;
// columns p[a] - p[lv], p[b] - p[lv], p[c] - p[lv]). quality.h's
// hex_frame_columns and hex_frame_sj give a frame's columns and value;
// hex_frame_sj_grad below its value and gradient in one corner. Every column is a fixed linear combination of the corners, so frame k is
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
#include <Eigen/Geometry>
#include <array>
#include <cmath>
#include <limits>
#include <vector>

#include "hexframe/analysis/boundary.h"
#include "hexframe/analysis/reference_surface.h"
#include "hexframe/analysis/quality.h"
#include "hexframe/analysis/topology.h"
#include "hexframe/mesh/hex_mesh.h"
#include "hexframe/mesh/numbering.h"
#include "hexframe/util/sj_columns.h"
#include "hexframe/util/worker_pool.h"

namespace hexframe {

inline constexpr int kHexNumFrames = 9;  // the centre frame, then corner lv's frame at 1 + lv

// Per corner lv, the five frames that depend on it, ascending (the centre
// frame first): f[lv]; and the same five as a bit set (bit k): uses[lv].
struct HexFramesOfCorner {
  std::array<std::array<int, 5>, 8> f{};
  std::array<unsigned, 8> uses{};
  HexFramesOfCorner() {
    for (int lv = 0; lv < 8; ++lv) {
      int n = 0;
      f[lv][n++] = 0;
      for (int k = 0; k < 8; ++k) {
        const auto& c = kHexCornerFrame[k];
        if (k == lv || c[0] == lv || c[1] == lv || c[2] == lv) f[lv][n++] = 1 + k;
      }
      for (int j : f[lv]) uses[lv] |= 1u << j;
    }
  }
};
inline const HexFramesOfCorner kFramesOfCorner;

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

// The mean of the positive entries of `sizes` (vertex_mean_edge_length's),
// summed in index order; 1 when there is none, so that a mesh of isolated
// or degenerate vertices still has a length scale.
double mean_positive_size(const std::vector<double>& sizes);

// Frame f's scaled determinant q (hex_frame_sj's value up to rounding: it
// multiplies by 1 / sqrt where hex_frame_sj divides; polish decides by
// hex_frame_sj and steers by this) and its gradient g in corner lv (which
// f uses); false (q, g unset) for a zero-length column. Inline: polish's
// inner loop. Columns c0, c1, c2:
// dq/dc0 = (c1 x c2) / L - q c0 / |c0|^2 (L = |c0||c1||c2|), and cyclically.
// A corner frame's columns are p[a] - p[k], ...; the centre frame's are
// sums of +-p[lv] with the signs of the reference corners.
inline bool hex_frame_sj_grad(const std::array<Eigen::Vector3d, 8>& p, int f, int lv, double& q, Eigen::Vector3d& g) {
  static constexpr int kRef[8][3] = {{-1, -1, -1}, {1, -1, -1}, {1, 1, -1}, {-1, 1, -1},
                                     {-1, -1, 1},  {1, -1, 1},  {1, 1, 1},  {-1, 1, 1}};
  Eigen::Vector3d c0, c1, c2;
  hex_frame_columns(p, f, c0, c1, c2);
  const int k = f - 1;  // the corner frame's corner; -1 for the centre frame
  double la = c0.squaredNorm(), lb = c1.squaredNorm(), lc = c2.squaredNorm();
  // Out of range (util/sj_columns.h): columns scaled by powers of two, their
  // derivatives scaled back below; degenerate only for a zero column, as in
  // hex_frame_sj.
  int e[3] = {0, 0, 0};
  if (!sj_norms_in_range(la, lb, lc)) {
    Eigen::Vector3d* col[3] = {&c0, &c1, &c2};
    for (int j = 0; j < 3; ++j) {
      const SjColumn r = sj_normalize_column(*col[j], e[j]);
      if (r == SjColumn::Zero) return false;
      if (r == SjColumn::NonFinite) col[j]->setConstant(std::numeric_limits<double>::quiet_NaN());
    }
    la = c0.squaredNorm();
    lb = c1.squaredNorm();
    lc = c2.squaredNorm();
  }
  const double inv = 1.0 / std::sqrt(la * lb * lc);
  const Eigen::Vector3d x12 = c1.cross(c2);
  q = c0.dot(x12) * inv;
  // Only the columns v is in: a corner frame of another corner has v in one
  // column (the other two derivatives are not needed).
  auto back = [](Eigen::Vector3d d, int ej) {
    if (ej != 0)
      for (int i = 0; i < 3; ++i) d[i] = std::scalbn(d[i], -ej);
    return d;
  };
  auto d0 = [&] { return back(x12 * inv - (q / la) * c0, e[0]); };
  auto d1 = [&] { return back(c2.cross(c0) * inv - (q / lb) * c1, e[1]); };
  auto d2 = [&] { return back(c0.cross(c1) * inv - (q / lc) * c2, e[2]); };
  if (k < 0) {
    g = kRef[lv][0] * d0() + kRef[lv][1] * d1() + kRef[lv][2] * d2();
  } else {
    const auto& c = kHexCornerFrame[k];
    g = lv == k ? Eigen::Vector3d(-(d0() + d1() + d2())) : lv == c[0] ? d0() : lv == c[1] ? d1() : d2();
  }
  return true;
}

}  // namespace hexframe
