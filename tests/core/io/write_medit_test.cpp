// write_medit: lossless output over a MEDIT source, clean output otherwise.
#include "hexframe/io/write_medit.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <random>
#include <string>

#include "hexframe/io/file_io.h"
#include "hexframe/io/patch_coordinates.h"
#include "hexframe/io/read_medit.h"
#include "hexframe/io/read_vtk.h"
#include "support/mesh_builders.h"

namespace hexframe {
namespace {

// A 2x1x1 grid in the layout of the Medial-HexMeshing files (CRLF,
// "Dimension" then "3", E-notation) with extra sections and no End.
const std::string kSource =
    "MeshVersionFormatted 1\r\nDimension\r\n3\r\nVertices\r\n12\r\n"
    "0.0000000000000000E+00 0.0000000000000000E+00 0.0000000000000000E+00 0\r\n"
    "1.0000000000000000E+00 0.0000000000000000E+00 0.0000000000000000E+00 0\r\n"
    "2.0000000000000000E+00 0.0000000000000000E+00 0.0000000000000000E+00 0\r\n"
    "0.0000000000000000E+00 1.0000000000000000E+00 0.0000000000000000E+00 0\r\n"
    "1.0000000000000000E+00 1.0000000000000000E+00 0.0000000000000000E+00 0\r\n"
    "2.0000000000000000E+00 1.0000000000000000E+00 0.0000000000000000E+00 0\r\n"
    "0.0000000000000000E+00 0.0000000000000000E+00 1.0000000000000000E+00 0\r\n"
    "1.0000000000000000E+00 0.0000000000000000E+00 1.0000000000000000E+00 0\r\n"
    "2.0000000000000000E+00 0.0000000000000000E+00 1.0000000000000000E+00 0\r\n"
    "0.0000000000000000E+00 1.0000000000000000E+00 1.0000000000000000E+00 0\r\n"
    "1.0000000000000000E+00 1.0000000000000000E+00 1.0000000000000000E+00 0\r\n"
    "2.0000000000000000E+00 1.0000000000000000E+00 1.0000000000000000E+00 0\r\n"
    "Quadrilaterals\r\n1\r\n1 4 5 2 3\r\n"
    "Edges\r\n1\r\n1 2 5\r\n"
    "Hexahedra\r\n2\r\n1 2 5 4 7 8 11 10 1\r\n2 3 6 5 8 9 12 11 2\r\n"
    "Corners\r\n1\r\n1\r\n";

TEST(WriteMedit, UnchangedRoundTripIsByteIdentical) {
  const HexMesh m = read_medit(kSource, "grid.mesh");
  EXPECT_EQ(write_medit(m), kSource);
}

TEST(WriteMedit, MovedVertexChangesOnlyItsCoordinates) {
  HexMesh m = read_medit(kSource, "grid.mesh");
  const Eigen::Vector3d moved(1.0 / 3.0, 0.1 + 0.2, -2.5e-7);
  m.points[4] = moved;
  const std::string out = write_medit(m);
  const CoordSpan s = m.source->coord_spans[4];
  const std::string expected =
      kSource.substr(0, s.offset) + format_point(moved) + kSource.substr(s.offset + s.length);
  EXPECT_EQ(out, expected);
  // The reference of that vertex line and its CRLF stay.
  const std::size_t line_start = out.rfind('\n', s.offset) + 1;
  const std::size_t line_end = out.find('\n', s.offset);
  EXPECT_EQ(out.substr(line_start, line_end + 1 - line_start), format_point(moved) + " 0\r\n");
  // Read back, the moved vertex is exact and nothing else changed.
  const HexMesh back = read_medit(out, "out.mesh");
  EXPECT_EQ(back.points[4], moved);
  for (int v = 0; v < m.nverts(); ++v) {
    if (v == 4) continue;
    EXPECT_EQ(back.points[v], m.points[v]);
  }
  EXPECT_EQ(back.hexes, m.hexes);
  EXPECT_EQ(back.hex_tags, m.hex_tags);
  EXPECT_EQ(back.quads, m.quads);
}

void expect_same_mesh(const HexMesh& a, const HexMesh& b) {
  EXPECT_EQ(a.points, b.points);
  EXPECT_EQ(a.hexes, b.hexes);
  EXPECT_EQ(a.hex_tags, b.hex_tags);
  EXPECT_EQ(a.quads, b.quads);
  EXPECT_EQ(a.quad_tags, b.quad_tags);
}

TEST(WriteMedit, CleanWriteThenReadGivesTheSameMesh) {
  HexMesh g = test::make_grid(3, 2, 2, 0.7);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> d(-0.1, 0.1);
  for (auto& p : g.points) p += Eigen::Vector3d(d(rng), d(rng), d(rng));  // non-round doubles
  for (int h = 0; h < g.nhexes(); ++h) g.hex_tags[h] = h % 3 - 1;
  g.quads = {{0, 4, 5, 1}, {1, 5, 6, 2}};
  g.quad_tags = {7, 8};
  const std::string out = write_medit(g);
  EXPECT_EQ(out.rfind("MeshVersionFormatted 2\nDimension 3\n", 0), 0u);
  EXPECT_NE(out.find("\nEnd\n"), std::string::npos);
  const HexMesh back = read_medit(out, "clean.mesh");
  expect_same_mesh(back, g);
  // And that file round-trips byte for byte.
  EXPECT_EQ(write_medit(back), out);
}

TEST(WriteMedit, CleanWriteWithoutQuadsOrTags) {
  HexMesh g = test::make_grid(1, 1, 1);
  g.hex_tags.clear();
  const HexMesh back = read_medit(write_medit(g), "clean.mesh");
  EXPECT_EQ(back.points, g.points);
  EXPECT_EQ(back.hexes, g.hexes);
  EXPECT_EQ(back.hex_tags, std::vector<int>{0});
  EXPECT_TRUE(back.quads.empty());
}

TEST(WriteMedit, ConvertsFromAnotherFormatsSource) {
  const std::string vtk =
      "# vtk DataFile Version 3.0\nt\nASCII\nDATASET UNSTRUCTURED_GRID\nPOINTS 8 double\n"
      "0 0 0 1 0 0 1 1 0 0 1 0 0 0 1 1 0 1 1 1 1 0 1 1\nCELLS 1 9\n8 0 1 2 3 4 5 6 7\n"
      "CELL_TYPES 1\n12\n";
  HexMesh m = read_vtk(vtk, "a.vtk");
  m.points[6] = Eigen::Vector3d(1.25, 1, 1);
  const std::string out = write_medit(m);
  EXPECT_EQ(out.rfind("MeshVersionFormatted 2", 0), 0u);
  const HexMesh back = read_medit(out, "b.mesh");
  EXPECT_EQ(back.points, m.points);
  EXPECT_EQ(back.hexes, m.hexes);
}

TEST(WriteMedit, SharedDataMovedVertexChangesOnlyItsSpan) {
  const std::filesystem::path path = std::filesystem::path(HEXFRAME_SHARED_DATA) / "hand1.mesh";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "no shared data at " << path;
  const std::string bytes = read_file(path.string());
  HexMesh m = read_medit(bytes, path.string());
  const int v = m.nverts() / 2;
  m.points[v] += Eigen::Vector3d(1e-3, -2e-3, 3e-3);
  const std::string out = write_medit(m);
  const CoordSpan s = m.source->coord_spans[v];
  EXPECT_TRUE(out == bytes.substr(0, s.offset) + format_point(m.points[v]) +
                         bytes.substr(s.offset + s.length));
  EXPECT_EQ(read_medit(out, "out.mesh").points, m.points);
}

}  // namespace
}  // namespace hexframe
