// read_medit on MEDIT snippets (a 2x1x1 grid in the layouts real files use),
// malformed inputs, and every .mesh of the shared data set.
#include "hexframe/io/read_medit.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <map>
#include <string>

#include "hexframe/io/file_io.h"
#include "hexframe/util/error.h"
#include "hexframe/io/write_medit.h"
#include "support/bad_input.h"
#include "support/damaged_text.h"
#include "support/mesh_builders.h"

namespace hexframe {
namespace {

// The grid of test::make_grid(2, 1, 1): vertex (i,j,k) is i + 3 (j + 2 k) + 1.
const std::string kGrid = R"(MeshVersionFormatted 1
Dimension 3
Vertices
12
0 0 0 0
1 0 0 0
2 0 0 0
0 1 0 0
1 1 0 0
2 1 0 0
0 0 1 0
1 0 1 0
2 0 1 0
0 1 1 0
1 1 1 0
2 1 1 0
Hexahedra
2
1 2 5 4 7 8 11 10 1
2 3 6 5 8 9 12 11 2
Quadrilaterals
2
1 4 5 2 3
7 8 11 10 4
End
)";

using test::replace_all;

// The message of the hexframe::Error reading `text` throws, "" if none.
std::string error_of(const std::string& text, const std::string& name = "bad.mesh") {
  return test::error_message([&] { read_medit(text, name); });
}

void expect_grid(const HexMesh& m) {
  const HexMesh g = test::make_grid(2, 1, 1);
  ASSERT_EQ(m.nverts(), 12);
  for (int v = 0; v < 12; ++v) EXPECT_EQ(m.points[v], g.points[v]) << "vertex " << v;
  ASSERT_EQ(m.nhexes(), 2);
  EXPECT_EQ(m.hexes[0], g.hexes[0]);
  EXPECT_EQ(m.hexes[1], g.hexes[1]);
  EXPECT_EQ(m.hex_tags, (std::vector<int>{1, 2}));
  ASSERT_EQ(m.quads.size(), 2u);
  EXPECT_EQ(m.quads[0], (std::array<int, 4>{0, 3, 4, 1}));
  EXPECT_EQ(m.quads[1], (std::array<int, 4>{6, 7, 10, 9}));
  EXPECT_EQ(m.quad_tags, (std::vector<int>{3, 4}));
  EXPECT_TRUE(m.locked.empty());
}

TEST(ReadMedit, ReadsGridWithDimensionOnOneLine) {
  const HexMesh m = read_medit(kGrid, "grid.mesh");
  expect_grid(m);
  ASSERT_NE(m.source, nullptr);
  EXPECT_EQ(m.source->format, Format::Medit);
  EXPECT_EQ(m.source->bytes, kGrid);
  EXPECT_EQ(m.source->points, m.points);
}

TEST(ReadMedit, ReadsDimensionOnTheNextLine) {
  expect_grid(read_medit(replace_all(kGrid, "Dimension 3", "Dimension\n3"), "grid.mesh"));
}

TEST(ReadMedit, ReadsCrlfLineEnds) {
  const std::string crlf = replace_all(kGrid, "\n", "\r\n");
  const HexMesh m = read_medit(crlf, "grid.mesh");
  expect_grid(m);
  // Spans hold exactly "x y z", never the '\r'.
  const auto& s = m.source->coord_spans[4];
  EXPECT_EQ(crlf.substr(s.offset, s.length), "1 1 0");
}

TEST(ReadMedit, ReadsQuadsKeywordAndLowerCaseKeywords) {
  std::string text = replace_all(kGrid, "Quadrilaterals", "Quads");
  expect_grid(read_medit(text, "grid.mesh"));
  text = replace_all(replace_all(replace_all(kGrid, "Vertices", "vertices"), "Hexahedra", "HEXAHEDRA"),
                     "Dimension", "dimension");
  expect_grid(read_medit(text, "grid.mesh"));
}

TEST(ReadMedit, MissingEndIsAccepted) {
  expect_grid(read_medit(replace_all(kGrid, "End\n", ""), "grid.mesh"));
}

TEST(ReadMedit, SkipsSectionsItDoesNotUseAndComments) {
  std::string text = replace_all(kGrid, "Hexahedra\n",
                                 "# a comment line\nEdges\n2\n1 2 0\n2 3 0\n"
                                 "Triangles\n1\n1 2 4 7\nCorners\n2\n1\n3\nRidges\n1\n1\n"
                                 "Normals\n1\n0.5 0.5 0.70710678\nNormalAtVertices\n1\n1 1\n"
                                 "Hexahedra # the volume\n");
  text = replace_all(text, "End\n", "RequiredVertices\n1\n2\nEnd\nanything after End is ignored 1 2\n");
  const HexMesh m = read_medit(text, "grid.mesh");
  expect_grid(m);
  EXPECT_EQ(m.source->bytes, text);
}

TEST(ReadMedit, LocksVerticesOfTetrahedraPrismsAndPyramids) {
  const std::string text = replace_all(kGrid, "End\n",
                                       "Tetrahedra\n1\n1 2 4 7 5\nPyramids\n1\n3 6 9 12 2 0\n"
                                       "Prisms\n0\nEnd\n");
  const HexMesh m = read_medit(text, "grid.mesh");
  ASSERT_EQ(m.locked.size(), 12u);
  const std::vector<std::uint8_t> expected = {1, 1, 1, 1, 0, 1, 1, 0, 1, 0, 0, 1};
  EXPECT_EQ(m.locked, expected);
  EXPECT_EQ(m.nhexes(), 2);
}

TEST(ReadMedit, CoordSpansCoverExactlyTheThreeCoordinates) {
  const std::string text = replace_all(kGrid, "1 1 1 0\n", "  1.5e+00\t1.0E0   1.   7 \n");
  const HexMesh m = read_medit(text, "grid.mesh");
  EXPECT_EQ(m.points[10], Eigen::Vector3d(1.5, 1.0, 1.0));
  const auto& s = m.source->coord_spans[10];
  EXPECT_EQ(text.substr(s.offset, s.length), "1.5e+00\t1.0E0   1.");
  for (int v = 0; v < 12; ++v) {
    const auto& sv = m.source->coord_spans[v];
    EXPECT_NE(text[sv.offset], ' ');
    EXPECT_NE(text[sv.offset + sv.length - 1], ' ');
  }
}

TEST(ReadMedit, NegativeReferencesAndSignedNumbers) {
  std::string text = replace_all(kGrid, "2 1 1 0\n", "+2 +1 1 -1\n");
  text = replace_all(text, "2 3 6 5 8 9 12 11 2", "2 3 6 5 8 9 12 11 -7");
  const HexMesh m = read_medit(text, "grid.mesh");
  EXPECT_EQ(m.points[11], Eigen::Vector3d(2, 1, 1));
  EXPECT_EQ(m.hex_tags[1], -7);
}

// --- malformed input: each error names the file and the line ---------------

TEST(ReadMedit, RejectsVertexIndexOutOfRange) {
  const std::string e = error_of(replace_all(kGrid, "2 3 6 5 8 9 12 11 2", "2 3 6 5 8 9 13 11 2"));
  EXPECT_NE(e.find("bad.mesh:line 20:"), std::string::npos) << e;
  EXPECT_NE(e.find("vertex 13"), std::string::npos) << e;
  const std::string zero = error_of(replace_all(kGrid, "1 4 5 2 3", "0 4 5 2 3"));
  EXPECT_NE(zero.find("bad.mesh:line 23:"), std::string::npos) << zero;
}

TEST(ReadMedit, RejectsTruncatedFile) {
  // Cut inside the last record: the count still fits, the record does not.
  const std::string cut = "7 8 11 10";
  const std::string e = error_of(kGrid.substr(0, kGrid.rfind(cut) + cut.size()));
  EXPECT_NE(e.find("bad.mesh:line 24:"), std::string::npos) << e;
  EXPECT_NE(e.find("file ends"), std::string::npos) << e;
  // Cut earlier: the remaining bytes cannot hold the declared records.
  for (const char* at : {"2 0 1 0", "Hexahedra\n2\n1 2 5", "Quadrilaterals\n2\n"}) {
    const std::string text = kGrid.substr(0, kGrid.find(at) + std::string(at).size());
    const std::string m = error_of(text);
    EXPECT_NE(m.find("bad.mesh:line"), std::string::npos) << at << ": " << m;
    EXPECT_TRUE(m.find("file ends") != std::string::npos ||
                m.find("more than the rest of the file") != std::string::npos)
        << at << ": " << m;
  }
}

TEST(ReadMedit, RejectsCountLargerThanTheFileBeforeAllocating) {
  const std::string e = error_of(replace_all(kGrid, "Vertices\n12\n", "Vertices\n4000000000000\n"));
  EXPECT_NE(e.find("bad.mesh:line 4:"), std::string::npos) << e;
  EXPECT_NE(e.find("more than the rest of the file"), std::string::npos) << e;
  const std::string h = error_of(replace_all(kGrid, "Hexahedra\n2\n", "Hexahedra\n9999999\n"));
  EXPECT_NE(h.find("bad.mesh:line 18:"), std::string::npos) << h;
}

TEST(ReadMedit, RejectsWrongCounts) {
  // One vertex fewer than the lines hold: the extra line is not a keyword.
  const std::string e = error_of(replace_all(kGrid, "Vertices\n12\n", "Vertices\n11\n"));
  EXPECT_NE(e.find("bad.mesh:line 16:"), std::string::npos) << e;
  EXPECT_NE(e.find("expected a keyword"), std::string::npos) << e;
}

TEST(ReadMedit, RejectsNonNumericValues) {
  const std::string e = error_of(replace_all(kGrid, "2 1 0 0\n", "2 x1 0 0\n"));
  EXPECT_NE(e.find("bad.mesh:line 10:"), std::string::npos) << e;
  EXPECT_NE(e.find("x1"), std::string::npos) << e;
  const std::string i = error_of(replace_all(kGrid, "1 2 5 4 7 8 11 10 1", "1 2 5 4 7 8 11 10.5 1"));
  EXPECT_NE(i.find("bad.mesh:line 19:"), std::string::npos) << i;
}

TEST(ReadMedit, RejectsNanAndInfiniteCoordinates) {
  for (const char* bad : {"nan", "inf", "-Infinity", "1e999"}) {
    const std::string e = error_of(replace_all(kGrid, "0 1 1 0\n", std::string("0 ") + bad + " 1 0\n"));
    EXPECT_NE(e.find("bad.mesh:line 14:"), std::string::npos) << bad << ": " << e;
    EXPECT_NE(e.find("finite"), std::string::npos) << bad << ": " << e;
  }
}

TEST(ReadMedit, RejectsMissingSections) {
  const std::size_t h = kGrid.find("Hexahedra");
  const std::size_t q = kGrid.find("Quadrilaterals");
  EXPECT_NE(error_of(kGrid.substr(0, h) + kGrid.substr(q)).find("no Hexahedra"), std::string::npos);
  const std::string novert = "MeshVersionFormatted 1\nDimension 3\nEnd\n";
  EXPECT_NE(error_of(novert).find("no Vertices"), std::string::npos);
  const std::string e = error_of(replace_all(kGrid, "Dimension 3\n", ""));
  EXPECT_NE(e.find("bad.mesh:line 2:"), std::string::npos) << e;
  EXPECT_NE(e.find("Dimension"), std::string::npos) << e;
  EXPECT_NE(error_of(replace_all(kGrid, "Dimension 3", "Dimension 2")).find("bad.mesh:line 2:"),
            std::string::npos);
}

TEST(ReadMedit, RejectsElementsBeforeVertices) {
  const std::string text =
      "MeshVersionFormatted 1\nDimension 3\nHexahedra\n1\n1 2 3 4 5 6 7 8 0\nEnd\n";
  const std::string e = error_of(text);
  EXPECT_NE(e.find("bad.mesh:line 3:"), std::string::npos) << e;
}

TEST(ReadMedit, EveryTruncationAndCorruptionGivesAnErrorOrAMesh) {
  test::expect_damage_gives_error_or_mesh(kGrid, [](const std::string& text, const std::string& name) {
    return read_medit(text, name);
  });
}

// --- the shared data set -----------------------------------------------------

// Hex and vertex counts of SOURCES.md (facts of the published files).
const std::map<std::string, std::pair<int, int>> kMeditCounts = {
    {"hanger_stresstest_in.mesh", {4539, 6633}}, {"hanger_stresstest_out.mesh", {4539, 6633}},
    {"block_in.mesh", {2520, 3180}},             {"block_out.mesh", {2520, 3180}},
    {"block_stresstest_in.mesh", {2520, 3180}},  {"block_stresstest_out.mesh", {2520, 3180}},
    {"bunny_in.mesh", {37734, 41749}},           {"bunny_out.mesh", {37734, 41749}},
    {"dragon_in.mesh", {14009, 18147}},          {"dragon_out.mesh", {14009, 18147}},
    {"cap_in.mesh", {4420, 5449}},               {"cap_out.mesh", {4420, 5449}},
    {"big_buddy.mesh", {15232, 18951}},          {"Double_hinge_NH.mesh", {3770, 5012}},
    {"motor_tail.mesh", {7264, 9914}},           {"mid2Fem.mesh", {908, 1590}},
    {"sphinx.mesh", {3944, 4935}},               {"hanger.mesh", {378, 1103}},
    {"rod.mesh", {1256, 1665}},                  {"knob.mesh", {4032, 4968}},
    {"hand1.mesh", {6176, 7623}},                {"beam.mesh", {444, 629}},
    {"Tic-tac-toe.mesh", {5688, 6432}},          {"CAD10.mesh", {1253, 1688}},
    {"Cogwheel2.mesh", {1320, 2280}},            {"Cow.mesh", {3424, 4259}},
    {"twisting.mesh", {64, 153}},                {"val5.mesh", {5, 22}},
    {"ellipsoid.mesh", {6816, 7293}},            {"rockerarm.mesh", {10600, 12751}},
};

TEST(ReadMedit, SharedDataCountsAndByteIdenticalRoundTrip) {
  const std::filesystem::path dir(HEXFRAME_SHARED_DATA);
  if (!std::filesystem::is_directory(dir)) GTEST_SKIP() << "no shared data at " << dir;
  int seen = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    const std::string path = entry.path().string();
    if (file_extension(path) != "mesh") continue;
    const std::string file = entry.path().filename().string();
    SCOPED_TRACE(file);
    const std::string bytes = read_file(path);
    const HexMesh m = read_medit(bytes, path);
    const auto it = kMeditCounts.find(file);
    if (it == kMeditCounts.end()) {
      ADD_FAILURE() << file << " is not in the SOURCES.md table of this test";
    } else {
      EXPECT_EQ(m.nhexes(), it->second.first);
      EXPECT_EQ(m.nverts(), it->second.second);
    }
    EXPECT_TRUE(write_medit(m) == bytes) << "unchanged round trip differs";
    ++seen;
  }
  EXPECT_EQ(seen, static_cast<int>(kMeditCounts.size()));
}

}  // namespace
}  // namespace hexframe
