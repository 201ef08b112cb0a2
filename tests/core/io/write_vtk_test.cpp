// write_vtk: lossless output over a VTK source, clean legacy output otherwise.
#include "hexframe/io/write_vtk.h"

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

// The 2x1x1 grid in HexDom's layout: CRLF, trailing space after the
// version, FLOAT, tab separators, plus point and cell data.
const std::string kSource =
    "# vtk DataFile Version 3.1 \r\nfor LSEConsole\r\nASCII\r\nDATASET UNSTRUCTURED_GRID\r\n"
    "POINTS 12 FLOAT\r\n"
    "0\t0\t0\r\n1\t0\t0\r\n2\t0\t0\r\n0\t1\t0\r\n1\t1\t0\r\n2\t1\t0\r\n"
    "0\t0\t1\r\n1\t0\t1\r\n2\t0\t1\r\n0\t1\t1\r\n1\t1\t1\r\n2\t1\t1\r\n"
    "CELLS 2 18\r\n8 0 1 4 3 6 7 10 9 \r\n8 1 2 5 4 7 8 11 10 \r\n"
    "CELL_TYPES 2\r\n12\r\n12\r\n"
    "POINT_DATA 12\r\nSCALARS fixed int 1\r\nLOOKUP_TABLE default\r\n"
    "1\r\n0\r\n0\r\n0\r\n0\r\n0\r\n0\r\n0\r\n0\r\n0\r\n0\r\n1\r\n"
    "CELL_DATA 2\r\nSCALARS GLOBAL_ID int 1\r\nLOOKUP_TABLE default\r\n1\r\n2\r\n";

TEST(WriteVtk, UnchangedRoundTripIsByteIdentical) {
  EXPECT_EQ(write_vtk(read_vtk(kSource, "grid.vtk")), kSource);
}

TEST(WriteVtk, MovedPointChangesOnlyItsCoordinates) {
  HexMesh m = read_vtk(kSource, "grid.vtk");
  const Eigen::Vector3d moved(1.1, 0.9 + 1e-12, 0.0625);
  m.points[4] = moved;
  const std::string out = write_vtk(m);
  const CoordSpan s = m.source->coord_spans[4];
  EXPECT_EQ(kSource.substr(s.offset, s.length), "1\t1\t0");
  EXPECT_EQ(out, kSource.substr(0, s.offset) + format_point(moved) + kSource.substr(s.offset + s.length));
  const HexMesh back = read_vtk(out, "out.vtk");
  EXPECT_EQ(back.points[4], moved);
  EXPECT_EQ(back.hexes, m.hexes);
  EXPECT_EQ(back.locked, m.locked);
}

TEST(WriteVtk, MovedPointSplitAcrossLinesIsWrittenOnOneLine) {
  // Four numbers per line: point 1 is "1\n0 0". Its span includes the line
  // break, so a moved point 1 is written as "x y z" on one line (the only
  // layout change, and only for moved points). Unmoved split points stay.
  const std::string text =
      "# vtk DataFile Version 2.0\nsplit\nASCII\nDATASET UNSTRUCTURED_GRID\nPOINTS 8 double\n"
      "0 0 0 1\n0 0 1 1\n0 0 1 0\n0 0 1 1\n0 1 1 1\n1 0 1 1\nCELLS 1 9\n8 0 1 2 3 4 5 6 7\n"
      "CELL_TYPES 1\n12\n";
  HexMesh m = read_vtk(text, "split.vtk");
  EXPECT_EQ(m.points, test::make_hex(test::unit_cube()).points);
  EXPECT_EQ(write_vtk(m), text);
  m.points[1] = Eigen::Vector3d(1.5, 0, 0);
  const std::string out = write_vtk(m);
  EXPECT_NE(out.find("0 0 0 1.5 0 0 1 1\n0 0 1 0\n"), std::string::npos) << out;
  const HexMesh back = read_vtk(out, "out.vtk");
  EXPECT_EQ(back.points, m.points);
  EXPECT_EQ(back.hexes, m.hexes);
}

TEST(WriteVtk, CleanWriteThenReadGivesTheSameMesh) {
  HexMesh g = test::make_grid(3, 2, 2, 0.3);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> d(-0.05, 0.05);
  for (auto& p : g.points) p += Eigen::Vector3d(d(rng), d(rng), d(rng));
  g.locked.assign(g.points.size(), 0);
  g.locked[0] = g.locked[5] = 1;
  const std::string out = write_vtk(g);
  EXPECT_EQ(out.rfind("# vtk DataFile Version 3.0\n", 0), 0u);
  EXPECT_NE(out.find("POINTS 36 double\n"), std::string::npos);
  EXPECT_NE(out.find("CELL_TYPES 12\n"), std::string::npos);
  const HexMesh back = read_vtk(out, "clean.vtk");
  EXPECT_EQ(back.points, g.points);
  EXPECT_EQ(back.hexes, g.hexes);
  EXPECT_EQ(back.locked, g.locked);
  EXPECT_EQ(write_vtk(back), out);
}

TEST(WriteVtk, CleanWriteWithoutLockedPointsHasNoPointData) {
  const HexMesh g = test::make_grid(1, 1, 2);
  const std::string out = write_vtk(g);
  EXPECT_EQ(out.find("POINT_DATA"), std::string::npos);
  const HexMesh back = read_vtk(out, "clean.vtk");
  EXPECT_EQ(back.points, g.points);
  EXPECT_EQ(back.hexes, g.hexes);
  EXPECT_TRUE(back.locked.empty());
}

TEST(WriteVtk, ConvertsFromAMeditSource) {
  const std::string medit =
      "MeshVersionFormatted 1\nDimension 3\nVertices\n8\n0 0 0 0\n1 0 0 0\n1 1 0 0\n0 1 0 0\n"
      "0 0 1 0\n1 0 1 0\n1 1 1 0\n0 1 1 0\nHexahedra\n1\n1 2 3 4 5 6 7 8 3\nEnd\n";
  HexMesh m = read_medit(medit, "a.mesh");
  m.points[7].z() = 1.125;
  const HexMesh back = read_vtk(write_vtk(m), "b.vtk");
  EXPECT_EQ(back.points, m.points);
  EXPECT_EQ(back.hexes, m.hexes);
}

TEST(WriteVtk, SharedDataMovedPointChangesOnlyItsSpan) {
  for (const char* file : {"mount_1_hex.vtk", "pave3.e.vtk"}) {
    const std::filesystem::path path = std::filesystem::path(HEXFRAME_SHARED_DATA) / file;
    if (!std::filesystem::exists(path)) GTEST_SKIP() << "no shared data at " << path;
    SCOPED_TRACE(file);
    const std::string bytes = read_file(path.string());
    HexMesh m = read_vtk(bytes, path.string());
    const int v = m.nverts() / 3;
    m.points[v] += Eigen::Vector3d(1e-3, 2e-3, -1e-3);
    const std::string out = write_vtk(m);
    const CoordSpan s = m.source->coord_spans[v];
    EXPECT_TRUE(out == bytes.substr(0, s.offset) + format_point(m.points[v]) +
                           bytes.substr(s.offset + s.length));
    const HexMesh back = read_vtk(out, "out.vtk");
    EXPECT_EQ(back.points, m.points);
    EXPECT_EQ(back.locked, m.locked);
  }
}

}  // namespace
}  // namespace hexframe
