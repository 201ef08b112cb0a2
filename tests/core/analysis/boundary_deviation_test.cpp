// BoundaryDeviation and make_mesh_surface on a grid whose top is twisted:
// the deviation is the distance to the input's boundary faces as bilinear
// patches, checked against a fine sampling of those faces.
#include "hexframe/analysis/boundary_deviation.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "hexframe/analysis/reference_surface.h"
#include "support/mesh_builders.h"

namespace hexframe {
namespace {

using Eigen::Vector3d;

constexpr int kN = 4;         // hexes per side in x and y, 2 layers in z
constexpr double kLift = 0.4; // the top's checkerboard: every top face twisted by 4 kLift

// The top vertices of a 4 x 4 x 2 grid go up and down by kLift in a
// checkerboard, so each top face is a saddle whose 4-triangle split is up to
// |twist| / 16 = 0.1 away from it.
HexMesh twisted_grid() {
  HexMesh m = test::make_grid(kN, kN, 2);
  for (Vector3d& p : m.points)
    if (p.z() == 2) p.z() += ((static_cast<int>(p.x()) + static_cast<int>(p.y())) % 2 ? -kLift : kLift);
  return m;
}

struct Faces {
  std::vector<std::array<Vector3d, 4>> corners;  // per boundary quad
  std::vector<int> patch;
};

// The smallest distance from p to the (n+1)^2 bilinear samples of each
// boundary quad whose patch passes `keep`, and the largest sampling error
// over those quads (any patch point is within it of a sample).
template <class Keep>
double sampled_distance(const Faces& f, const Vector3d& p, int n, Keep keep, double& error) {
  double best = std::numeric_limits<double>::infinity();
  error = 0;
  for (size_t q = 0; q < f.corners.size(); ++q) {
    if (!keep(f.patch[q])) continue;
    const auto& c = f.corners[q];
    for (int i = 0; i <= n; ++i)
      for (int j = 0; j <= n; ++j) {
        const double u = double(i) / n, v = double(j) / n;
        const Vector3d x = (1 - u) * (1 - v) * c[0] + u * (1 - v) * c[1] + u * v * c[2] +
                           (1 - u) * v * c[3];
        best = std::min(best, (x - p).squaredNorm());
      }
    const double pu = std::max((c[1] - c[0]).norm(), (c[2] - c[3]).norm());
    const double pv = std::max((c[3] - c[0]).norm(), (c[2] - c[1]).norm());
    error = std::max(error, (pu + pv) / (2.0 * n));
  }
  return std::sqrt(best);
}

struct Case {
  HexMesh mesh = twisted_grid();
  HexTopology topo = build_topology(mesh);
  BoundaryClasses classes = classify_boundary(mesh, topo, {BoundaryMode::Features, 35.0});
  std::unique_ptr<ReferenceSurface> surface =
      make_mesh_surface(mesh, mesh.points, topo, classes);
  Faces faces;
  Case() {
    for (int q = 0; q < topo.nboundary(); ++q) {
      std::array<Vector3d, 4> c;
      for (int i = 0; i < 4; ++i) c[i] = mesh.points[topo.boundary[q].verts[i]];
      faces.corners.push_back(c);
      faces.patch.push_back(classes.quad_patch[q]);
    }
  }
};

constexpr int kSamples = 64;  // per side of each face

TEST(BoundaryDeviation, IsTheDistanceToTheBilinearFaces) {
  const Case s;
  WorkerPool pool(1);
  const BoundaryDeviation meter(s.mesh, s.topo, s.classes, *s.surface, s.mesh.points, pool);
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> off(-0.45, 0.45), up(-0.3, 0.3);
  int checked = 0;
  for (int v = 0; v < s.mesh.nverts(); ++v) {
    const Vector3d& x0 = s.mesh.points[v];
    if (std::abs(x0.z() - 2) > kLift + 1e-9 || x0.x() == 0 || x0.x() == kN || x0.y() == 0 ||
        x0.y() == kN)
      continue;  // the top's inner vertices
    // The patches of v's boundary quads: what the meter measures against.
    std::vector<int> patches;
    for (int q = 0; q < s.topo.nboundary(); ++q)
      for (int w : s.topo.boundary[q].verts)
        if (w == v) patches.push_back(s.classes.quad_patch[q]);
    auto keep = [&](int patch) {
      return std::find(patches.begin(), patches.end(), patch) != patches.end();
    };
    for (int k = 0; k < 12; ++k) {
      const Vector3d x = x0 + Vector3d(off(rng), off(rng), up(rng));
      double error;
      const double sampled = sampled_distance(s.faces, x, kSamples, keep, error);
      const double d = meter.at(v, x);
      EXPECT_LE(d, sampled + 1e-12) << "vertex " << v << " at " << x.transpose();
      EXPECT_GE(d, sampled - error) << "vertex " << v << " at " << x.transpose();
      ++checked;
    }
  }
  EXPECT_EQ(checked, 9 * 12);
  // At its input position every vertex is on the faces.
  EXPECT_EQ(meter.measure(s.mesh.points, pool), 0.0);
}

TEST(MakeMeshSurface, ClosestPointIsOnTheBilinearFacesAndNearest) {
  const Case s;
  std::mt19937 rng(18);
  std::uniform_real_distribution<double> xy(0.2, kN - 0.2), z(1.4, 2.6);
  for (int k = 0; k < 60; ++k) {
    const Vector3d p(xy(rng), xy(rng), z(rng));
    const SurfacePoint sp = s.surface->closest_on_patch(-1, p);
    double error;
    const double sampled = sampled_distance(s.faces, p, kSamples, [](int) { return true; }, error);
    const double d = (sp.point - p).norm();
    EXPECT_LE(d, sampled + 1e-12) << p.transpose();
    EXPECT_GE(d, sampled - error) << p.transpose();
    // The point lies on the faces: its own distance to them is 0 up to sampling.
    double on_error;
    EXPECT_LE(sampled_distance(s.faces, sp.point, kSamples, [](int) { return true; }, on_error),
              on_error);
    EXPECT_NEAR(sp.direction.norm(), 1.0, 1e-12);
    const bool on_top = sp.point.z() > 1.5 && (sp.point.head<2>().array() > 1e-9).all() &&
                        (sp.point.head<2>().array() < kN - 1e-9).all();
    if (on_top) {
      EXPECT_GT(sp.direction.z(), 0.5);  // outward from the top
    }
  }
}

TEST(BoundaryDeviation, MeasureDoesNotDependOnTheThreadCount) {
  const Case s;
  std::mt19937 rng(19);
  std::uniform_real_distribution<double> off(-0.3, 0.3);
  std::vector<Vector3d> moved = s.mesh.points;
  for (int v = 0; v < s.mesh.nverts(); ++v)
    if (s.topo.vert_is_boundary[v]) moved[v] += Vector3d(off(rng), off(rng), off(rng));
  WorkerPool one(1), four(4);
  const BoundaryDeviation meter(s.mesh, s.topo, s.classes, *s.surface, s.mesh.points, one);
  const double serial = meter.measure(moved, one);
  EXPECT_GT(serial, 0);
  EXPECT_EQ(serial, meter.measure(moved, four));
}

}  // namespace
}  // namespace hexframe
