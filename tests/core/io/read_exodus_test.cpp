// read_exodus / write_exodus (optional: skipped in a build without
// libexodusii): clean output read back, lossless write-back, a meshio file
// with a tet and a "fixed" node set, and cut or foreign bytes refused.
#include "hexframe/io/read_exodus.h"

#include <gtest/gtest.h>

#include <string>

#include "hexframe/api.h"
#include "hexframe/io/write_exodus.h"
#include "hexframe/io/write_inp.h"
#include "hexframe/util/error.h"
#include "support/mesh_builders.h"
#include "support/python_check.h"

namespace hexframe {
namespace {

HexMesh grid_with_tags_and_fixed() {
  HexMesh g = test::make_grid(3, 2, 1);
  g.points[5].y() += 0.1;
  g.hex_tags = {2, 2, 2, 7, 7, 7};
  g.locked.assign(g.nverts(), 0);
  g.locked[0] = g.locked[3] = 1;
  return g;
}

TEST(ReadExodus, CleanWriteReadsBackAndWritesBackByteIdentical) {
  if (!have_exodus()) GTEST_SKIP() << "built without libexodusii";
  const HexMesh g = grid_with_tags_and_fixed();
  const std::string bytes = write_exodus(g);
  HexMesh m = read_exodus(bytes, "grid.exo");
  EXPECT_EQ(m.points, g.points);
  EXPECT_EQ(m.hexes, g.hexes);
  EXPECT_EQ(m.hex_tags, g.hex_tags);
  EXPECT_EQ(m.locked, g.locked);
  EXPECT_EQ(write_exodus(m), bytes);
  EXPECT_EQ(write_exodus(g), bytes);  // deterministic
  m.points[8] = Eigen::Vector3d(1.1, 0.9, 0.25);
  const HexMesh back = read_exodus(write_exodus(m), "moved.exo");
  EXPECT_EQ(back.points, m.points);
  EXPECT_EQ(back.hexes, g.hexes);
  EXPECT_EQ(back.locked, g.locked);
}

TEST(ReadExodus, CutAndForeignBytesAreRefused) {
  if (!have_exodus()) GTEST_SKIP() << "built without libexodusii";
  const std::string bytes = write_exodus(grid_with_tags_and_fixed());
  for (int i = 0; i < 40; ++i) {
    const std::size_t cut = i * bytes.size() / 40;
    EXPECT_THROW(read_exodus(bytes.substr(0, cut), "cut.exo"), Error) << "cut at " << cut;
  }
  EXPECT_THROW(read_exodus("MeshVersionFormatted 2\n", "text.exo"), Error);
}

TEST(ReadExodus, MeshioFileKeepsItsTetAndNodeSetAndReadsOurs) {
  if (!have_exodus()) GTEST_SKIP() << "built without libexodusii";
  if (!test::have_python_module("meshio") || !test::have_python_module("netCDF4"))
    GTEST_SKIP() << "python3 with meshio and netCDF4 not available";
  test::TempDir dir;
  std::string out;
  ASSERT_EQ(test::run_python(dir, "make", R"(
import meshio, numpy as np
pts = np.array([[x, y, z] for z in range(2) for y in range(2) for x in range(3)], float)
i = lambda x, y, z: x + 3 * y + 6 * z
hexes = [[i(x,0,0), i(x+1,0,0), i(x+1,1,0), i(x,1,0), i(x,0,1), i(x+1,0,1), i(x+1,1,1), i(x,1,1)] for x in range(2)]
meshio.write("theirs.exo", meshio.Mesh(pts, [("hexahedron", np.array(hexes)), ("tetra", np.array([[0, 1, 3, 6]]))],
                                       point_sets={"fixed": np.array([0, 11])}))
)", &out), 0) << out;
  const std::string theirs = test::read_text(dir.file("theirs.exo"));
  HexMesh m = read_exodus(theirs, "theirs.exo");
  const HexMesh g = test::make_grid(2, 1, 1);
  EXPECT_EQ(m.points, g.points);
  EXPECT_EQ(m.hexes, g.hexes);
  EXPECT_EQ(m.locked, (std::vector<std::uint8_t>{1, 1, 0, 1, 0, 0, 1, 0, 0, 0, 0, 1}));
  ASSERT_EQ(m.source->other_elements.size(), 1u);
  EXPECT_EQ(m.source->other_elements[0].second, 1u);
  EXPECT_THROW(write_mesh_bytes(m, "out.inp"), Error);  // the tet would be lost
  EXPECT_EQ(write_exodus(m), theirs);
  m.points[4] = Eigen::Vector3d(1.25, 0.75, 0.125);
  test::write_text(dir.file("moved.exo"), write_exodus(m));
  HexMesh c = test::make_grid(2, 1, 1);
  c.points[4] = Eigen::Vector3d(1.25, 0.75, 0.125);
  test::write_text(dir.file("clean.exo"), write_exodus(c));
  ASSERT_EQ(test::run_python(dir, "check", R"(
import meshio
m = meshio.read("moved.exo")
assert list(m.points[4]) == [1.25, 0.75, 0.125], m.points[4]
assert {c.type: len(c.data) for c in m.cells} == {"hexahedron": 2, "tetra": 1}, m.cells
assert sorted(m.point_sets["fixed"]) == [0, 11], m.point_sets
c = meshio.read("clean.exo")
assert list(c.points[4]) == [1.25, 0.75, 0.125] and len(c.cells[0].data) == 2
print("ok")
)", &out), 0) << out;
}

}  // namespace
}  // namespace hexframe
