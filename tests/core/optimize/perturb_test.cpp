// perturb: the paper's test protocol (interior vertices only, bounded radius,
// reproducible from the seed).
#include <gtest/gtest.h>

#include "hexframe/analysis/topology.h"
#include "hexframe/api.h"
#include "support/mesh_builders.h"

namespace hexframe {
namespace {

using Eigen::Vector3d;

TEST(Perturb, MovesOnlyInteriorVerticesWithinTheRadius) {
  const HexMesh grid = test::make_grid(5, 4, 3, 0.5);
  HexMesh m = grid;
  perturb(m, 0.5, 42);
  const HexTopology topo = build_topology(grid);
  int moved = 0;
  for (int v = 0; v < grid.nverts(); ++v) {
    const double d = (m.points[v] - grid.points[v]).norm();
    if (topo.vert_is_boundary[v]) {
      EXPECT_EQ(m.points[v], grid.points[v]) << v;
    } else {
      // Every edge of the grid has length 0.5: the bound is 0.5 * 0.5.
      EXPECT_LE(d, 0.25 + 1e-12) << v;
      moved += d > 0;
    }
  }
  EXPECT_EQ(moved, 4 * 3 * 2);
}

TEST(Perturb, SameSeedSameMeshOtherSeedOtherMesh) {
  HexMesh a = test::make_grid(4, 4, 4), b = a, c = a;
  perturb(a, 0.3, 7);
  perturb(b, 0.3, 7);
  perturb(c, 0.3, 8);
  EXPECT_EQ(a.points, b.points);
  EXPECT_NE(a.points, c.points);
}

TEST(Perturb, ZeroAmountChangesNothing) {
  const HexMesh grid = test::make_grid(3, 3, 3);
  HexMesh m = grid;
  perturb(m, 0.0, 1);
  EXPECT_EQ(m.points, grid.points);
}

TEST(Perturb, LockedVerticesStay) {
  HexMesh m = test::make_grid(4, 4, 4);
  m.locked.assign(m.nverts(), 0);
  const int v = 2 + 5 * (2 + 5 * 2);
  m.locked[v] = 1;
  const Vector3d before = m.points[v];
  perturb(m, 0.9, 3);
  EXPECT_EQ(m.points[v], before);
}

TEST(Perturb, RadiusScalesWithTheAmount) {
  const HexMesh grid = test::make_grid(6, 6, 6);
  double sum[2] = {0, 0};
  const double amounts[2] = {0.2, 0.6};
  for (int i = 0; i < 2; ++i) {
    HexMesh m = grid;
    perturb(m, amounts[i], 5);
    for (int v = 0; v < grid.nverts(); ++v) sum[i] += (m.points[v] - grid.points[v]).norm();
  }
  // Same seed, same directions and radii fractions: offsets scale exactly.
  EXPECT_NEAR(sum[1] / sum[0], 3.0, 1e-9);
}

}  // namespace
}  // namespace hexframe
