// bilinear_patch: the closest point of a quad taken as a bilinear patch, the
// surface a hex mesh's boundary face stands for.
//
// The patch of corners a, b, c, d (in the quad's order) is
//   P(u, v) = (1-u)(1-v) a + u(1-v) b + u v c + (1-u) v d,  (u, v) in [0, 1]^2,
// i.e. P = a + u (b - a) + v (d - a) + u v w with the twist w = a - b + c - d
// (zero exactly when the quad is a planar parallelogram). Its four edges
// are the quad's straight edges, and P(1/2, 1/2) is the mean of the corners.
//
// The 4-triangle split around that mean (triangles (a, b, m), (b, c, m),
// (c, d, m), (d, a, m)) interpolates P linearly over the matching four
// triangles of the parameter square, and uv - its linear interpolant stays
// within 1/16 there, so every point of the patch is within |w| / 16 of the
// split and every point of the split within |w| / 16 of the patch
// (bilinear_split_gap). The split is thus a search structure with a known
// error: a quad whose split is farther than d + gap from p cannot hold a
// patch point closer than d.
#pragma once

#include <Eigen/Core>
#include <limits>

namespace hexframe {

struct BilinearHit {
  Eigen::Vector3d point{0, 0, 0};  // P(u, v)
  double u = 0, v = 0;             // in [0, 1]
  double dist2 = std::numeric_limits<double>::infinity();  // |p - point|^2
};

// |a - b + c - d| / 16: the bound on the distance between the patch and its
// 4-triangle split, both ways (see above). Absolute length.
double bilinear_split_gap(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                          const Eigen::Vector3d& c, const Eigen::Vector3d& d);

// The closest point to p of the patch (a, b, c, d).
//   prune2  when the patch provably holds no point within squared distance
//           prune2 of p (its split's distance less the gap is larger), the
//           patch is not solved and the hit has dist2 = infinity. Default:
//           always solved.
// Method: the closest point of the 4-triangle split, mapped to the
// parameter square, gives a start (u0, v0) whose patch point is within the
// gap of the split's; a Newton iteration on (u, v) (Gauss-Newton
// where the Hessian is not positive definite, halving a step that does not
// decrease the distance, each iterate clamped to the square) finds the
// interior minimum near it; the four edges are solved exactly as segments;
// the nearest of these five points is returned. The answer is always a point
// of the patch, so its distance is never below the true minimum; it is the
// true minimum whenever that lies on an edge or in the basin of the start
// (tests/core/analysis/bilinear_patch_test checks it against a fine
// sampling of quads from near-planar to strongly twisted).
// Degenerate patches (collapsed edges, zero area) are answered by their
// edges. Pure arithmetic (+ - * / sqrt) in a fixed order: the same answer on
// every platform and thread. Cost: 4 triangle tests when pruned, else also
// 4 segment tests and at most 16 Newton steps (about 2 on average on the
// faces of a mesh).
BilinearHit closest_on_bilinear(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                const Eigen::Vector3d& b, const Eigen::Vector3d& c,
                                const Eigen::Vector3d& d,
                                double prune2 = std::numeric_limits<double>::infinity());

// P(u, v).
Eigen::Vector3d bilinear_point(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                               const Eigen::Vector3d& c, const Eigen::Vector3d& d, double u,
                               double v);

}  // namespace hexframe
