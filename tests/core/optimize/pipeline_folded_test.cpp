// The pipeline's report counts hexes folded on a surface patch (two boundary
// faces on one patch), explains each hex left inverted, and says so when the
// lowest SJ is a folded hex's: here with the boundary fixed
// (BoundaryMode::Fixed), so nothing can unfold them.
#include <gtest/gtest.h>

#include "hexframe/api.h"
#include "hexframe/optimize/pipeline.h"
#include "support/mesh_builders.h"

namespace hexframe {
namespace {

using Eigen::Vector3d;

// A 3 x 1 x 1 row of cubes whose first cube has its -y face swung down into
// the bottom plane z = 0: that face and the bottom face share an edge on one
// patch, and the corners at that edge are flat.
// With lift > 0 the swung face rises to z = lift at y = -1: the two faces
// meet at a small angle (one patch still) and the corners at their edge have
// SJ of about lift, valid but low.
HexMesh folded_row(double lift = 0) {
  HexMesh mesh = test::make_grid(3, 1, 1);
  // Vertex (i, j, k) is i + 4 * (j + 2 * k); the first cube's -y face has
  // (0,0,0) (1,0,0) (1,0,1) (0,0,1): move its top edge to y = -1, z = lift.
  mesh.points[0 + 4 * (0 + 2 * 1)] = Vector3d(0, -1, lift);
  mesh.points[1 + 4 * (0 + 2 * 1)] = Vector3d(1, -1, lift);
  return mesh;
}

// The pipeline with the boundary fixed, so that nothing unfolds the hex.
Report run_fixed(const HexMesh& mesh) {
  Options options;
  options.boundary.mode = BoundaryMode::Fixed;
  std::vector<Vector3d> points = mesh.points;
  return run_pipeline(mesh, points, options, nullptr, nullptr, nullptr);
}

// With the boundary fixed, the folded hex and its neighbour (which shares
// the swung vertex (1, 0, 1)) have only pinned vertices in their inverted
// frames: that reason comes first, per hex and in the message.
TEST(PipelineFolded, ReportCountsFoldedHexesAndSaysWhy) {
  const Report r = run_fixed(folded_row());
  EXPECT_EQ(r.folded_hexes, 1);
  EXPECT_EQ(r.output.inverted, 2);
  ASSERT_EQ(r.remaining_inverted.size(), 2u);
  for (int i = 0; i < 2; ++i) {
    EXPECT_EQ(r.remaining_inverted[i].hex, i);
    EXPECT_EQ(r.remaining_inverted[i].reason, InvertedReason::Pinned);
  }
  EXPECT_NE(r.message.find("still inverted: 2 with a frame whose vertices cannot move"),
            std::string::npos)
      << r.message;
  const std::string json = report_json(r);
  EXPECT_NE(json.find("\"folded_hexes\":1"), std::string::npos);
  EXPECT_NE(json.find("\"remaining_inverted\":[{\"hex\":1,\"reason\":\"pinned\"},"
                      "{\"hex\":2,\"reason\":\"pinned\"}]"),
            std::string::npos)
      << json;
}

TEST(PipelineFolded, SaysSoWhenAFoldedHexHoldsTheMinimum) {
  const Report r = run_fixed(folded_row(0.1));
  EXPECT_EQ(r.folded_hexes, 1);
  EXPECT_EQ(r.output.inverted, 0);
  EXPECT_GT(r.output.min_sj, 0.0);
  EXPECT_LT(r.output.min_sj, 0.2);
  EXPECT_NE(r.message.find("1 hexes are folded on the surface"), std::string::npos) << r.message;
  EXPECT_NE(r.message.find("the lowest SJ is one of theirs"), std::string::npos) << r.message;
}

TEST(PipelineFolded, NothingSaidWithoutFoldedHexes) {
  HexMesh mesh = test::make_grid(3, 1, 1);
  std::vector<Vector3d> points = mesh.points;
  const Report r = run_pipeline(mesh, points, Options{}, nullptr, nullptr, nullptr);
  EXPECT_EQ(r.folded_hexes, 0);
  EXPECT_EQ(r.message.find("folded"), std::string::npos) << r.message;
}

}  // namespace
}  // namespace hexframe
