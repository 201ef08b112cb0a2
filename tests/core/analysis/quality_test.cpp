// Verdict's hex scaled Jacobian against values derived by hand, and the
// statistics built on it.
#include "hexframe/analysis/quality.h"

#include <gtest/gtest.h>

#include <cmath>

#include "support/mesh_builders.h"

using hexframe::hex_scaled_jacobian;
using hexframe::test::unit_cube;
using Eigen::Vector3d;

TEST(ScaledJacobian, UnitCubeIsOne) { EXPECT_DOUBLE_EQ(hex_scaled_jacobian(unit_cube()), 1.0); }

TEST(ScaledJacobian, ScaleAndTranslationDoNotMatter) {
  auto c = unit_cube();
  for (auto& p : c) p = 1e-5 * p + Vector3d(3, -2, 7);
  EXPECT_NEAR(hex_scaled_jacobian(c), 1.0, 1e-12);
  for (auto& p : c) p = 1e10 * p;
  EXPECT_NEAR(hex_scaled_jacobian(c), 1.0, 1e-12);
}

// Shear x += s z: a parallelepiped, every corner frame and the centre frame
// have det 1 and lengths 1, 1, sqrt(1 + s^2), so SJ = 1 / sqrt(1 + s^2).
TEST(ScaledJacobian, ShearedHexMatchesHandValue) {
  const double s = 0.75;
  auto c = unit_cube();
  for (auto& p : c) p.x() += s * p.z();
  EXPECT_NEAR(hex_scaled_jacobian(c), 1.0 / std::sqrt(1.0 + s * s), 1e-14);
}

// Top face shrunk to side t about its centre: with d = (1 - t) / 2, every
// corner frame has one edge (d, d, 1) against two orthogonal unit-direction
// edges, giving 1 / sqrt(1 + 2 d^2); the centre frame is orthogonal (1).
TEST(ScaledJacobian, TaperedHexMatchesHandValue) {
  const double t = 0.5, d = (1 - t) / 2;
  auto c = unit_cube();
  for (int lv = 4; lv < 8; ++lv) {
    c[lv].x() = d + t * c[lv].x();
    c[lv].y() = d + t * c[lv].y();
  }
  EXPECT_NEAR(hex_scaled_jacobian(c), 1.0 / std::sqrt(1.0 + 2 * d * d), 1e-14);
}

TEST(ScaledJacobian, MirroredHexIsMinusOne) {
  auto c = unit_cube();
  for (auto& p : c) p.x() = -p.x();
  EXPECT_DOUBLE_EQ(hex_scaled_jacobian(c), -1.0);
}

TEST(ScaledJacobian, CollapsedEdgeIsDegenerate) {
  auto c = unit_cube();
  c[1] = c[0];
  EXPECT_DOUBLE_EQ(hex_scaled_jacobian(c), -1.0);
}

// A corner pushed through the opposite face inverts that corner only.
TEST(ScaledJacobian, PushedCornerIsNegative) {
  auto c = unit_cube();
  c[6] = Vector3d(0.2, 0.2, 0.2);
  EXPECT_LT(hex_scaled_jacobian(c), 0.0);
}

TEST(QualityStats, CountsAndHistogramOfAMixedGrid) {
  auto mesh = hexframe::test::make_grid(3, 1, 1);
  // Invert hex 2 (the last one) by moving two of its far corners behind its near face.
  mesh.points[3] += Vector3d(-1.5, 0, 0);
  mesh.points[11] += Vector3d(-1.5, 0, 0);
  const auto s = hexframe::quality_stats(mesh, 2);
  ASSERT_EQ(s.nhexes, 3);
  EXPECT_EQ(s.nverts, 16);
  EXPECT_DOUBLE_EQ(s.sj[0], 1.0);
  EXPECT_DOUBLE_EQ(s.sj[1], 1.0);
  EXPECT_LE(s.sj[2], 0.0);
  EXPECT_EQ(s.inverted, 1);  // vertices 3 and 11 belong to hex 2 alone
  EXPECT_EQ(s.min_sj, std::min({s.sj[0], s.sj[1], s.sj[2]}));
  EXPECT_NEAR(s.mean_sj, (s.sj[0] + s.sj[1] + s.sj[2]) / 3, 1e-15);
  int total = 0;
  for (int n : s.histogram) total += n;
  EXPECT_EQ(total, 3);
  EXPECT_EQ(s.histogram[19], 2);  // the two untouched cubes
  ASSERT_EQ(s.worst.size(), 2u);
  EXPECT_LE(s.sj[s.worst[0]], s.sj[s.worst[1]]);
}

TEST(QualityStats, EmptyMeshHasNoHexes) {
  hexframe::HexMesh mesh;
  const auto s = hexframe::quality_stats(mesh);
  EXPECT_EQ(s.nhexes, 0);
  EXPECT_EQ(s.inverted, 0);
}

// A box of sides 1, 2, 4: edge ratio 1/4; each frame is diag(1, 2, 4) (the
// centre frame's columns are 4x that), whose Frobenius condition number is
// sqrt(1 + 4 + 16) sqrt(1 + 1/4 + 1/16) / 3 = sqrt(21 * 21/16) / 3 = 7/4.
TEST(EdgeRatioAndCondition, BoxMatchesHandValues) {
  auto c = unit_cube();
  for (auto& p : c) p = Vector3d(p.x(), 2 * p.y(), 4 * p.z());
  EXPECT_NEAR(hexframe::hex_edge_ratio(c), 0.25, 1e-15);
  EXPECT_NEAR(hexframe::hex_condition(c), 1.75, 1e-14);
  EXPECT_NEAR(hexframe::hex_condition(unit_cube()), 1.0, 1e-15);
  for (double scale : {1e-200, 1e200}) {
    auto d = c;
    for (auto& p : d) p *= scale;
    EXPECT_NEAR(hexframe::hex_edge_ratio(d), 0.25, 1e-15) << scale;
  }
}

// The blind spot the edge ratio is for: a hex with its top face squeezed
// flat along x keeps a positive SJ while its x edges there vanish.
TEST(EdgeRatioAndCondition, SeeAnEdgeTheScaledJacobianDoesNot) {
  auto c = unit_cube();
  c[5].x() = c[4].x() + 1e-9;
  c[6].x() = c[7].x() + 1e-9;
  EXPECT_GT(hex_scaled_jacobian(c), 0.0);
  EXPECT_LT(hexframe::hex_edge_ratio(c), 1e-8);
  EXPECT_GT(hexframe::hex_condition(c), 1e7);
}

TEST(EdgeRatioAndCondition, InvertedFrameHasInfiniteCondition) {
  auto c = unit_cube();
  c[6] = Vector3d(0.2, 0.2, 0.2);
  EXPECT_TRUE(std::isinf(hexframe::hex_condition(c)));
  for (auto& p : c) p = 1e200 * p;  // no overflow at the top of the range
  EXPECT_TRUE(std::isinf(hexframe::hex_condition(c)));
  EXPECT_NEAR(hexframe::hex_condition([] {
                auto u = unit_cube();
                for (auto& p : u) p *= 1e-200;
                return u;
              }()),
              1.0, 1e-12);
}

TEST(QualityStats, CountsCollapsedHexesAndTheirRatio) {
  auto mesh = hexframe::test::make_grid(2, 1, 1);
  // Squeeze hex 1's far x edges (x = 2) onto x = 1 + 1e-6, keeping it valid.
  for (int v = 0; v < mesh.nverts(); ++v)
    if (mesh.points[v].x() > 1.5) mesh.points[v].x() = 1 + 1e-6;
  const auto s = hexframe::quality_stats(mesh);
  EXPECT_EQ(s.collapsed, 1);
  EXPECT_NEAR(s.min_edge_ratio, 1e-6, 1e-12);
  EXPECT_GT(s.max_condition, 1e5);
  const auto grid = hexframe::quality_stats(hexframe::test::make_grid(2, 2, 2));
  EXPECT_EQ(grid.collapsed, 0);
  EXPECT_DOUBLE_EQ(grid.min_edge_ratio, 1.0);
  EXPECT_NEAR(grid.max_condition, 1.0, 1e-15);
}
