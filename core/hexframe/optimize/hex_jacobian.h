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
// All functions are pure, constant cost and thread safe. Zero-length columns
// are the caller's concern for frame_scaled_det_gradient (it returns false).
#pragma once

#include <Eigen/Core>
#include <array>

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

}  // namespace hexframe
