// The scaled Jacobian and its gradients over the whole double range
// (util/sj_columns.h): the same hex scaled by a power of two gives the same
// SJ bit for bit and the gradient times the inverse power, from 2^-1000 to
// 2^1000; decimal scales (1e-300 .. 1e300) agree to rounding; the three
// places that form the products (quality.h's hex_frame_sj, hex_jacobian's
// frame_scaled_det and frame_scaled_det_gradient) agree with each other; and
// a hex at ordinary scale gives exactly the plain formula's value.
#include <gtest/gtest.h>

#include <array>
#include <cmath>

#include "hexframe/analysis/quality.h"
#include "hexframe/optimize/hex_jacobian.h"
#include "support/mesh_builders.h"

using namespace hexframe;
using Eigen::Vector3d;

namespace {

// A fixed, irregular, valid hex (a unit cube with every corner moved).
std::array<Vector3d, 8> skewed_hex() {
  auto c = test::unit_cube();
  const double d[8][3] = {{0.05, -0.02, 0.01}, {0.1, 0.03, -0.04}, {-0.03, 0.08, 0.02}, {0.02, -0.05, 0.06},
                          {-0.04, 0.01, -0.07}, {0.06, -0.02, 0.03}, {0.01, 0.04, 0.09}, {-0.08, 0.02, -0.01}};
  for (int lv = 0; lv < 8; ++lv) c[lv] += Vector3d(d[lv][0], d[lv][1], d[lv][2]);
  return c;
}

std::array<Vector3d, 8> scaled(std::array<Vector3d, 8> c, double s) {
  for (auto& p : c) p *= s;
  return c;
}

}  // namespace

TEST(SjScale, PowersOfTwoGiveTheSameValueBitForBit) {
  const auto unit = skewed_hex();
  const double sj = hex_scaled_jacobian(unit);
  ASSERT_GT(sj, 0.5);
  for (int e = -1000; e <= 1000; e += 25) {
    SCOPED_TRACE(e);
    const auto c = scaled(unit, std::ldexp(1.0, e));
    EXPECT_EQ(hex_scaled_jacobian(c), sj);
    for (int k = 0; k < kHexNumFrames; ++k) {
      const Eigen::Matrix3d m0 = hex_frame_matrix(unit, k), m = hex_frame_matrix(c, k);
      EXPECT_EQ(frame_scaled_det(m), frame_scaled_det(m0));
      double q0, q;
      Eigen::Matrix3d g0, g;
      ASSERT_TRUE(frame_scaled_det_gradient(m0, q0, g0));
      ASSERT_TRUE(frame_scaled_det_gradient(m, q, g));
      EXPECT_EQ(q, q0);
      // dq/dm scales as 1/length: exactly 2^-e times
      for (int i = 0; i < 9; ++i) EXPECT_EQ(g(i), std::ldexp(g0(i), -e)) << i;
    }
  }
}

TEST(SjScale, DecimalScalesAgreeToRounding) {
  const auto unit = skewed_hex();
  const double sj = hex_scaled_jacobian(unit);
  for (double s : {1e-300, 1e-200, 1e-155, 1e-100, 1e-55, 1e55, 1e100, 1e155, 1e200, 1e300}) {
    SCOPED_TRACE(s);
    EXPECT_NEAR(hex_scaled_jacobian(scaled(unit, s)), sj, 1e-14);
    // a mirrored copy is -1 at every scale... of its worst frame
    auto m = scaled(unit, s);
    for (auto& p : m) p.x() = -p.x();
    EXPECT_LT(hex_scaled_jacobian(m), 0);
  }
}

TEST(SjScale, TheThreeFormulasAgreeAtEveryScale) {
  const auto unit = skewed_hex();
  for (double s : {1e-300, 1e-60, 1.0, 1e60, 1e300}) {
    SCOPED_TRACE(s);
    const auto c = scaled(unit, s);
    for (int lv = 0; lv < 8; ++lv) {
      bool degenerate = false;
      const double a = hex_frame_sj(c, 1 + lv, degenerate);  // corner frame lv
      EXPECT_FALSE(degenerate);
      EXPECT_NEAR(frame_scaled_det(hex_frame_matrix(c, 1 + lv)), a, 1e-15);
    }
    bool degenerate = false;
    EXPECT_NEAR(frame_scaled_det(hex_frame_matrix(c, 0)), hex_frame_sj(c, 0, degenerate), 1e-15);
  }
}

TEST(SjScale, OrdinaryScalesKeepThePlainFormula) {
  // in range the value is the plain det / sqrt(la lb lc), unchanged
  const auto c = skewed_hex();
  for (int lv = 0; lv < 8; ++lv) {
    Vector3d a, b, d;
    hex_frame_columns(c, 1 + lv, a, b, d);
    const double plain = a.dot(b.cross(d)) / std::sqrt(a.squaredNorm() * b.squaredNorm() * d.squaredNorm());
    bool degenerate = false;
    EXPECT_EQ(hex_frame_sj(c, 1 + lv, degenerate), plain);
  }
}

TEST(SjScale, OnlyAZeroColumnIsDegenerate) {
  auto c = skewed_hex();
  c[1] = c[0];  // edge 0-1 of length 0: corner frames 0 and 1 are degenerate
  bool degenerate = false;
  EXPECT_EQ(hex_frame_sj(c, 1, degenerate), -1.0);
  EXPECT_TRUE(degenerate);
  EXPECT_EQ(hex_scaled_jacobian(c), -1.0);
  double q;
  Eigen::Matrix3d g;
  EXPECT_FALSE(frame_scaled_det_gradient(hex_frame_matrix(c, 1), q, g));
  // an edge of 1e-200 in a unit hex is short, not zero: a real (small) value
  c = skewed_hex();
  c[0] = Vector3d(0, 0, 0);  // so that the short edge is not lost to rounding
  c[1] = Vector3d(1e-200, 0, 0);
  degenerate = false;
  const double v = hex_frame_sj(c, 1, degenerate);
  EXPECT_FALSE(degenerate);
  EXPECT_TRUE(std::isfinite(v));
  EXPECT_TRUE(frame_scaled_det_gradient(hex_frame_matrix(c, 1), q, g));
  EXPECT_NEAR(q, v, 1e-15);
}
