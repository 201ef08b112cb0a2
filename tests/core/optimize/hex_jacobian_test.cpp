#include "hexframe/optimize/hex_jacobian.h"

#include <gtest/gtest.h>

#include "hexframe/analysis/quality.h"
#include "hexframe/api.h"
#include "support/mesh_builders.h"

namespace hexframe {
namespace {

// One numbering: frame k of hex_jacobian is frame k of analysis/quality.h,
// centre first.
TEST(HexJacobian, FramesAreNumberedAsInQuality) {
  HexMesh m = test::make_grid(2, 2, 2);
  perturb(m, 0.4, 3);
  for (int h = 0; h < m.nhexes(); ++h) {
    const auto p = m.hex_corners(h);
    for (int k = 0; k < kHexNumFrames; ++k) {
      bool degenerate = false;
      EXPECT_NEAR(frame_scaled_det(hex_frame_matrix(p, k)), hex_frame_sj(p, k, degenerate), 1e-14)
          << "hex " << h << " frame " << k;
    }
  }
  // The centre frame is 0: the unit cube's is the identity.
  EXPECT_LT((hex_frame_matrix(test::unit_cube(), 0) - Eigen::Matrix3d::Identity()).norm(), 1e-15);
}

TEST(HexJacobian, FramesOfCornerAreTheFramesThatUseIt) {
  for (int lv = 0; lv < 8; ++lv) {
    unsigned uses = 0;
    int n = 0, prev = -1;
    for (int k = 0; k < kHexNumFrames; ++k)
      if (hex_frame_uses(k, lv)) {
        uses |= 1u << k;
        ASSERT_LT(n, 5);
        EXPECT_EQ(kFramesOfCorner.f[lv][n++], k);
        EXPECT_GT(k, prev);
        prev = k;
      }
    EXPECT_EQ(n, 5);
    EXPECT_EQ(kFramesOfCorner.uses[lv], uses);
    EXPECT_EQ(kFramesOfCorner.f[lv][0], 0);  // every corner moves the centre frame
  }
}

// hex_frame_sj_grad: hex_frame_sj's value up to rounding, and the gradient of
// frame_scaled_det_gradient through the corner's coefficients.
TEST(HexJacobian, CornerGradientAgreesWithTheMatrixGradient) {
  HexMesh m = test::make_grid(2, 2, 2);
  perturb(m, 0.5, 11);
  for (int h = 0; h < m.nhexes(); ++h) {
    const auto p = m.hex_corners(h);
    for (int lv = 0; lv < 8; ++lv)
      for (int k : kFramesOfCorner.f[lv]) {
        double q = 0;
        Eigen::Vector3d g;
        ASSERT_TRUE(hex_frame_sj_grad(p, k, lv, q, g));
        bool degenerate = false;
        EXPECT_NEAR(q, hex_frame_sj(p, k, degenerate), 1e-15);
        double q2 = 0;
        Eigen::Matrix3d dq;
        ASSERT_TRUE(frame_scaled_det_gradient(hex_frame_matrix(p, k), q2, dq));
        const Eigen::Vector3d g2 = dq * hex_frame_coeff(k, lv);
        EXPECT_LT((g - g2).norm(), 1e-9 * (1 + g2.norm())) << "hex " << h << " corner " << lv << " frame " << k;
      }
  }
}

}  // namespace
}  // namespace hexframe
