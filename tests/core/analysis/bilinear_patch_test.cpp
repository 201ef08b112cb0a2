// closest_on_bilinear against a fine sampling of the patch, and the split's
// gap bound.
#include "hexframe/analysis/bilinear_patch.h"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <random>

#include "hexframe/analysis/bvh.h"

namespace hexframe {
namespace {

using Eigen::Vector3d;

struct Quad {
  std::array<Vector3d, 4> c;
  Vector3d at(double u, double v) const { return bilinear_point(c[0], c[1], c[2], c[3], u, v); }
};

// A unit square in z = 0 with its corners moved by up to `warp` in every
// coordinate: from nearly planar to strongly twisted.
Quad random_quad(std::mt19937& rng, double warp) {
  std::uniform_real_distribution<double> off(-warp, warp);
  const std::array<Vector3d, 4> square{Vector3d(0, 0, 0), Vector3d(1, 0, 0), Vector3d(1, 1, 0),
                                       Vector3d(0, 1, 0)};
  Quad q;
  for (int i = 0; i < 4; ++i) q.c[i] = square[i] + Vector3d(off(rng), off(rng), off(rng));
  return q;
}

// The smallest distance from p to the (n+1)^2 samples of the patch on a
// regular (u, v) grid, and the sampling error: any patch point is within
// `error` of a sample (|P_u| <= max(|b - a|, |c - d|), |P_v| likewise, over
// half a grid step each).
double sampled_distance(const Quad& q, const Vector3d& p, int n, double& error) {
  double best = std::numeric_limits<double>::infinity();
  for (int i = 0; i <= n; ++i)
    for (int j = 0; j <= n; ++j)
      best = std::min(best, (q.at(double(i) / n, double(j) / n) - p).squaredNorm());
  const double pu = std::max((q.c[1] - q.c[0]).norm(), (q.c[2] - q.c[3]).norm());
  const double pv = std::max((q.c[3] - q.c[0]).norm(), (q.c[2] - q.c[1]).norm());
  error = (pu + pv) / (2.0 * n);
  return std::sqrt(best);
}

TEST(ClosestOnBilinear, MatchesAFineSamplingOfThePatch) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> pos(-0.5, 1.5), height(-0.6, 0.6);
  int strictly_inside = 0;
  for (double warp : {0.05, 0.3, 0.6}) {
    for (int k = 0; k < 200; ++k) {
      const Quad q = random_quad(rng, warp);
      const Vector3d p(pos(rng), pos(rng), height(rng));
      const BilinearHit hit = closest_on_bilinear(p, q.c[0], q.c[1], q.c[2], q.c[3]);
      double error;
      const double sampled = sampled_distance(q, p, 256, error);
      const double d = std::sqrt(hit.dist2);
      // A patch point (so never below the true minimum, which is within
      // `error` below the sampled one), and never above any sample.
      ASSERT_GE(hit.u, 0);
      ASSERT_LE(hit.u, 1);
      ASSERT_GE(hit.v, 0);
      ASSERT_LE(hit.v, 1);
      EXPECT_LT((hit.point - q.at(hit.u, hit.v)).norm(), 1e-12);
      EXPECT_NEAR(hit.dist2, (hit.point - p).squaredNorm(), 1e-12);
      EXPECT_LE(d, sampled + 1e-12) << "warp " << warp << " query " << k;
      EXPECT_GE(d, sampled - error) << "warp " << warp << " query " << k;
      if (hit.u > 0 && hit.u < 1 && hit.v > 0 && hit.v < 1) ++strictly_inside;
    }
  }
  EXPECT_GT(strictly_inside, 100);  // the interior solve is exercised, not only the edges
}

TEST(ClosestOnBilinear, CornersAndEdgesAreExact) {
  std::mt19937 rng(4);
  const Quad q = random_quad(rng, 0.4);
  for (int i = 0; i < 4; ++i) {
    const BilinearHit hit = closest_on_bilinear(q.c[i], q.c[0], q.c[1], q.c[2], q.c[3]);
    EXPECT_EQ(hit.dist2, 0.0);
    EXPECT_EQ(hit.point, q.c[i]);
  }
  // Beyond the edge v = 0, away from the patch: the segment's point.
  const Vector3d mid = (q.c[0] + q.c[1]) / 2;
  const Vector3d out = mid + 3 * (q.c[0] - q.c[3]);
  const BilinearHit hit = closest_on_bilinear(out, q.c[0], q.c[1], q.c[2], q.c[3]);
  double t;
  const Vector3d on_edge = closest_on_segment(out, q.c[0], q.c[1], t);
  EXPECT_LT((hit.point - on_edge).norm(), 1e-12);
}

TEST(ClosestOnBilinear, TheSplitIsWithinItsGapOfThePatch) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> pos(-0.5, 1.5);
  double worst_ratio = 0;
  for (int k = 0; k < 200; ++k) {
    const Quad q = random_quad(rng, 0.5);
    const double gap = bilinear_split_gap(q.c[0], q.c[1], q.c[2], q.c[3]);
    const Vector3d m = (q.c[0] + q.c[1] + q.c[2] + q.c[3]) / 4;
    const Vector3d p(pos(rng), pos(rng), pos(rng));
    double split2 = std::numeric_limits<double>::infinity();
    for (int i = 0; i < 4; ++i) {
      Vector3d w;
      split2 = std::min(split2,
                        (closest_on_triangle(p, q.c[i], q.c[(i + 1) % 4], m, w) - p).squaredNorm());
    }
    const BilinearHit hit = closest_on_bilinear(p, q.c[0], q.c[1], q.c[2], q.c[3]);
    const double diff = std::abs(std::sqrt(split2) - std::sqrt(hit.dist2));
    EXPECT_LE(diff, gap + 1e-12);
    if (gap > 0) worst_ratio = std::max(worst_ratio, diff / gap);
    // A prune distance below the proven lower bound skips the patch.
    const double lower = std::sqrt(split2) - gap;
    if (lower > 1e-9) {
      const BilinearHit skipped =
          closest_on_bilinear(p, q.c[0], q.c[1], q.c[2], q.c[3], 0.99 * lower * lower);
      EXPECT_EQ(skipped.dist2, std::numeric_limits<double>::infinity());
    }
  }
  EXPECT_GT(worst_ratio, 0.3);  // the split really is off: the bound is not vacuous
}

TEST(ClosestOnBilinear, DegeneratePatchesGiveFiniteAnswers) {
  const Vector3d a(0, 0, 0), b(1, 0, 0), p(0.3, 0.4, 0.5);
  // Two corners collapsed: a triangle-like patch; all collapsed: a point.
  BilinearHit hit = closest_on_bilinear(p, a, b, b, a);
  EXPECT_TRUE(hit.point.allFinite());
  EXPECT_NEAR(std::sqrt(hit.dist2), std::sqrt(0.4 * 0.4 + 0.5 * 0.5), 1e-12);
  hit = closest_on_bilinear(p, a, a, a, a);
  EXPECT_EQ(hit.point, a);
}

}  // namespace
}  // namespace hexframe
