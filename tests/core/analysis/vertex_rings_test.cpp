// vertex_rings: the region around one hex of a grid is a cube of vertices
// that grows by one layer each ring, clipped by the grid.
#include "hexframe/analysis/vertex_rings.h"

#include <gtest/gtest.h>

#include <algorithm>

#include "support/mesh_builders.h"

namespace hexframe {
namespace {

int count(const std::vector<std::uint8_t>& marked) {
  return static_cast<int>(std::count(marked.begin(), marked.end(), 1));
}

TEST(VertexRings, GrowsALayerOfHexesPerRing) {
  const HexMesh mesh = test::make_grid(7, 7, 7);
  const HexTopology topo = build_topology(mesh);
  const int centre = 3 + 7 * (3 + 7 * 3);
  EXPECT_EQ(count(vertex_rings(mesh, topo, {centre}, 0)), 8);
  EXPECT_EQ(count(vertex_rings(mesh, topo, {centre}, 1)), 4 * 4 * 4);
  EXPECT_EQ(count(vertex_rings(mesh, topo, {centre}, 2)), 6 * 6 * 6);
  EXPECT_EQ(count(vertex_rings(mesh, topo, {centre}, 3)), 8 * 8 * 8);  // the whole grid
  EXPECT_EQ(count(vertex_rings(mesh, topo, {centre}, 9)), 8 * 8 * 8);
}

TEST(VertexRings, MarksExactlyTheVerticesWithinReach) {
  const HexMesh mesh = test::make_grid(6, 5, 4);
  const HexTopology topo = build_topology(mesh);
  const std::vector<int> seeds = {0, 0, 17, 119};
  const auto marked = vertex_rings(mesh, topo, seeds, 1);
  // Brute force: a vertex of a hex that shares a vertex with a seed hex.
  std::vector<std::uint8_t> seed_vert(mesh.nverts(), 0), expected(mesh.nverts(), 0);
  for (int h : seeds)
    for (int v : mesh.hexes[h]) seed_vert[v] = 1;
  for (int h = 0; h < mesh.nhexes(); ++h) {
    const bool touches = std::any_of(mesh.hexes[h].begin(), mesh.hexes[h].end(),
                                     [&](int v) { return seed_vert[v] != 0; });
    if (touches)
      for (int v : mesh.hexes[h]) expected[v] = 1;
  }
  EXPECT_EQ(marked, expected);
  EXPECT_EQ(count(vertex_rings(mesh, topo, {}, 3)), 0);
}

}  // namespace
}  // namespace hexframe
