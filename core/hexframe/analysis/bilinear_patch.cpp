#include "hexframe/analysis/bilinear_patch.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>

#include "hexframe/analysis/bvh.h"

namespace hexframe {

namespace {

using Eigen::Vector3d;

constexpr int kMaxNewtonSteps = 16;
constexpr int kMaxHalvings = 8;
// A step below this (in u, v) ends the iteration: far below what a length
// in the mesh's units can resolve.
constexpr double kStepTolerance = 1e-13;

struct Patch {
  Vector3d a, eu, ev, w;  // P = a + u eu + v ev + u v w
  Vector3d at(double u, double v) const { return a + u * eu + v * ev + (u * v) * w; }
};

double dist2_at(const Patch& P, const Vector3d& p, double u, double v) {
  return (P.at(u, v) - p).squaredNorm();
}

// Newton on f(u, v) = |P(u, v) - p|^2 / 2 from (u, v), iterates clamped to the square.
void newton(const Patch& P, const Vector3d& p, double& u, double& v, double& f2) {
  for (int step = 0; step < kMaxNewtonSteps; ++step) {
    const Vector3d r = P.at(u, v) - p;
    const Vector3d pu = P.eu + v * P.w, pv = P.ev + u * P.w;
    const double gu = pu.dot(r), gv = pv.dot(r);
    const double huu = pu.squaredNorm(), hvv = pv.squaredNorm();
    double huv = pu.dot(pv) + P.w.dot(r);
    double det = huu * hvv - huv * huv;
    if (!(det > 1e-12 * huu * hvv)) {  // not positive definite: Gauss-Newton
      huv = pu.dot(pv);
      det = huu * hvv - huv * huv;
      if (!(det > 1e-12 * huu * hvv)) return;  // degenerate: the edges answer
    }
    const double du = -(hvv * gu - huv * gv) / det, dv = -(huu * gv - huv * gu) / det;
    double t = 1;
    bool moved = false;
    for (int half = 0; half <= kMaxHalvings; ++half, t *= 0.5) {
      const double nu = std::clamp(u + t * du, 0.0, 1.0), nv = std::clamp(v + t * dv, 0.0, 1.0);
      const double n2 = dist2_at(P, p, nu, nv);
      if (n2 < f2) {
        const double moved_by = std::max(std::abs(nu - u), std::abs(nv - v));
        u = nu;
        v = nv;
        f2 = n2;
        moved = moved_by >= kStepTolerance;
        break;
      }
    }
    if (!moved) return;
  }
}

}  // namespace

double bilinear_split_gap(const Vector3d& a, const Vector3d& b, const Vector3d& c,
                          const Vector3d& d) {
  return (a - b + c - d).norm() / 16;
}

Vector3d bilinear_point(const Vector3d& a, const Vector3d& b, const Vector3d& c, const Vector3d& d,
                        double u, double v) {
  return Patch{a, b - a, d - a, a - b + c - d}.at(u, v);
}

BilinearHit closest_on_bilinear(const Vector3d& p, const Vector3d& a, const Vector3d& b,
                                const Vector3d& c, const Vector3d& d, double prune2) {
  const std::array<const Vector3d*, 4> corner{&a, &b, &c, &d};
  static constexpr double kCornerU[4] = {0, 1, 1, 0}, kCornerV[4] = {0, 0, 1, 1};
  const Vector3d m = (a + b + c + d) / 4;

  // The split's closest point, and its (u, v) through the linear map of
  // each triangle onto its quarter of the square.
  double split2 = std::numeric_limits<double>::infinity(), u0 = 0.5, v0 = 0.5;
  for (int i = 0; i < 4; ++i) {
    const int j = (i + 1) % 4;
    Vector3d wt;
    const Vector3d q = closest_on_triangle(p, *corner[i], *corner[j], m, wt);
    const double q2 = (p - q).squaredNorm();
    if (q2 < split2) {
      split2 = q2;
      u0 = wt[0] * kCornerU[i] + wt[1] * kCornerU[j] + wt[2] * 0.5;
      v0 = wt[0] * kCornerV[i] + wt[1] * kCornerV[j] + wt[2] * 0.5;
    }
  }
  const double gap = bilinear_split_gap(a, b, c, d);
  const double lower = std::sqrt(split2) - gap;
  BilinearHit best;
  if (lower > 0 && lower * lower > prune2) return best;

  const Patch P{a, b - a, d - a, a - b + c - d};
  u0 = std::clamp(u0, 0.0, 1.0);
  v0 = std::clamp(v0, 0.0, 1.0);
  double f2 = dist2_at(P, p, u0, v0);
  newton(P, p, u0, v0, f2);
  best.u = u0;
  best.v = v0;
  best.point = P.at(u0, v0);
  best.dist2 = (p - best.point).squaredNorm();

  // The edges v = 0, u = 1, v = 1, u = 0, each as the segment from corner i
  // to corner i + 1 (exact at the corners: P(0, 0) is a itself).
  for (int i = 0; i < 4; ++i) {
    const int j = (i + 1) % 4;
    double t;
    const Vector3d q = closest_on_segment(p, *corner[i], *corner[j], t);
    const double q2 = (p - q).squaredNorm();
    if (q2 < best.dist2) {
      best.point = q;
      best.dist2 = q2;
      best.u = (1 - t) * kCornerU[i] + t * kCornerU[j];
      best.v = (1 - t) * kCornerV[i] + t * kCornerV[j];
    }
  }
  return best;
}

}  // namespace hexframe
