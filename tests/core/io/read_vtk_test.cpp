// read_vtk on legacy VTK snippets (a 2x1x1 grid in the layouts real files
// use), other cell types, data sections, malformed inputs, and every .vtk of
// the shared data set.
#include "hexframe/io/read_vtk.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <map>
#include <string>

#include "hexframe/io/file_io.h"
#include "hexframe/io/write_vtk.h"
#include "hexframe/util/error.h"
#include "support/bad_input.h"
#include "support/damaged_text.h"
#include "support/mesh_builders.h"

namespace hexframe {
namespace {

// The grid of test::make_grid(2, 1, 1), 9 numbers (3 points) per line as
// VTK writes them, with Mesquite's "fixed" flag and a CELL_DATA block.
const std::string kGrid = R"(# vtk DataFile Version 3.0
grid 2x1x1
ASCII
DATASET UNSTRUCTURED_GRID
POINTS 12 double
0 0 0 1 0 0 2 0 0
0 1 0 1 1 0 2 1 0
0 0 1 1 0 1 2 0 1
0 1 1 1 1 1 2 1 1
CELLS 2 18
8 0 1 4 3 6 7 10 9
8 1 2 5 4 7 8 11 10
CELL_TYPES 2
12
12
POINT_DATA 12
SCALARS fixed int 1
LOOKUP_TABLE default
1 0 0 0 0 0 0 0 0 0 0 1
CELL_DATA 2
SCALARS GLOBAL_ID int 1
LOOKUP_TABLE default
1
2
)";

using test::replace_all;

std::string error_of(const std::string& text, const std::string& name = "bad.vtk") {
  return test::error_message([&] { read_vtk(text, name); });
}

void expect_grid_geometry(const HexMesh& m) {
  const HexMesh g = test::make_grid(2, 1, 1);
  ASSERT_EQ(m.nverts(), 12);
  EXPECT_EQ(m.points, g.points);
  EXPECT_EQ(m.hexes, g.hexes);
  EXPECT_EQ(m.hex_tags, (std::vector<int>{0, 0}));
}

const std::vector<std::uint8_t> kFixed = {1, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 1};

TEST(ReadVtk, ReadsGridWithNinePerLinePointsAndPointData) {
  const HexMesh m = read_vtk(kGrid, "grid.vtk");
  expect_grid_geometry(m);
  EXPECT_EQ(m.locked, kFixed);
  ASSERT_NE(m.source, nullptr);
  EXPECT_EQ(m.source->format, Format::Vtk);
  EXPECT_EQ(m.source->bytes, kGrid);
  // Each span is exactly that point's "x y z" inside its line.
  for (int v = 0; v < 12; ++v) {
    const CoordSpan s = m.source->coord_spans[v];
    const std::string text = kGrid.substr(s.offset, s.length);
    EXPECT_EQ(text.size(), 5u) << v;
    EXPECT_EQ(text.find('\n'), std::string::npos) << v;
  }
  const CoordSpan s4 = m.source->coord_spans[4];
  EXPECT_EQ(kGrid.substr(s4.offset, s4.length), "1 1 0");
}

TEST(ReadVtk, ReadsUpperCaseFloatCrlfAndTrailingSpaceInHeader) {
  std::string text = replace_all(kGrid, "POINTS 12 double", "POINTS 12 FLOAT");
  text = replace_all(text, "Version 3.0", "Version 3.1 ");
  text = replace_all(text, "\n", "\r\n");
  const HexMesh m = read_vtk(text, "grid.vtk");
  expect_grid_geometry(m);
  EXPECT_EQ(m.locked, kFixed);
  const CoordSpan s = m.source->coord_spans[5];
  EXPECT_EQ(text.substr(s.offset, s.length), "2 1 0");
}

TEST(ReadVtk, ReadsOnePointPerLineWithTabs) {
  std::string text = kGrid;
  const std::size_t a = text.find("0 0 0 1 0 0");
  const std::size_t b = text.find("CELLS");
  std::string pts;
  const HexMesh g = test::make_grid(2, 1, 1);
  for (const auto& p : g.points)
    pts += std::to_string(int(p.x())) + "\t" + std::to_string(int(p.y())) + "\t" +
           std::to_string(int(p.z())) + "\n";
  text = text.substr(0, a) + pts + text.substr(b);
  expect_grid_geometry(read_vtk(text, "grid.vtk"));
}

TEST(ReadVtk, PointsSplitAcrossLinesGetASpanOverTheLineBreak) {
  // Four numbers per line: point 1 is "1" on one line and "0 0" on the next.
  std::string text = replace_all(kGrid,
                                 "0 0 0 1 0 0 2 0 0\n0 1 0 1 1 0 2 1 0\n0 0 1 1 0 1 2 0 1\n"
                                 "0 1 1 1 1 1 2 1 1\n",
                                 "0 0 0 1\n0 0 2 0\n0 0 1 0\n1 1 0 2\n1 0 0 0\n1 1 0 1\n"
                                 "2 0 1 0\n1 1 1 1\n1 2 1 1\n");
  const HexMesh m = read_vtk(text, "grid.vtk");
  expect_grid_geometry(m);
  const CoordSpan s = m.source->coord_spans[1];
  EXPECT_EQ(text.substr(s.offset, s.length), "1\n0 0");
}

TEST(ReadVtk, MesquiteFixedWithoutComponentCountAndFloatFlags) {
  std::string text = replace_all(kGrid, "SCALARS fixed int 1", "SCALARS fixed float");
  text = replace_all(text, "1 0 0 0 0 0 0 0 0 0 0 1", "1.0 0 0 0 0 0 0 0 0 0 0.0 1");
  EXPECT_EQ(read_vtk(text, "grid.vtk").locked, kFixed);
}

TEST(ReadVtk, NoFixedArrayMeansNothingLocked) {
  const std::string text = replace_all(kGrid, "SCALARS fixed int 1", "SCALARS other int 1");
  EXPECT_TRUE(read_vtk(text, "grid.vtk").locked.empty());
  const std::string zeros = replace_all(kGrid, "1 0 0 0 0 0 0 0 0 0 0 1", "0 0 0 0 0 0 0 0 0 0 0 0");
  EXPECT_TRUE(read_vtk(zeros, "grid.vtk").locked.empty());
}

TEST(ReadVtk, WalksOtherDataBlocksToFindFixed) {
  const std::string text = replace_all(
      kGrid, "POINT_DATA 12\n",
      "POINT_DATA 12\nVECTORS disp float\n"
          "0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0\n"
          "METADATA\nINFORMATION 1\nNAME L2_NORM_RANGE LOCATION vtkDataArray\nDATA 2 0 0\n\n"
          "FIELD FieldData 2\nmass 1 12 double\n1 1 1 1 1 1 1 1 1 1 1 1\nNULL_ARRAY\n"
          "SCALARS pair float 2\n1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24\n");
  EXPECT_EQ(read_vtk(text, "grid.vtk").locked, kFixed);
}

TEST(ReadVtk, DatasetLevelFieldBeforePoints) {
  const std::string text = replace_all(kGrid, "POINTS 12 double",
                                       "FIELD FieldData 1\nTIME 1 1 double\n0.5\nPOINTS 12 double");
  expect_grid_geometry(read_vtk(text, "grid.vtk"));
}

TEST(ReadVtk, QuadCellsBecomeQuadsAndOther3dCellsLockTheirPoints) {
  std::string text = replace_all(kGrid, "CELLS 2 18\n", "CELLS 6 33\n");
  text = replace_all(text, "8 1 2 5 4 7 8 11 10\n",
                     "8 1 2 5 4 7 8 11 10\n4 0 3 4 1\n4 0 1 3 6\n2 9 10\n1 11\n");
  text = replace_all(text, "CELL_TYPES 2\n12\n12\n", "CELL_TYPES 6\n12\n12\n9\n10\n3\n1\n");
  text = replace_all(text, "CELL_DATA 2", "CELL_DATA 6");
  text = replace_all(text, "1\n2\n", "1\n2\n3\n4\n5\n6\n");
  const HexMesh m = read_vtk(text, "grid.vtk");
  expect_grid_geometry(m);
  ASSERT_EQ(m.quads.size(), 1u);
  EXPECT_EQ(m.quads[0], (std::array<int, 4>{0, 3, 4, 1}));
  EXPECT_EQ(m.quad_tags, std::vector<int>{0});
  // Tet 0 1 3 6 locked on top of fixed 0 and 11; the line and vertex cells lock nothing.
  const std::vector<std::uint8_t> expected = {1, 1, 0, 1, 0, 0, 1, 0, 0, 0, 0, 1};
  EXPECT_EQ(m.locked, expected);
}

TEST(ReadVtk, WedgesPyramidsAndQuadraticHexesLock) {
  const std::string text =
      "# vtk DataFile Version 2.0\nmixed\nASCII\nDATASET UNSTRUCTURED_GRID\nPOINTS 40 float\n" +
      [] {
        std::string s;
        for (int i = 0; i < 40; ++i) s += std::to_string(i) + " " + std::to_string(i * i) + " 1\n";
        return s;
      }() +
      "CELLS 3 34\n6 0 1 2 3 4 5\n5 6 7 8 9 10\n20 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 "
      "27 28 29 30\nCELL_TYPES 3\n13\n14\n25\n";
  const HexMesh m = read_vtk(text, "mixed.vtk");
  EXPECT_EQ(m.nhexes(), 0);
  ASSERT_EQ(m.locked.size(), 40u);
  for (int v = 0; v < 40; ++v) EXPECT_EQ(m.locked[v], v <= 30 ? 1 : 0) << v;
}

TEST(ReadVtk, ReadsVtk51OffsetsAndConnectivity) {
  std::string text = replace_all(kGrid, "Version 3.0", "Version 5.1");
  text = replace_all(text, "CELLS 2 18\n8 0 1 4 3 6 7 10 9\n8 1 2 5 4 7 8 11 10\n",
                     "CELLS 3 16\nOFFSETS vtktypeint64\n0 8 16\nCONNECTIVITY vtktypeint64\n"
                     "0 1 4 3 6 7 10 9\n1 2 5 4 7 8 11 10\n");
  const HexMesh m = read_vtk(text, "grid.vtk");
  expect_grid_geometry(m);
  EXPECT_EQ(m.locked, kFixed);
}

TEST(ReadVtk, LowerCaseKeywords) {
  std::string text = replace_all(kGrid, "POINTS", "points");
  text = replace_all(text, "CELL_TYPES", "cell_types");
  text = replace_all(text, "POINT_DATA", "point_data");
  expect_grid_geometry(read_vtk(text, "grid.vtk"));
}

// --- malformed input: each error names the file and the line ---------------

void expect_error(const std::string& text, const std::string& place, const std::string& cause,
                  const std::string& or_cause = "") {
  const std::string e = error_of(text);
  EXPECT_NE(e.find(place), std::string::npos) << "wanted " << place << ", got: " << e;
  const bool found = e.find(cause) != std::string::npos ||
                     (!or_cause.empty() && e.find(or_cause) != std::string::npos);
  EXPECT_TRUE(found) << "wanted " << cause << ", got: " << e;
}

// A truncated block is refused either by the count check (the rest of the
// file cannot hold the declared values) or when the values run out.
const std::string kTooBig = "more than the rest of the file";

TEST(ReadVtk, AsciiDataUnderABinaryHeaderIsRefused) {
  EXPECT_NE(error_of(replace_all(kGrid, "ASCII", "BINARY")), "");
}

TEST(ReadVtk, RejectsAFileCutInsideAKeyword) {
  // Cut in "POINT_DATA": the "fixed" flags after it must not be silently lost.
  const std::string cut = kGrid.substr(0, kGrid.find("POINT_DATA") + 8);
  expect_error(cut, "bad.vtk:line 16:", "\"POINT_DA\", which is not a VTK keyword");
  expect_error(kGrid.substr(0, kGrid.find("SCALARS fixed") + 4), "bad.vtk:line 17:", "truncated");
  expect_error(kGrid.substr(0, kGrid.find("CELL_DATA") + 4), "bad.vtk:line 20:", "truncated");
}

TEST(ReadVtk, RejectsOtherHeadersAndDatasets) {
  expect_error(replace_all(kGrid, "# vtk DataFile", "# VTX DataFile"), "bad.vtk:line 1:", "legacy VTK");
  expect_error(replace_all(kGrid, "UNSTRUCTURED_GRID", "STRUCTURED_GRID"), "bad.vtk:line 4:",
               "only UNSTRUCTURED_GRID");
  expect_error("# vtk DataFile Version 3.0\n", "bad.vtk:line", "file ends");
}

TEST(ReadVtk, RejectsTruncatedFiles) {
  const std::string cut = "0 1 1 1 1 1";
  expect_error(kGrid.substr(0, kGrid.find(cut) + cut.size()), "bad.vtk:line", "file ends", kTooBig);
  expect_error(kGrid.substr(0, kGrid.find("8 1 2 5 4 7 8 11") + 16), "bad.vtk:line 12:", "file ends");
  expect_error(kGrid.substr(0, kGrid.find("CELL_TYPES 2\n12\n") + 16), "bad.vtk:line 15:",
               "file ends");
  expect_error(kGrid.substr(0, kGrid.find("1 0 0 0 0 0 0 0 0 0 0 1") + 8), "bad.vtk:line",
               "file ends", kTooBig);
  // Long numbers: the count fits, the last point is cut.
  const std::string longer =
      replace_all(kGrid, "0 1 1 1 1 1 2 1 1\n",
                  "0.000000 1.000000 1.000000 1.000000 1.000000 1.000000 2.000000 1.000000 1.000000\n");
  const std::string last = "2.000000 1.000000";
  expect_error(longer.substr(0, longer.find(last) + last.size()), "bad.vtk:line 9:", "file ends");
}

TEST(ReadVtk, RejectsCountsLargerThanTheFileBeforeAllocating) {
  expect_error(replace_all(kGrid, "POINTS 12", "POINTS 5000000000000"), "bad.vtk:line 5:",
               "more than the rest of the file");
  expect_error(replace_all(kGrid, "CELLS 2 18", "CELLS 2 90000000000"), "bad.vtk:line 10:",
               "more than the rest of the file");
}

TEST(ReadVtk, RejectsWrongCounts) {
  expect_error(replace_all(kGrid, "CELLS 2 18", "CELLS 2 19"), "bad.vtk:line", "CELLS size 19");
  expect_error(replace_all(kGrid, "CELL_TYPES 2", "CELL_TYPES 3"), "bad.vtk:line 13:", "does not match");
  expect_error(replace_all(kGrid, "POINT_DATA 12", "POINT_DATA 11"), "bad.vtk:line 16:",
               "does not match");
  expect_error(replace_all(kGrid, "8 1 2 5 4 7 8 11 10", "9 1 2 5 4 7 8 11 10"), "bad.vtk:line 12:",
               "more than the CELLS size");
}

TEST(ReadVtk, RejectsNonNumericValues) {
  expect_error(replace_all(kGrid, "2 1 0\n", "2 one 0\n"), "bad.vtk:line 7:", "\"one\"");
  expect_error(replace_all(kGrid, "8 0 1 4 3", "8 0 1 4 x3"), "bad.vtk:line 11:", "\"x3\"");
  expect_error(replace_all(kGrid, "12\n12\n", "12\nhex\n"), "bad.vtk:line 15:", "\"hex\"");
}

TEST(ReadVtk, RejectsNanAndInfiniteCoordinates) {
  for (const char* bad : {"nan", "NaN", "inf", "-inf", "1e400"}) {
    expect_error(replace_all(kGrid, "0 0 1 1 0 1", std::string("0 0 1 1 ") + bad + " 1"),
                 "bad.vtk:line 8:", "finite");
  }
}

TEST(ReadVtk, RejectsMissingSections) {
  const std::size_t types = kGrid.find("CELL_TYPES");
  expect_error(kGrid.substr(0, types), "bad.vtk:", "no CELL_TYPES");
  const std::size_t cells = kGrid.find("CELLS");
  expect_error(kGrid.substr(0, cells), "bad.vtk:", "no CELLS");
  expect_error(kGrid.substr(0, cells) + kGrid.substr(types), "bad.vtk:line 10:", "CELL_TYPES before CELLS");
  expect_error("# vtk DataFile Version 3.0\nx\nASCII\nDATASET UNSTRUCTURED_GRID\n", "bad.vtk:",
               "no POINTS");
}

TEST(ReadVtk, RejectsUnknownCellTypesAndWrongNodeCounts) {
  expect_error(replace_all(kGrid, "12\n12\n", "12\n99\n"), "bad.vtk:line 15:", "unknown VTK cell type 99");
  std::string seven = replace_all(kGrid, "CELLS 2 18", "CELLS 2 17");
  seven = replace_all(seven, "8 1 2 5 4 7 8 11 10", "7 1 2 5 4 7 8 11");
  expect_error(seven, "bad.vtk:line 15:", "needs 8 points");
}

TEST(ReadVtk, RejectsPointIndexOutOfRange) {
  expect_error(replace_all(kGrid, "8 1 2 5 4 7 8 11 10", "8 1 2 5 4 7 8 12 10"), "bad.vtk:line 12:",
               "point 12");
  expect_error(replace_all(kGrid, "8 1 2 5 4 7 8 11 10", "8 1 2 5 4 7 8 -1 10"), "bad.vtk:line 12:",
               "point -1");
}

TEST(ReadVtk, EveryTruncationAndCorruptionGivesAnErrorOrAMesh) {
  test::expect_damage_gives_error_or_mesh(kGrid, [](const std::string& text, const std::string& name) {
    return read_vtk(text, name);
  });
}

// --- the shared data set -----------------------------------------------------

// Hex and vertex counts of SOURCES.md (facts of the published files).
const std::map<std::string, std::pair<int, int>> kVtkCounts = {
    {"joint.vtk", {2010, 2711}},
    {"rockarm.vtk", {1858, 2651}},
    {"bunny.vtk", {2832, 3724}},
    {"hex_5_tangled.vtk", {125, 216}},
    {"pave3.e.vtk", {1791, 2385}},
    {"pave_cyl.e.vtk", {3120, 3948}},
    {"par_untangle_original_hex_mesh.1.0.vtk", {125, 216}},
    {"par_untangle_smoothed_hex_mesh.1.0.vtk", {125, 216}},
    {"cub_fru.vtk", {10752, 12753}},
    {"1000hex-block-internal-bias.vtk", {1000, 1331}},
    {"single_hex.vtk", {1, 8}},
    {"rockerarm.vtk", {3840, 5110}},
    {"rockerarm_improve.vtk", {3840, 5110}},
    {"mount_1_hex.vtk", {4224, 5663}},
    {"mount_1_hex_improve.vtk", {4224, 5663}},
};

TEST(ReadVtk, SharedDataCountsAndByteIdenticalRoundTrip) {
  const std::filesystem::path dir(HEXFRAME_SHARED_DATA);
  if (!std::filesystem::is_directory(dir)) GTEST_SKIP() << "no shared data at " << dir;
  int seen = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    const std::string path = entry.path().string();
    if (file_extension(path) != "vtk") continue;
    const std::string file = entry.path().filename().string();
    SCOPED_TRACE(file);
    const std::string bytes = read_file(path);
    const HexMesh m = read_vtk(bytes, path);
    const auto it = kVtkCounts.find(file);
    if (it == kVtkCounts.end()) {
      ADD_FAILURE() << file << " is not in the SOURCES.md table of this test";
    } else {
      EXPECT_EQ(m.nhexes(), it->second.first);
      EXPECT_EQ(m.nverts(), it->second.second);
    }
    EXPECT_TRUE(write_vtk(m) == bytes) << "unchanged round trip differs";
    ++seen;
  }
  EXPECT_EQ(seen, static_cast<int>(kVtkCounts.size()));
}

TEST(ReadVtk, SharedMesquiteFilesLockTheirFixedVertices) {
  const std::filesystem::path path = std::filesystem::path(HEXFRAME_SHARED_DATA) / "single_hex.vtk";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "no shared data at " << path;
  const HexMesh m = read_vtk(read_file(path.string()), path.string());
  // single_hex.vtk flags its first seven points fixed and the last one free.
  EXPECT_EQ(m.locked, (std::vector<std::uint8_t>{1, 1, 1, 1, 1, 1, 1, 0}));
}

}  // namespace
}  // namespace hexframe
