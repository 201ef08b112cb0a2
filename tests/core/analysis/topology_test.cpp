// build_topology and mesh_edges on grids, and refusal of a non-manifold face.
#include "hexframe/analysis/topology.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <set>

#include "hexframe/mesh/numbering.h"
#include "hexframe/util/error.h"
#include "support/mesh_builders.h"

namespace hexframe {
namespace {

TEST(BuildTopology, CountsFacesOfA3x3x3Grid) {
  const HexMesh m = test::make_grid(3, 3, 3);
  const HexTopology t = build_topology(m);
  ASSERT_EQ(t.hex_neighbor.size(), 27u);
  EXPECT_EQ(t.nboundary(), 54);  // 6 sides x 9 quads
  int interior_slots = 0, boundary_slots = 0;
  for (int h = 0; h < 27; ++h)
    for (int lf = 0; lf < 6; ++lf) {
      if (t.hex_neighbor[h][lf] >= 0) {
        ++interior_slots;
        EXPECT_EQ(t.hex_boundary[h][lf], -1);
      } else {
        ++boundary_slots;
        ASSERT_GE(t.hex_boundary[h][lf], 0);
        EXPECT_EQ(t.boundary[t.hex_boundary[h][lf]].hex, h);
        EXPECT_EQ(t.boundary[t.hex_boundary[h][lf]].lf, lf);
      }
    }
  EXPECT_EQ(interior_slots / 2, 54);  // each interior face seen from both hexes
  EXPECT_EQ(boundary_slots, 54);
}

TEST(BuildTopology, NeighboursAreSymmetricAcrossOppositeLocalFaces) {
  const HexMesh m = test::make_grid(3, 3, 3);
  const HexTopology t = build_topology(m);
  for (int h = 0; h < 27; ++h)
    for (int lf = 0; lf < 6; ++lf) {
      const int n = t.hex_neighbor[h][lf];
      if (n < 0) continue;
      // In a grid, the face lf of h is the face lf^1 (the opposite end of the
      // same frame direction) of its neighbour.
      EXPECT_EQ(t.hex_neighbor[n][lf ^ 1], h) << "hex " << h << " lf " << lf;
      std::set<int> a, b;
      for (int i = 0; i < 4; ++i) {
        a.insert(m.hexes[h][kHexFaces[lf][i]]);
        b.insert(m.hexes[n][kHexFaces[lf ^ 1][i]]);
      }
      EXPECT_EQ(a, b);
    }
  // The center hex (1,1,1) has six neighbours, a corner hex three.
  int center = 0, corner = 0;
  for (int lf = 0; lf < 6; ++lf) {
    center += t.hex_neighbor[13][lf] >= 0;
    corner += t.hex_neighbor[0][lf] >= 0;
  }
  EXPECT_EQ(center, 6);
  EXPECT_EQ(corner, 3);
}

TEST(BuildTopology, BoundaryQuadsPointOutward) {
  const HexMesh m = test::make_grid(3, 3, 3);
  const HexTopology t = build_topology(m);
  const Eigen::Vector3d mid(1.5, 1.5, 1.5);
  for (const BoundaryQuad& q : t.boundary) {
    const auto& p = m.points;
    const Eigen::Vector3d n =
        (p[q.verts[2]] - p[q.verts[0]]).cross(p[q.verts[3]] - p[q.verts[1]]);
    const Eigen::Vector3d c = (p[q.verts[0]] + p[q.verts[1]] + p[q.verts[2]] + p[q.verts[3]]) / 4;
    EXPECT_GT(n.dot(c - mid), 0);
    for (int v : q.verts) EXPECT_TRUE(t.vert_is_boundary[v]);
  }
}

TEST(BuildTopology, VertexIncidenceAndBoundaryFlags) {
  const HexMesh m = test::make_grid(3, 3, 3);
  const HexTopology t = build_topology(m);
  auto id = [](int i, int j, int k) { return i + 4 * (j + 4 * k); };
  ASSERT_EQ(t.vert_hex_start.size(), 65u);
  EXPECT_EQ(t.vert_nhexes(id(0, 0, 0)), 1);
  EXPECT_EQ(t.vert_nhexes(id(1, 0, 0)), 2);
  EXPECT_EQ(t.vert_nhexes(id(1, 1, 0)), 4);
  EXPECT_EQ(t.vert_nhexes(id(1, 1, 1)), 8);
  EXPECT_FALSE(t.vert_is_boundary[id(1, 1, 1)]);
  EXPECT_TRUE(t.vert_is_boundary[id(1, 1, 0)]);
  int nboundary_verts = 0;
  for (auto b : t.vert_is_boundary) nboundary_verts += b;
  EXPECT_EQ(nboundary_verts, 64 - 8);
  for (int v = 0; v < 64; ++v)
    for (int i = t.vert_hex_start[v]; i < t.vert_hex_start[v + 1]; ++i) {
      const auto& hex = m.hexes[t.vert_hexes[i]];
      EXPECT_NE(std::find(hex.begin(), hex.end(), v), hex.end());
      if (i > t.vert_hex_start[v]) {
        EXPECT_LT(t.vert_hexes[i - 1], t.vert_hexes[i]);
      }
    }
}

TEST(BuildTopology, VertexHexCornerNamesTheLocalCornerOfEachIncidence) {
  // A grid with its vertices renumbered (reversed) and each hex's corners
  // rotated about its z axis (still a valid hex), so local corners are not
  // in vertex order.
  HexMesh m = test::make_grid(3, 2, 2);
  const int nv = m.nverts();
  for (auto& hex : m.hexes) {
    const std::array<int, 8> r = {hex[1], hex[2], hex[3], hex[0], hex[5], hex[6], hex[7], hex[4]};
    for (int lv = 0; lv < 8; ++lv) hex[lv] = nv - 1 - r[lv];
  }
  const HexTopology t = build_topology(m);
  ASSERT_EQ(t.vert_hex_corner.size(), t.vert_hexes.size());
  ASSERT_EQ(static_cast<int>(t.vert_hexes.size()), 8 * m.nhexes());
  std::set<std::pair<int, int>> seen;
  for (int v = 0; v < nv; ++v)
    for (int i = t.vert_hex_start[v]; i < t.vert_hex_start[v + 1]; ++i) {
      const int h = t.vert_hexes[i], lv = t.vert_hex_corner[i];
      ASSERT_LT(lv, 8);
      EXPECT_EQ(m.hexes[h][lv], v);
      EXPECT_TRUE(seen.insert({h, lv}).second) << "hex " << h << " corner " << lv << " twice";
    }
  EXPECT_EQ(static_cast<int>(seen.size()), 8 * m.nhexes());
}

TEST(MeshEdges, CountsEdgesOfA3x3x3Grid) {
  const auto edges = mesh_edges(test::make_grid(3, 3, 3));
  EXPECT_EQ(edges.size(), 3u * 4 * 4 * 3);  // 48 lines of 3 edges per direction
  for (size_t i = 0; i < edges.size(); ++i) {
    EXPECT_LT(edges[i][0], edges[i][1]);
    if (i > 0) {
      EXPECT_LT(edges[i - 1], edges[i]);
    }
  }
}

TEST(BuildTopology, RefusesAFaceSharedByThreeHexes) {
  // Two stacked cubes, and a third hex glued onto the face between them.
  HexMesh m = test::make_grid(1, 1, 2);
  const int base = m.nverts();
  for (int i = 0; i < 4; ++i) m.points.push_back(m.points[4 + i] + Eigen::Vector3d(3, 0, 0));
  // Its z- face (local 0 3 2 1) is the shared face 4 5 6 7 of the grid.
  m.hexes.push_back({4, 5, 6, 7, base, base + 1, base + 2, base + 3});
  m.hex_tags.push_back(0);
  try {
    build_topology(m, "three.mesh");
    FAIL() << "no error";
  } catch (const Error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("three.mesh"), std::string::npos) << what;
    EXPECT_NE(what.find("non-manifold"), std::string::npos) << what;
    EXPECT_NE(what.find("3 hexes"), std::string::npos) << what;
  }
}

TEST(BuildTopology, SingleHexHasSixBoundaryQuads) {
  const HexTopology t = build_topology(test::make_hex(test::unit_cube()));
  EXPECT_EQ(t.nboundary(), 6);
  for (int lf = 0; lf < 6; ++lf) EXPECT_EQ(t.hex_neighbor[0][lf], -1);
}

}  // namespace
}  // namespace hexframe
