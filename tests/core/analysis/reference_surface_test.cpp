// make_mesh_surface: closest points, normals and tangents on a box and a ring,
// filtered by patch and curve, and concurrent queries.
#include "hexframe/analysis/reference_surface.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <thread>

#include "hexframe/util/error.h"
#include "support/mesh_builders.h"

namespace hexframe {
namespace {

using Eigen::Vector3d;

constexpr double kPi = 3.14159265358979323846;

// A hollow cylinder: nr layers between radii 1 and 2, nt hexes around, nz
// layers of height 1 (a closed ring, as in boundary_test).
HexMesh make_ring(int nr, int nt, int nz) {
  HexMesh m;
  auto id = [&](int i, int j, int k) { return i + (nr + 1) * ((j % nt) + nt * k); };
  for (int k = 0; k <= nz; ++k)
    for (int j = 0; j < nt; ++j)
      for (int i = 0; i <= nr; ++i) {
        const double r = 1.0 + static_cast<double>(i) / nr, t = 2 * kPi * j / nt;
        m.points.emplace_back(r * std::cos(t), r * std::sin(t), k);
      }
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < nt; ++j)
      for (int i = 0; i < nr; ++i) {
        m.hexes.push_back({id(i, j, k), id(i + 1, j, k), id(i + 1, j + 1, k), id(i, j + 1, k),
                           id(i, j, k + 1), id(i + 1, j, k + 1), id(i + 1, j + 1, k + 1),
                           id(i, j + 1, k + 1)});
        m.hex_tags.push_back(0);
      }
  return m;
}

struct SurfaceCase {
  HexMesh mesh;
  HexTopology topo;
  BoundaryClasses classes;
  std::unique_ptr<ReferenceSurface> surface;
};

SurfaceCase make_case(HexMesh m, BoundaryMode mode = BoundaryMode::Features) {
  SurfaceCase s;
  s.mesh = std::move(m);
  s.topo = build_topology(s.mesh);
  s.classes = classify_boundary(s.mesh, s.topo, {mode, 35.0});
  s.surface = make_mesh_surface(s.mesh, s.mesh.points, s.topo, s.classes);
  return s;
}

// The patch of the box side where coordinate `axis` is `value`.
int side_patch(const SurfaceCase& s, int axis, double value) {
  for (int q = 0; q < s.topo.nboundary(); ++q) {
    bool on = true;
    for (int v : s.topo.boundary[q].verts) on = on && s.mesh.points[v][axis] == value;
    if (on) return s.classes.quad_patch[q];
  }
  return -1;
}

Vector3d clamp_box(const Vector3d& p, double size) {
  return p.cwiseMax(Vector3d::Zero()).cwiseMin(Vector3d::Constant(size));
}

TEST(MakeMeshSurface, BoxSidesProjectOntoTheirPlaneWithTheirNormal) {
  const SurfaceCase s = make_case(test::make_grid(4, 4, 4));
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> pos(-2, 6);
  for (int axis = 0; axis < 3; ++axis)
    for (double value : {0.0, 4.0}) {
      const int patch = side_patch(s, axis, value);
      ASSERT_GE(patch, 0);
      Vector3d normal = Vector3d::Zero();
      normal[axis] = value == 0 ? -1 : 1;
      for (int q = 0; q < 300; ++q) {
        const Vector3d p(pos(rng), pos(rng), pos(rng));
        const SurfacePoint sp = s.surface->closest_on_patch(patch, p);
        Vector3d expect = clamp_box(p, 4);
        expect[axis] = value;
        EXPECT_LT((sp.point - expect).norm(), 1e-12) << p.transpose();
        // Per-patch vertex normals: exact even on the box's edges and corners.
        EXPECT_LT((sp.direction - normal).norm(), 1e-12) << p.transpose();
      }
    }
}

TEST(MakeMeshSurface, UnknownPatchQueriesTheWholeSurface) {
  const SurfaceCase s = make_case(test::make_grid(4, 4, 4));
  std::mt19937 rng(8);
  std::uniform_real_distribution<double> pos(-2, 6);
  for (int patch : {-1, 6, 1000}) {
    for (int q = 0; q < 300; ++q) {
      const Vector3d p(pos(rng), pos(rng), pos(rng));
      const SurfacePoint sp = s.surface->closest_on_patch(patch, p);
      const bool inside = (p.array() > 0).all() && (p.array() < 4).all();
      double expect;
      if (inside) {
        expect = std::min(p.minCoeff(), 4 - p.maxCoeff());
      } else {
        expect = (p - clamp_box(p, 4)).norm();
      }
      EXPECT_NEAR((sp.point - p).norm(), expect, 1e-12) << p.transpose();
      EXPECT_NEAR(sp.direction.norm(), 1.0, 1e-12);
    }
  }
}

TEST(MakeMeshSurface, BoxEdgesAreCurvesWithTheirTangent) {
  const SurfaceCase s = make_case(test::make_grid(4, 4, 4));
  ASSERT_EQ(s.classes.ncurves, 12);
  auto id = [](int i, int j, int k) { return i + 5 * (j + 5 * k); };
  const int curve = s.classes.vert_entity[id(2, 0, 0)];  // the edge y = z = 0
  ASSERT_EQ(s.classes.vert_class[id(2, 0, 0)], VertClass::Feature);
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> pos(-2, 6);
  const double sign = s.surface->closest_on_curve(curve, Vector3d(0, 0, 0)).direction.x();
  for (int q = 0; q < 500; ++q) {
    const Vector3d p(pos(rng), pos(rng), pos(rng));
    const SurfacePoint sp = s.surface->closest_on_curve(curve, p);
    EXPECT_LT((sp.point - Vector3d(std::clamp(p.x(), 0.0, 4.0), 0, 0)).norm(), 1e-12);
    // The four segments of the edge are oriented one way.
    EXPECT_NEAR(sp.direction.x(), sign, 1e-12);
    EXPECT_NEAR(std::abs(sign), 1.0, 1e-12);
    // Unknown curve: the nearest of the twelve box edges.
    double best = 1e300;
    for (int a = 0; a < 3; ++a)
      for (double u : {0.0, 4.0})
        for (double w : {0.0, 4.0}) {
          Vector3d e;
          e[a] = std::clamp(p[a], 0.0, 4.0);
          e[(a + 1) % 3] = u;
          e[(a + 2) % 3] = w;
          best = std::min(best, (p - e).norm());
        }
    const SurfacePoint any = s.surface->closest_on_curve(-1, p);
    EXPECT_NEAR((any.point - p).norm(), best, 1e-12);
    EXPECT_NEAR(any.direction.norm(), 1.0, 1e-12);
  }
}

TEST(MakeMeshSurface, RebuildsCurvesForClassesWithoutFeatureEdges) {
  const SurfaceCase s = make_case(test::make_grid(4, 4, 4));
  BoundaryClasses bare = s.classes;
  bare.feature_edges.clear();
  bare.edge_curve.clear();
  const auto rebuilt = make_mesh_surface(s.mesh, s.mesh.points, s.topo, bare);
  std::mt19937 rng(12);
  std::uniform_real_distribution<double> pos(-2, 6);
  for (int q = 0; q < 500; ++q) {
    const Vector3d p(pos(rng), pos(rng), pos(rng));
    const int curve = q % 13;  // 12 is unknown
    const SurfacePoint a = s.surface->closest_on_curve(curve, p);
    const SurfacePoint b = rebuilt->closest_on_curve(curve, p);
    EXPECT_NEAR((a.point - p).norm(), (b.point - p).norm(), 1e-12);
    EXPECT_NEAR(std::abs(a.direction.dot(b.direction)), 1.0, 1e-12);
  }
}

TEST(MakeMeshSurface, RebuildsASeamCurveInsideOnePatch) {
  // Classes as a CAD model gives them for a cylinder: the outer side is one
  // patch cut by a seam curve at angle 0, which meets the rims at corners.
  const int nt = 16;
  SurfaceCase s = make_case(make_ring(1, nt, 3));
  auto id = [&](int i, int j, int k) { return i + 2 * (j + nt * k); };
  BoundaryClasses cad = s.classes;
  cad.feature_edges.clear();
  cad.edge_curve.clear();
  const int seam = cad.ncurves++;
  cad.vert_class[id(1, 0, 0)] = cad.vert_class[id(1, 0, 3)] = VertClass::Corner;
  cad.vert_entity[id(1, 0, 0)] = cad.vert_entity[id(1, 0, 3)] = -1;
  for (int k : {1, 2}) {
    cad.vert_class[id(1, 0, k)] = VertClass::Feature;
    cad.vert_entity[id(1, 0, k)] = seam;
  }
  const auto surface = make_mesh_surface(s.mesh, s.mesh.points, s.topo, cad);
  SurfacePoint sp = surface->closest_on_curve(seam, Vector3d(3, 0.2, 1.4));
  EXPECT_LT((sp.point - Vector3d(2, 0, 1.4)).norm(), 1e-12);
  EXPECT_NEAR(std::abs(sp.direction.z()), 1, 1e-12);
  // The seam runs between its Feature vertices only (the edges to the
  // corners are not recognised as its own).
  sp = surface->closest_on_curve(seam, Vector3d(2, 0, 5));
  EXPECT_LT((sp.point - Vector3d(2, 0, 2)).norm(), 1e-12);
  // The rims keep their circles, corner included.
  const int rim = cad.vert_entity[id(1, 1, 3)];
  sp = surface->closest_on_curve(rim, Vector3d(2.5, 0, 3.5));
  EXPECT_LT((sp.point - Vector3d(2, 0, 3)).norm(), 1e-12);
}

TEST(MakeMeshSurface, RingNormalsAndTangentsAreSmooth) {
  const int nt = 32;
  const SurfaceCase s = make_case(make_ring(2, nt, 3));
  ASSERT_EQ(s.classes.npatches, 4);
  // The outer side's patch: the one of a surface vertex at radius 2.
  auto id = [&](int i, int j, int k) { return i + 3 * (j + nt * k); };
  const int outer = s.classes.vert_entity[id(2, 0, 1)];
  const int inner = s.classes.vert_entity[id(0, 0, 1)];
  const int rim = s.classes.vert_entity[id(2, 0, 3)];  // top outer circle
  ASSERT_EQ(s.classes.vert_class[id(2, 0, 1)], VertClass::Surface);
  ASSERT_EQ(s.classes.vert_class[id(2, 0, 3)], VertClass::Feature);
  std::mt19937 rng(10);
  std::uniform_real_distribution<double> angle(0, 2 * kPi), height(0.2, 2.8), radius(0.5, 3);
  double worst_outer = 1, worst_inner = 1, worst_tangent = 1;
  int positive = 0, negative = 0;
  for (int q = 0; q < 2000; ++q) {
    const double t = angle(rng);
    const Vector3d radial(std::cos(t), std::sin(t), 0), along(-std::sin(t), std::cos(t), 0);
    const Vector3d p = radius(rng) * radial + Vector3d(0, 0, height(rng));
    const SurfacePoint so = s.surface->closest_on_patch(outer, p);
    const SurfacePoint si = s.surface->closest_on_patch(inner, p);
    // On the polygonal side, between the chord and the circle.
    const double ro = so.point.head<2>().norm(), ri = si.point.head<2>().norm();
    EXPECT_LE(ro, 2 + 1e-12);
    EXPECT_GE(ro, 2 * std::cos(kPi / nt) - 1e-12);
    EXPECT_LE(ri, 1 + 1e-12);
    EXPECT_GE(ri, std::cos(kPi / nt) - 1e-12);
    const Vector3d ro_dir = Vector3d(so.point.x(), so.point.y(), 0).normalized();
    const Vector3d ri_dir = Vector3d(si.point.x(), si.point.y(), 0).normalized();
    EXPECT_NEAR(so.direction.norm(), 1, 1e-12);
    worst_outer = std::min(worst_outer, so.direction.dot(ro_dir));
    worst_inner = std::min(worst_inner, si.direction.dot(-ri_dir));  // outward = toward the axis
    const SurfacePoint sc = s.surface->closest_on_curve(rim, p);
    EXPECT_NEAR(sc.point.z(), 3, 1e-12);
    const Vector3d c_dir = Vector3d(sc.point.x(), sc.point.y(), 0).normalized();
    const Vector3d c_along(-c_dir.y(), c_dir.x(), 0);
    worst_tangent = std::min(worst_tangent, std::abs(sc.direction.dot(c_along)));
    (sc.direction.dot(c_along) > 0 ? positive : negative)++;
  }
  // Face normals alone would be off by up to 180/32 = 5.6 degrees; the
  // interpolated vertex normals stay within a degree of the true normal.
  EXPECT_GT(worst_outer, std::cos(kPi / 180));
  EXPECT_GT(worst_inner, std::cos(kPi / 180));
  EXPECT_GT(worst_tangent, std::cos(kPi / 180));
  // The circle's segments are oriented one way round.
  EXPECT_TRUE(positive == 0 || negative == 0) << positive << " vs " << negative;
}

TEST(MakeMeshSurface, UsesTheGivenReferencePoints) {
  HexMesh m = test::make_grid(2, 2, 2);
  const HexTopology t = build_topology(m);
  const BoundaryClasses c = classify_boundary(m, t, {});
  std::vector<Vector3d> ref = m.points;
  for (Vector3d& p : ref) p = 3 * p + Vector3d(1, 0, 0);  // a box [1, 7] x [0, 6]^2
  const auto surface = make_mesh_surface(m, ref, t, c);
  m.points.assign(m.nverts(), Vector3d::Zero());  // later edits do not matter
  const SurfacePoint sp = surface->closest_on_patch(-1, Vector3d(10, 3, 3));
  EXPECT_LT((sp.point - Vector3d(7, 3, 3)).norm(), 1e-12);
  EXPECT_LT((sp.direction - Vector3d(1, 0, 0)).norm(), 1e-12);
}

TEST(MakeMeshSurface, WorksWithCornersModeClasses) {
  const SurfaceCase s = make_case(test::make_grid(3, 3, 3), BoundaryMode::Corners);
  const SurfacePoint sp = s.surface->closest_on_patch(side_patch(s, 2, 3.0), Vector3d(1, 2, 5));
  EXPECT_LT((sp.point - Vector3d(1, 2, 3)).norm(), 1e-12);
  EXPECT_LT((sp.direction - Vector3d(0, 0, 1)).norm(), 1e-12);
}

TEST(MakeMeshSurface, NoCurvesGivesTheSurfacePointAndNoTangent) {
  HexMesh m = test::make_grid(2, 2, 2);
  const HexTopology t = build_topology(m);
  const BoundaryClasses c = classify_boundary(m, t, {BoundaryMode::Features, 120.0});
  ASSERT_EQ(c.ncurves, 0);
  const auto surface = make_mesh_surface(m, m.points, t, c);
  const SurfacePoint sp = surface->closest_on_curve(0, Vector3d(1, 1, 5));
  EXPECT_LT((sp.point - Vector3d(1, 1, 2)).norm(), 1e-12);
  EXPECT_EQ(sp.direction, Vector3d::Zero());
}

TEST(MakeMeshSurface, ConcurrentQueriesMatchSerialOnes) {
  const SurfaceCase s = make_case(make_ring(2, 24, 3));
  std::vector<Vector3d> queries;
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> pos(-3, 3);
  for (int q = 0; q < 4000; ++q) queries.emplace_back(pos(rng), pos(rng), pos(rng) + 1.5);
  auto run = [&](int begin, int end, std::vector<Vector3d>& out) {
    for (int q = begin; q < end; ++q) {
      const int entity = q % 5;
      out[q] = s.surface->closest_on_patch(entity, queries[q]).point +
               s.surface->closest_on_curve(entity, queries[q]).direction;
    }
  };
  std::vector<Vector3d> serial(queries.size()), parallel(queries.size());
  run(0, static_cast<int>(queries.size()), serial);
  std::vector<std::thread> threads;
  for (int k = 0; k < 4; ++k)
    threads.emplace_back(run, k * 1000, (k + 1) * 1000, std::ref(parallel));
  for (auto& th : threads) th.join();
  for (size_t q = 0; q < queries.size(); ++q) EXPECT_EQ(serial[q], parallel[q]);
}

TEST(MakeMeshSurface, CollapsedAndFlatMeshesGiveFiniteAnswers) {
  HexMesh m = test::make_grid(2, 2, 2);
  for (Vector3d& p : m.points) p = Vector3d(1, 2, 3);
  const SurfaceCase s = make_case(m);
  const SurfacePoint sp = s.surface->closest_on_patch(0, Vector3d(5, 5, 5));
  EXPECT_EQ(sp.point, Vector3d(1, 2, 3));
  EXPECT_TRUE(sp.direction.allFinite());
  const SurfacePoint sc = s.surface->closest_on_curve(0, Vector3d(5, 5, 5));
  EXPECT_TRUE(sc.point.allFinite());
  EXPECT_TRUE(sc.direction.allFinite());
  // A grid squashed flat in z: top and bottom coincide, normals still finite.
  HexMesh flat = test::make_grid(3, 3, 1);
  for (Vector3d& p : flat.points) p.z() = 0;
  const SurfaceCase f = make_case(flat);
  for (int patch = -1; patch < f.classes.npatches; ++patch) {
    const SurfacePoint q = f.surface->closest_on_patch(patch, Vector3d(1.5, 1.5, 1));
    EXPECT_TRUE(q.point.allFinite());
    EXPECT_TRUE(q.direction.allFinite());
  }
}

TEST(MakeMeshSurface, RejectsMismatchedInput) {
  const HexMesh m = test::make_grid(2, 2, 2);
  const HexTopology t = build_topology(m);
  const BoundaryClasses c = classify_boundary(m, t, {});
  std::vector<Vector3d> short_points(m.points.begin(), m.points.end() - 1);
  EXPECT_THROW(make_mesh_surface(m, short_points, t, c), Error);
  BoundaryClasses bad = c;
  bad.quad_patch.pop_back();
  EXPECT_THROW(make_mesh_surface(m, m.points, t, bad), Error);
  bad = c;
  bad.feature_edges[0] = {13, 14};  // 13 is the interior vertex of a 2x2x2 grid
  EXPECT_THROW(make_mesh_surface(m, m.points, t, bad), Error);
}

}  // namespace
}  // namespace hexframe
