// Bvh closest-point queries against brute force, with and without entity filters.
#include "hexframe/analysis/bvh.h"

#include <gtest/gtest.h>

#include <random>

#include "hexframe/util/error.h"

namespace hexframe {
namespace {

using Eigen::Vector3d;

constexpr int kEntities = 5;

struct Soup {
  std::vector<Vector3d> points;
  std::vector<std::array<int, 3>> tris;
  std::vector<std::array<int, 2>> segs;
  std::vector<int> tri_entity, seg_entity;
};

// Small random triangles and segments scattered in [0, 10]^3, with entity
// ids in [-1, kEntities) (-1: no entity).
Soup random_soup(int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> pos(0, 10), off(-0.7, 0.7);
  std::uniform_int_distribution<int> ent(-1, kEntities - 1);
  Soup s;
  for (int i = 0; i < n; ++i) {
    const Vector3d c(pos(rng), pos(rng), pos(rng));
    const int v = static_cast<int>(s.points.size());
    for (int k = 0; k < 3; ++k) s.points.push_back(c + Vector3d(off(rng), off(rng), off(rng)));
    s.tris.push_back({v, v + 1, v + 2});
    s.tri_entity.push_back(ent(rng));
    s.segs.push_back({v, v + 1});
    s.seg_entity.push_back(ent(rng));
  }
  return s;
}

// Brute force over the primitives of `entity` (all when it has none).
double brute_dist2(const Bvh& bvh, const std::vector<int>& entity, int e, const Vector3d& p) {
  const bool filter = bvh.has_entity(e);
  double best = std::numeric_limits<double>::infinity();
  for (int i = 0; i < bvh.nprims(); ++i)
    if (!filter || entity[i] == e) best = std::min(best, bvh.closest_on_prim(i, p).dist2);
  return best;
}

TEST(Bvh, TriangleQueriesMatchBruteForce) {
  const Soup s = random_soup(400, 1);
  const Bvh bvh = Bvh::triangles(s.points, s.tris, s.tri_entity);
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> pos(-2, 12);
  std::uniform_int_distribution<int> ent(-1, kEntities + 1);  // includes unknown ids
  for (int q = 0; q < 3000; ++q) {
    const Vector3d p(pos(rng), pos(rng), pos(rng));
    const int e = ent(rng);
    const BvhHit hit = bvh.closest(p, e);
    ASSERT_GE(hit.prim, 0);
    if (bvh.has_entity(e)) {
      EXPECT_EQ(s.tri_entity[hit.prim], e);
    }
    EXPECT_NEAR(hit.dist2, brute_dist2(bvh, s.tri_entity, e, p), 1e-12) << "query " << q;
    EXPECT_NEAR((hit.point - p).squaredNorm(), hit.dist2, 1e-12);
    // The point is the barycentric combination of the triangle it names.
    const auto& t = s.tris[hit.prim];
    const Vector3d rebuilt = hit.bary[0] * s.points[t[0]] + hit.bary[1] * s.points[t[1]] +
                             hit.bary[2] * s.points[t[2]];
    EXPECT_LT((rebuilt - hit.point).norm(), 1e-12);
    EXPECT_NEAR(hit.bary.sum(), 1.0, 1e-12);
    EXPECT_GE(hit.bary.minCoeff(), -1e-12);
  }
}

TEST(Bvh, SegmentQueriesMatchBruteForce) {
  const Soup s = random_soup(400, 3);
  const Bvh bvh = Bvh::segments(s.points, s.segs, s.seg_entity);
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> pos(-2, 12);
  std::uniform_int_distribution<int> ent(-1, kEntities + 1);
  for (int q = 0; q < 3000; ++q) {
    const Vector3d p(pos(rng), pos(rng), pos(rng));
    const int e = ent(rng);
    const BvhHit hit = bvh.closest(p, e);
    ASSERT_GE(hit.prim, 0);
    if (bvh.has_entity(e)) {
      EXPECT_EQ(s.seg_entity[hit.prim], e);
    }
    EXPECT_NEAR(hit.dist2, brute_dist2(bvh, s.seg_entity, e, p), 1e-12) << "query " << q;
    const auto& g = s.segs[hit.prim];
    const Vector3d rebuilt = hit.bary[0] * s.points[g[0]] + hit.bary[1] * s.points[g[1]];
    EXPECT_LT((rebuilt - hit.point).norm(), 1e-12);
    EXPECT_EQ(hit.bary[2], 0.0);
  }
}

TEST(Bvh, SurfaceMeshOfManyTrianglesMatchesBruteForce) {
  // A wavy height field: many adjacent triangles, queries close to it, where
  // pruning matters most.
  const int n = 40;
  std::vector<Vector3d> pts;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i)
      pts.emplace_back(i * 0.1, j * 0.1, 0.2 * std::sin(i * 0.3) * std::cos(j * 0.2));
  std::vector<std::array<int, 3>> tris;
  std::vector<int> entity;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const int a = i + (n + 1) * j, b = a + 1, c = a + n + 2, d = a + n + 1;
      tris.push_back({a, b, c});
      tris.push_back({a, c, d});
      entity.push_back(i < n / 2 ? 0 : 1);
      entity.push_back(i < n / 2 ? 0 : 1);
    }
  const Bvh bvh = Bvh::triangles(pts, tris, entity);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> xy(-0.5, 4.5), z(-0.5, 0.5);
  for (int q = 0; q < 2000; ++q) {
    const Vector3d p(xy(rng), xy(rng), z(rng));
    for (int e : {-1, 0, 1}) {
      const BvhHit hit = bvh.closest(p, e);
      EXPECT_NEAR(hit.dist2, brute_dist2(bvh, entity, e, p), 1e-12);
    }
  }
}

TEST(Bvh, TwistedQuadGridMatchesBruteForce) {
  // A height field of twisted quads (each a saddle: the checkerboard lift
  // makes every face non-planar), queries close to it; the tree's answer is
  // the nearest bilinear patch, as solving every quad finds it.
  const int n = 24;
  std::vector<Vector3d> pts;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i)
      pts.emplace_back(i * 0.1, j * 0.1, ((i + j) % 2 ? 0.03 : -0.03) + 0.1 * std::sin(i * 0.3));
  std::vector<std::array<int, 4>> quads;
  std::vector<int> entity;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const int a = i + (n + 1) * j;
      quads.push_back({a, a + 1, a + n + 2, a + n + 1});
      entity.push_back(j < n / 2 ? 0 : 1);
    }
  const Bvh bvh = Bvh::quads(pts, quads, entity);
  std::mt19937 rng(8);
  std::uniform_real_distribution<double> xy(-0.3, 2.7), z(-0.3, 0.3);
  for (int q = 0; q < 1000; ++q) {
    const Vector3d p(xy(rng), xy(rng), z(rng));
    for (int e : {-1, 0, 1}) {
      const BvhHit hit = bvh.closest(p, e);
      ASSERT_GE(hit.prim, 0);
      EXPECT_NEAR(hit.dist2, brute_dist2(bvh, entity, e, p), 1e-12) << "query " << q;
      const auto& g = quads[hit.prim];
      const double u = hit.bary[0], v = hit.bary[1];
      const Vector3d rebuilt = (1 - u) * (1 - v) * pts[g[0]] + u * (1 - v) * pts[g[1]] +
                               u * v * pts[g[2]] + (1 - u) * v * pts[g[3]];
      EXPECT_LT((rebuilt - hit.point).norm(), 1e-12);
    }
  }
}

TEST(Bvh, TreesBuiltOnTwoThreadsMatchBruteForce) {
  // Large enough that the entity trees and the all-primitives tree are built
  // side by side and joined: unfiltered queries walk the joined tree.
  const Soup s = random_soup(Bvh::kMinPrimsForTwoThreads + 500, 6);
  const Bvh bvh = Bvh::triangles(s.points, s.tris, s.tri_entity);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> pos(-1, 11);
  for (int q = 0; q < 200; ++q) {
    const Vector3d p(pos(rng), pos(rng), pos(rng));
    for (int e : {-1, 0, kEntities - 1}) {
      const BvhHit hit = bvh.closest(p, e);
      ASSERT_GE(hit.prim, 0);
      EXPECT_NEAR(hit.dist2, brute_dist2(bvh, s.tri_entity, e, p), 1e-12) << "query " << q << ", entity " << e;
    }
  }
}

TEST(Bvh, DegenerateTrianglesAndSegments) {
  const std::vector<Vector3d> pts = {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {5, 5, 5}};
  // A collinear triangle, a triangle collapsed to a point, a zero-length segment.
  const Bvh tri = Bvh::triangles(pts, {{0, 1, 2}, {3, 3, 3}}, {0, 1});
  BvhHit h = tri.closest(Vector3d(1.5, 1, 0), 0);
  EXPECT_NEAR((h.point - Vector3d(1.5, 0, 0)).norm(), 0, 1e-12);
  h = tri.closest(Vector3d(5, 5, 6), 1);
  EXPECT_NEAR((h.point - Vector3d(5, 5, 5)).norm(), 0, 1e-12);
  const Bvh seg = Bvh::segments(pts, {{3, 3}}, {0});
  h = seg.closest(Vector3d(0, 0, 0));
  EXPECT_NEAR(h.dist2, 75, 1e-12);
}

TEST(Bvh, EmptyTreeReturnsNoHit) {
  const Bvh bvh = Bvh::triangles({}, {}, {});
  const BvhHit h = bvh.closest(Vector3d(1, 2, 3), 0);
  EXPECT_EQ(h.prim, -1);
  EXPECT_EQ(h.point, Vector3d(1, 2, 3));
  EXPECT_EQ(Bvh().closest(Vector3d::Zero()).prim, -1);
}

TEST(Bvh, RejectsBadInput) {
  const std::vector<Vector3d> pts = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  EXPECT_THROW(Bvh::triangles(pts, {{0, 1, 3}}, {0}), Error);
  EXPECT_THROW(Bvh::triangles(pts, {{0, 1, 2}}, {}), Error);
  EXPECT_THROW(Bvh::segments(pts, {{-1, 1}}, {0}), Error);
  EXPECT_THROW(Bvh::quads(pts, {{0, 1, 2, 3}}, {0}), Error);
  EXPECT_THROW(Bvh::quads(pts, {{0, 1, 2, 0}}, {}), Error);
}

}  // namespace
}  // namespace hexframe
