// explain_inverted: each reason on a mesh made for it, in the order the
// header gives (pinned before folded before "at the bound").
#include "hexframe/optimize/explain_inverted.h"

#include <gtest/gtest.h>

#include "hexframe/analysis/quality.h"
#include "support/mesh_builders.h"

namespace hexframe {
namespace {

using Eigen::Vector3d;

struct Case {
  HexMesh mesh;
  HexTopology topo;
  BoundaryClasses classes;
  std::vector<double> sj;
  std::vector<double> dev;
  explicit Case(HexMesh m, BoundaryMode mode) : mesh(std::move(m)) {
    topo = build_topology(mesh);
    BoundaryOptions bo;
    bo.mode = mode;
    classes = classify_boundary(mesh, topo, bo);
    sj = quality_stats(mesh).sj;
    dev.assign(mesh.nverts(), 0.0);
  }
  std::vector<InvertedHex> run(bool corners_move, double bound = -1) const {
    return explain_inverted(mesh, topo, classes, mesh.points, sj, corners_move, dev, bound);
  }
};

// A 3 x 1 x 1 row whose first cube has its -y face swung flat onto z = 0
// (two faces on one patch, flat corners; as in pipeline_folded_test).
HexMesh folded_row() {
  HexMesh mesh = test::make_grid(3, 1, 1);
  mesh.points[0 + 4 * (0 + 2 * 1)] = Vector3d(0, -1, 0);
  mesh.points[1 + 4 * (0 + 2 * 1)] = Vector3d(1, -1, 0);
  return mesh;
}

// Hexes 0 (folded) and 1 (it shares the swung vertex (1, 0, 1)) are inverted.
TEST(ExplainInverted, FixedBoundaryIsPinned) {
  const Case c(folded_row(), BoundaryMode::Fixed);
  const auto e = c.run(true);
  ASSERT_EQ(e.size(), 2u);
  for (int i = 0; i < 2; ++i) {
    EXPECT_EQ(e[i].hex, i);
    EXPECT_EQ(e[i].reason, InvertedReason::Pinned);
  }
}

TEST(ExplainInverted, CornersArePinnedOnlyWhenTheyMayNotSlide) {
  const Case c(folded_row(), BoundaryMode::Corners);
  const auto pinned = c.run(false);
  ASSERT_EQ(pinned.size(), 2u);
  EXPECT_EQ(pinned[0].reason, InvertedReason::Pinned);
  EXPECT_EQ(pinned[1].reason, InvertedReason::Pinned);
  // Sliding corners: what is left is the fold itself, and the neighbour
  // could have been fixed.
  const auto sliding = c.run(true);
  ASSERT_EQ(sliding.size(), 2u);
  EXPECT_EQ(sliding[0].reason, InvertedReason::Folded);
  EXPECT_EQ(sliding[1].reason, InvertedReason::NotReached);
}

// An interior corner pushed through its hex: free to move, so the reason is
// the bound when a boundary vertex of the hex sits at it, else the stages.
TEST(ExplainInverted, AtTheBoundOrNotReached) {
  HexMesh mesh = test::make_grid(3, 3, 3);
  const int centre = 1 + 4 * (1 + 4 * 1);  // interior vertex (1, 1, 1)
  mesh.points[centre] = Vector3d(-0.5, 1, 1);
  Case c(std::move(mesh), BoundaryMode::Features);
  const auto plain = c.run(true, 0.01);
  ASSERT_FALSE(plain.empty());
  for (const InvertedHex& e : plain) EXPECT_EQ(e.reason, InvertedReason::NotReached) << e.hex;
  const int h = plain[0].hex;
  int boundary_vertex = -1;
  for (int v : c.mesh.hexes[h])
    if (c.topo.vert_is_boundary[v]) boundary_vertex = v;
  ASSERT_GE(boundary_vertex, 0);
  c.dev[boundary_vertex] = 0.0095;
  EXPECT_EQ(c.run(true, 0.01)[0].reason, InvertedReason::AtBound);
  EXPECT_EQ(c.run(true, -1)[0].reason, InvertedReason::NotReached);  // no bound, no such reason
}

TEST(ExplainInverted, ValidMeshHasNothingToExplain) {
  const Case c(test::make_grid(2, 2, 2), BoundaryMode::Fixed);
  EXPECT_TRUE(c.run(false).empty());
}

}  // namespace
}  // namespace hexframe
