// The edge-ratio bound (Options::min_edge_ratio) on Gmsh subdivision meshes,
// the meshes on which polish used to raise the SJ by collapsing edges (issue
// 23): no hex comes out with an edge ratio below min(the input's lowest,
// 0.05), and none is collapsed, on the CAD path and on the mesh-only path.
#include <cstdio>
#include <string>

#include "gmsh_plugin/gmsh_fixtures.h"
#include "hexframe/api.h"
#include "hexframe_gmsh/optimize.h"
#include "support/temp_dir.h"

namespace hexframe::test {
namespace {

namespace hg = hexframe::gmsh;

using EdgeRatioOnGmsh = GmshTest;

// The bound the collapsed-edge issue sets for every result.
double ratio_bound(const QualityStats& input) { return std::min(input.min_edge_ratio, 0.05); }

TEST_F(EdgeRatioOnGmsh, FilletedHubOnCadKeepsEveryEdge) {
  make_filleted_hub();
  mesh_subdivision(0.12);
  const QualityStats before = model_quality();
  ASSERT_EQ(before.collapsed, 0);
  const Report r = hg::optimize(Options{});
  const QualityStats after = model_quality();
  EXPECT_EQ(after.inverted, 0) << r.message;
  EXPECT_EQ(after.collapsed, 0) << r.message;
  EXPECT_GE(after.min_edge_ratio, ratio_bound(before)) << r.message;
  EXPECT_GT(after.min_sj, before.min_sj) << r.message;
  EXPECT_EQ(r.output.collapsed, after.collapsed);
}

TEST_F(EdgeRatioOnGmsh, BoxMinusCylinderMeshOnlyKeepsEveryEdge) {
  make_box_minus_cylinder();
  mesh_subdivision(0.08);
  TempDir dir;
  const std::string path = (dir.path() / "box_minus_cylinder.msh").string();
  ::gmsh::write(path);
  HexMesh mesh = read_mesh(path);
  const QualityStats before = quality_stats(mesh);
  ASSERT_EQ(before.collapsed, 0);
  const Report r = optimize(mesh, Options{});
  const QualityStats after = quality_stats(mesh);
  EXPECT_FALSE(r.kept_input) << r.message;
  EXPECT_EQ(after.inverted, 0) << r.message;
  EXPECT_EQ(after.collapsed, 0) << r.message;
  EXPECT_GE(after.min_edge_ratio, ratio_bound(before)) << r.message;
  EXPECT_GT(after.min_sj, before.min_sj) << r.message;
  EXPECT_EQ(r.output.min_edge_ratio, after.min_edge_ratio);
}

}  // namespace
}  // namespace hexframe::test
