// read_inp / write_inp: an Abaqus deck with sparse node ids, a continued
// element line, a tet, sets by id, by name and by GENERATE, and keyword
// blocks hexframe does not read; lossless write-back, clean output, cut and
// malformed files, and meshio reading what we write.
#include "hexframe/io/read_inp.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "hexframe/api.h"
#include "hexframe/io/read_vtu.h"
#include "hexframe/io/write_inp.h"
#include "hexframe/io/write_vtu.h"
#include "hexframe/util/error.h"
#include "support/bad_input.h"
#include "support/damaged_text.h"
#include "support/mesh_builders.h"
#include "support/python_check.h"

namespace hexframe {
namespace {

// make_grid(2, 1, 1) with node v numbered 10 * (v + 1), listed out of order.
const std::string kDeck = R"(*HEADING
grid 2x1x1
** a comment line
*NODE, NSET=ALLN
30, 2., 0., 0.
10, 0., 0., 0.
20, 1., 0., 0.
40, 0., 1., 0.
50, 1.0, 1.0, 0.0
60, 2, 1, 0
70,0,0,1
80, 1, 0, 1
90, 2, 0, 1
100, 0, 1, 1
110, 1, 1, 1
120, 2, 1, 1
*Element, type=C3D8R, elset=BLOCK
1, 10, 20, 50, 40, 70, 80, 110,
 100
2, 20, 30, 60, 50, 80, 90, 120, 110
*ELEMENT, TYPE=C3D4
7, 10, 20, 40, 70
*NSET, NSET=CORNER
120
*Nset, nset=Fixed
10, CORNER
*ELSET, ELSET=SOME, GENERATE
1, 2, 1
*MATERIAL, NAME=STEEL
*ELASTIC
210000., 0.3
*SOLID SECTION, ELSET=BLOCK, MATERIAL=STEEL
*STEP
*STATIC
*BOUNDARY
FIXED, ENCASTRE
*END STEP
)";

// Node 10 and 120 by the FIXED set, 10 20 40 70 by the tet.
const std::vector<std::uint8_t> kLocked = {1, 1, 0, 1, 0, 0, 1, 0, 0, 0, 0, 1};

using test::replace_first;

std::string error_of(const std::string& text) {
  return test::error_message([&] { read_inp(text, "bad.inp"); });
}

// Points in file order: ids 30 10 20 40 ...: index of make_grid vertex v.
const int kFileIndex[12] = {1, 2, 0, 3, 4, 5, 6, 7, 8, 9, 10, 11};

TEST(ReadInp, ReadsSparseIdsContinuedLinesAndSets) {
  const HexMesh m = read_inp(kDeck, "grid.inp");
  const HexMesh g = test::make_grid(2, 1, 1);
  ASSERT_EQ(m.nverts(), 12);
  for (int v = 0; v < 12; ++v) EXPECT_EQ(m.points[kFileIndex[v]], g.points[v]) << v;
  ASSERT_EQ(m.nhexes(), 2);
  for (int h = 0; h < 2; ++h)
    for (int lv = 0; lv < 8; ++lv) EXPECT_EQ(m.hexes[h][lv], kFileIndex[g.hexes[h][lv]]);
  EXPECT_EQ(m.hex_tags, (std::vector<int>{1, 1}));
  std::vector<std::uint8_t> locked(12);
  for (int v = 0; v < 12; ++v) locked[kFileIndex[v]] = kLocked[v];
  EXPECT_EQ(m.locked, locked);
  using Kinds = std::vector<std::pair<std::string, std::size_t>>;
  EXPECT_EQ(m.source->other_elements, (Kinds{{"elements of Abaqus type C3D4", 1}}));
  const CoordSpan s = m.source->coord_spans[4];
  EXPECT_EQ(kDeck.substr(s.offset, s.length), "1.0, 1.0, 0.0");
}

TEST(ReadInp, RoundTripIsByteIdenticalAndAMovedNodeChangesOnlyItsCoordinates) {
  HexMesh m = read_inp(kDeck, "grid.inp");
  EXPECT_EQ(write_inp(m), kDeck);
  m.points[4] = Eigen::Vector3d(1.1, 0.9, 0.25);
  const std::string out = write_inp(m);
  EXPECT_EQ(out, replace_first(kDeck, "50, 1.0, 1.0, 0.0", "50, 1.1000000000000001, 0.90000000000000002, 0.25"));
  EXPECT_EQ(read_inp(out, "out.inp").points[4], m.points[4]);
}

TEST(ReadInp, CleanWriteReadsBackWithTagsAndFixedNodes) {
  HexMesh g = test::make_grid(3, 2, 1);
  g.points[5].y() += 0.1;
  g.hex_tags = {1, 1, 2, 2, 2, 3};
  g.locked.assign(g.nverts(), 0);
  for (int v = 0; v < g.nverts(); v += 2) g.locked[v] = 1;  // more than 16: a continued *NSET
  const std::string out = write_inp(g);
  const HexMesh back = read_inp(out, "clean.inp");
  EXPECT_EQ(back.points, g.points);
  EXPECT_EQ(back.hexes, g.hexes);
  EXPECT_EQ(back.hex_tags, g.hex_tags);
  EXPECT_EQ(back.locked, g.locked);
  EXPECT_EQ(write_inp(back), out);
  EXPECT_THROW(write_inp(g, 1), Error);
}

TEST(ReadInp, OtherElementsAreNotDroppedSilentlyByAnotherFormat) {
  const HexMesh m = read_inp(kDeck, "grid.inp");
  try {
    write_mesh_bytes(m, "out.vtu");
    FAIL() << "the tet would be lost";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("out.vtu: a VTK XML (VTU) file written by hexframe cannot hold grid.inp's "
                                         "elements of Abaqus type C3D4 (1)"),
              std::string::npos)
        << e.what();
  }
  // Dropping them is possible when asked for; the same format keeps them.
  WriteOptions drop;
  drop.drop_unsupported = true;
  EXPECT_EQ(read_vtu(write_mesh_bytes(m, "out.vtu", drop), "out.vtu").nhexes(), 2);
  EXPECT_EQ(write_mesh_bytes(m, "same.inp"), kDeck);
}

TEST(ReadInp, EveryCutInsideALineIsRefused) {
  for (std::size_t n = 1; n < kDeck.size(); ++n) {
    const std::string e = error_of(kDeck.substr(0, n));
    if (kDeck[n - 1] != '\n') {
      ASSERT_NE(e, "") << "cut at " << n;
    }
    if (!e.empty()) {
      EXPECT_EQ(e.rfind("bad.inp:line ", 0), 0u) << e;
      EXPECT_EQ(e.find('\n'), std::string::npos) << e;
    }
  }
  // Cut after the first line of the continued element: refused too.
  const std::string cut = kDeck.substr(0, kDeck.find(" 100\n"));
  EXPECT_NE(error_of(cut), "");
}

TEST(ReadInp, MalformedDecksNameTheLine) {
  auto expect = [](const std::string& text, const std::string& place, const std::string& cause) {
    test::expect_message(error_of(text), place, cause);
  };
  expect(replace_first(kDeck, "60, 2, 1, 0", "60, 2, x, 0"), "bad.inp:line 10:", "expected a coordinate");
  expect(replace_first(kDeck, "60, 2, 1, 0", "60, 2, 1"), "bad.inp:line 10:", "three coordinates");
  expect(replace_first(kDeck, "60, 2, 1, 0", "50, 2, 1, 0"), "bad.inp:line 10:", "node 50 is defined twice");
  expect(replace_first(kDeck, "2, 20, 30, 60", "2, 20, 33, 60"), "bad.inp:line 20:", "refers to node 33");
  expect(replace_first(kDeck, "80, 90, 120, 110\n", "80, 90, 120\n"), "bad.inp:line 20:", "has 7 nodes, not 8");
  expect(replace_first(kDeck, "80, 90, 120, 110\n", "80, 90, 120, 110, 5\n"), "bad.inp:line 20:", "has 9 nodes");
  expect(replace_first(kDeck, "10, CORNER", "10, NOSUCH"), "bad.inp:line 26:", "unknown set \"NOSUCH\"");
  expect(replace_first(kDeck, "10, CORNER", "10, 13"), "bad.inp:line 26:", "node 13 of a set is not defined");
  expect(replace_first(kDeck, "*ELEMENT, TYPE=C3D4", "*ELEMENT"), "bad.inp:line 21:", "without TYPE=");
  expect(replace_first(kDeck, "1, 2, 1\n", "2, 1, 1\n"), "bad.inp:line 28:", "not an increasing range");
  expect("1, 0, 0, 0\n", "bad.inp:line 1:", "data before the first keyword");
  expect("*HEADING\n", "bad.inp:line", "no *NODE");
}

TEST(ReadInp, MeshioReadsOursAndWeReadMeshios) {
  if (!test::have_python_module("meshio")) GTEST_SKIP() << "python3 with meshio not available";
  test::TempDir dir;
  // meshio 5.0 takes no set names inside a set.
  HexMesh m = read_inp(replace_first(kDeck, "10, CORNER", "10, 120"), "grid.inp");
  m.points[4] = Eigen::Vector3d(1.25, 0.75, 0.125);
  test::write_text(dir.file("moved.inp"), write_inp(m));
  HexMesh c = test::make_grid(2, 1, 1);
  c.points[4] = Eigen::Vector3d(1.25, 0.75, 0.125);
  test::write_text(dir.file("clean.inp"), write_inp(c));
  std::string out;
  ASSERT_EQ(test::run_python(dir, "check", R"(
import meshio, numpy as np
for n, nhex in [("moved.inp", 2), ("clean.inp", 2)]:
    m = meshio.read(n)
    assert list(m.points[4]) == [1.25, 0.75, 0.125], (n, m.points[4])
    assert sum(len(b.data) for b in m.cells if b.type == "hexahedron") == nhex, n
pts = np.array([[x, y, z] for z in range(2) for y in range(2) for x in range(3)], float)
i = lambda x, y, z: x + 3 * y + 6 * z
hexes = [[i(x,0,0), i(x+1,0,0), i(x+1,1,0), i(x,1,0), i(x,0,1), i(x+1,0,1), i(x+1,1,1), i(x,1,1)] for x in range(2)]
meshio.write("theirs.inp", meshio.Mesh(pts, [("hexahedron", np.array(hexes))]))
print("ok")
)", &out), 0) << out;
  const std::string theirs = test::read_text(dir.file("theirs.inp"));
  const HexMesh t = read_inp(theirs, "theirs.inp");
  const HexMesh g = test::make_grid(2, 1, 1);
  EXPECT_EQ(t.points, g.points);
  EXPECT_EQ(t.hexes, g.hexes);
  EXPECT_EQ(write_inp(t), theirs);
}

TEST(ReadInp, EveryDamageGivesAnErrorOrAMesh) {
  test::expect_damage_gives_error_or_mesh(kDeck, [](const std::string& text, const std::string& name) {
    return read_inp(text, name);
  });
}

}  // namespace
}  // namespace hexframe
