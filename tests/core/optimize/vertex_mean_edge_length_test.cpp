// vertex_mean_edge_length: the mean of each vertex's distinct hex edges, the
// same bits as a pass over mesh_edges, for any pool size.
#include <gtest/gtest.h>

#include "hexframe/analysis/topology.h"
#include "hexframe/api.h"
#include "hexframe/optimize/hex_jacobian.h"
#include "support/mesh_builders.h"

namespace hexframe {
namespace {

// The definition, edge by edge: every edge once, each end summed in the
// order of mesh_edges (by the smaller vertex, then the larger).
std::vector<double> by_edge_list(const HexMesh& mesh) {
  std::vector<double> sum(mesh.nverts(), 0.0);
  std::vector<int> count(mesh.nverts(), 0);
  for (const auto& e : mesh_edges(mesh)) {
    const double len = (mesh.points[e[0]] - mesh.points[e[1]]).norm();
    for (int v : e) {
      sum[v] += len;
      ++count[v];
    }
  }
  for (int v = 0; v < mesh.nverts(); ++v) sum[v] = count[v] ? sum[v] / count[v] : 0.0;
  return sum;
}

TEST(VertexMeanEdgeLength, SameBitsAsTheEdgeListForAnyPool) {
  HexMesh mesh = test::make_grid(7, 5, 4, 0.3);
  perturb(mesh, 0.4, 11);  // irregular lengths, so the summation order shows
  mesh.points.emplace_back(9, 9, 9);  // a vertex of no hex
  const HexTopology topo = build_topology(mesh);
  const std::vector<double> expected = by_edge_list(mesh);
  ASSERT_EQ(expected.back(), 0.0);
  for (int threads : {1, 2, 3}) {
    WorkerPool pool(threads);
    const std::vector<double> got = vertex_mean_edge_length(mesh, topo, mesh.points, pool);
    ASSERT_EQ(got.size(), expected.size());
    for (int v = 0; v < mesh.nverts(); ++v) EXPECT_EQ(got[v], expected[v]) << "vertex " << v << ", " << threads << " threads";
  }
}

TEST(VertexMeanEdgeLength, CornerOfAUnitCube) {
  const HexMesh cube = test::make_grid(1, 1, 1, 2.0);
  const HexTopology topo = build_topology(cube);
  WorkerPool pool(2);
  for (double len : vertex_mean_edge_length(cube, topo, cube.points, pool)) EXPECT_DOUBLE_EQ(len, 2.0);
}

}  // namespace
}  // namespace hexframe
