// Legacy VTK BINARY: read_vtk and write_vtk on big-endian files built here
// (the 2x1x1 grid, with "fixed" flags, a tet and cell data, in the 3.0 and
// 5.1 cell layouts, double and float points), truncations, and files of
// meshio and VTK itself read back both ways.
#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "hexframe/io/read_vtk.h"
#include "hexframe/io/write_vtk.h"
#include "hexframe/util/error.h"
#include "support/bad_input.h"
#include "support/mesh_builders.h"
#include "support/python_check.h"

namespace hexframe {
namespace {

void be(std::string& out, std::uint64_t bits, int size) {
  for (int i = size - 1; i >= 0; --i) out += static_cast<char>((bits >> (8 * i)) & 0xff);
}
void be_double(std::string& out, double d) {
  std::uint64_t u;
  std::memcpy(&u, &d, 8);
  be(out, u, 8);
}
void be_float(std::string& out, float f) {
  std::uint32_t u;
  std::memcpy(&u, &f, 4);
  be(out, u, 4);
}

const std::vector<std::uint8_t> kFixed = {1, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 1};

// The grid of make_grid(2, 1, 1) plus the tet 0 1 3 6, as VTK writes BINARY.
std::string binary_grid(bool v51, bool float_points) {
  const HexMesh g = test::make_grid(2, 1, 1);
  std::string s = std::string("# vtk DataFile Version ") + (v51 ? "5.1" : "3.0") +
                  "\nbinary grid\nBINARY\nDATASET UNSTRUCTURED_GRID\nPOINTS 12 " +
                  (float_points ? "float" : "double") + "\n";
  for (const auto& p : g.points)
    for (int k = 0; k < 3; ++k) float_points ? be_float(s, static_cast<float>(p[k])) : be_double(s, p[k]);
  s += "\n";
  std::vector<std::vector<int>> cells = {{g.hexes[0].begin(), g.hexes[0].end()},
                                         {g.hexes[1].begin(), g.hexes[1].end()},
                                         {0, 1, 3, 6}};
  if (v51) {
    s += "CELLS 4 20\nOFFSETS vtktypeint64\n";
    for (long long o : {0, 8, 16, 20}) be(s, o, 8);
    s += "\nCONNECTIVITY vtktypeint64\n";
    for (const auto& c : cells)
      for (int v : c) be(s, v, 8);
  } else {
    s += "CELLS 3 23\n";
    for (const auto& c : cells) {
      be(s, c.size(), 4);
      for (int v : c) be(s, v, 4);
    }
  }
  s += "\nCELL_TYPES 3\n";
  for (int t : {12, 12, 10}) be(s, t, 4);
  s += "\nPOINT_DATA 12\nSCALARS fixed int 1\nLOOKUP_TABLE default\n";
  for (auto f : kFixed) be(s, f, 4);
  s += "\nVECTORS disp float\n";
  for (int i = 0; i < 36; ++i) be_float(s, 0.5f);
  s += "\nCELL_DATA 3\nFIELD FieldData 1\ngid 1 3 double\n";
  for (double d : {1.0, 2.0, 3.0}) be_double(s, d);
  s += "\n";
  return s;
}

using test::replace_first;

std::string printable(const std::string& s) {
  std::string out;
  for (char c : s) out += (c >= 32 && c < 127) ? std::string(1, c) : "\\x" + std::to_string(static_cast<unsigned char>(c));
  return out;
}

std::string error_of(const std::string& text) {
  return test::error_message([&] { read_vtk(text, "bad.vtk"); });
}

// The tet's points locked on top of the "fixed" ones.
const std::vector<std::uint8_t> kLocked = {1, 1, 0, 1, 0, 0, 1, 0, 0, 0, 0, 1};

TEST(ReadVtkBinary, ReadsBothCellLayoutsAndFloatPoints) {
  const HexMesh g = test::make_grid(2, 1, 1);
  for (bool v51 : {false, true})
    for (bool fl : {false, true}) {
      SCOPED_TRACE(std::to_string(v51) + std::to_string(fl));
      const std::string text = binary_grid(v51, fl);
      const HexMesh m = read_vtk(text, "grid.vtk");
      EXPECT_EQ(m.points, g.points);
      EXPECT_EQ(m.hexes, g.hexes);
      EXPECT_EQ(m.locked, kLocked);
      ASSERT_TRUE(m.source->binary);
      EXPECT_TRUE(m.source->big_endian);
      const CoordSpan s = m.source->coord_spans[1];
      EXPECT_EQ(s.length, fl ? 12u : 24u);
      EXPECT_EQ(s.offset, text.find(fl ? "float\n" : "double\n") + (fl ? 6 : 7) + s.length);
    }
}

TEST(ReadVtkBinary, UnchangedRoundTripIsByteIdentical) {
  for (bool v51 : {false, true})
    for (bool fl : {false, true}) {
      const std::string text = binary_grid(v51, fl);
      EXPECT_EQ(write_vtk(read_vtk(text, "grid.vtk")), text);
    }
}

TEST(ReadVtkBinary, MovedPointChangesOnlyItsBytes) {
  for (bool fl : {false, true}) {
    const std::string text = binary_grid(false, fl);
    HexMesh m = read_vtk(text, "grid.vtk");
    const Eigen::Vector3d moved(1.1, 0.9, 0.0625);
    m.points[4] = moved;
    const std::string out = write_vtk(m);
    ASSERT_EQ(out.size(), text.size());
    const CoordSpan s = m.source->coord_spans[4];
    for (std::size_t i = 0; i < out.size(); ++i)
      if (i < s.offset || i >= s.offset + s.length) {
        ASSERT_EQ(out[i], text[i]) << i;
      }
    EXPECT_NE(out.substr(s.offset, s.length), text.substr(s.offset, s.length));
    const HexMesh back = read_vtk(out, "out.vtk");
    if (fl)
      EXPECT_EQ(back.points[4], moved.cast<float>().cast<double>());
    else
      EXPECT_EQ(back.points[4], moved);
    EXPECT_EQ(back.locked, kLocked);
  }
}

TEST(ReadVtkBinary, CleanBinaryWriteReadsBack) {
  HexMesh g = test::make_grid(2, 2, 1);
  g.points[4].x() += 0.1;
  g.locked.assign(g.nverts(), 0);
  g.locked[3] = 1;
  const std::string out = write_vtk(g, 1);
  ASSERT_NE(out.find("\nBINARY\n"), std::string::npos);
  const HexMesh back = read_vtk(out, "clean.vtk");
  EXPECT_EQ(back.points, g.points);
  EXPECT_EQ(back.hexes, g.hexes);
  EXPECT_EQ(back.locked, g.locked);
  EXPECT_EQ(write_vtk(back), out);
}

TEST(ReadVtkBinary, SwitchingVariantOfAVtkSourceIsRefused) {
  const HexMesh m = read_vtk(binary_grid(false, false), "grid.vtk");
  EXPECT_THROW(write_vtk(m, 0), Error);
}

TEST(ReadVtkBinary, EveryTruncationIsRefusedUnlessAtABlockBoundary) {
  for (bool v51 : {false, true}) {
    const std::string text = binary_grid(v51, false);
    for (std::size_t n = 0; n < text.size(); ++n) {
      const std::string e = error_of(text.substr(0, n));
      if (!e.empty()) {
        EXPECT_EQ(e.find('\n'), std::string::npos);
        EXPECT_EQ(e.rfind("bad.vtk:", 0), 0u) << e;
        continue;
      }
      // Accepted: the cut falls where a complete file may end, before the
      // data sections (only "\n" then a data keyword follows).
      std::size_t k = n;
      while (k < text.size() && text[k] == '\n') ++k;
      const std::string rest = text.substr(k, 10);
      EXPECT_TRUE(rest.rfind("POINT_DATA", 0) == 0 || rest.rfind("VECTORS", 0) == 0 ||
                  rest.rfind("CELL_DATA", 0) == 0 || k == text.size())
          << "cut at " << n << " accepted, before \"" << printable(text.substr(n, 12)) << "\"";
    }
  }
}

TEST(ReadVtkBinary, CorruptValuesNameTheirByte) {
  std::string text = binary_grid(false, false);
  const std::size_t types = text.find("CELL_TYPES 3\n") + 13;
  std::string bad = text;
  bad[types + 3] = 99;
  std::string e = error_of(bad);
  EXPECT_NE(e.find("bad.vtk:byte " + std::to_string(types) + ":"), std::string::npos) << e;
  EXPECT_NE(e.find("unknown VTK cell type 99"), std::string::npos) << e;
  bad = text;
  bad[text.find("CELLS 3 23\n") + 11 + 4 + 3] = 77;  // first point id of cell 0
  e = error_of(bad);
  EXPECT_NE(e.find("refers to point 77"), std::string::npos) << e;
  EXPECT_NE(e.find("bad.vtk:byte "), std::string::npos) << e;
  bad = text;
  const std::size_t x = text.find("double\n") + 7;
  bad[x] = '\x7f';  // exponent all ones, mantissa nonzero: a NaN
  bad[x + 1] = '\xf8';
  e = error_of(bad);
  EXPECT_NE(e.find("bad.vtk:byte " + std::to_string(x) + ": point 0 has a non-finite"), std::string::npos) << e;
  EXPECT_NE(error_of(replace_first(text, "POINTS 12 double", "POINTS 12 int")).find("float or double"),
            std::string::npos);
}

TEST(ReadVtkBinary, MeshioAndVtkFilesReadAndOursReadThere) {
  if (!test::have_python_module("meshio") || !test::have_python_module("vtk"))
    GTEST_SKIP() << "python3 with meshio and vtk not available";
  test::TempDir dir;
  // Theirs: the grid with a tet and a "fixed" array, binary, by both tools.
  std::string out;
  ASSERT_EQ(test::run_python(dir, "make", R"(
import meshio, numpy as np, vtk
pts = np.array([[x, y, z] for z in range(2) for y in range(2) for x in range(3)], float)
i = lambda x, y, z: x + 3 * y + 6 * z
hexes = [[i(x,0,0), i(x+1,0,0), i(x+1,1,0), i(x,1,0), i(x,0,1), i(x+1,0,1), i(x+1,1,1), i(x,1,1)] for x in range(2)]
fixed = np.zeros(12, np.int32); fixed[0] = 1; fixed[11] = 1
m = meshio.Mesh(pts, [("hexahedron", np.array(hexes)), ("tetra", np.array([[0, 1, 3, 6]]))], point_data={"fixed": fixed})
meshio.write("meshio.vtk", m, binary=True)
# VTK 9.1 cannot read meshio's "vtktypeint32" arrays: build its grid itself.
g = vtk.vtkUnstructuredGrid(); p = vtk.vtkPoints(); p.SetDataTypeToDouble()
for q in pts: p.InsertNextPoint(*q)
g.SetPoints(p)
for t, c in [(12, hexes[0]), (12, hexes[1]), (10, [0, 1, 3, 6])]:
    ids = vtk.vtkIdList()
    for v in c: ids.InsertNextId(v)
    g.InsertNextCell(t, ids)
a = vtk.vtkIntArray(); a.SetName("fixed")
for f in fixed: a.InsertNextValue(int(f))
g.GetPointData().AddArray(a)
w = vtk.vtkUnstructuredGridWriter(); w.SetInputData(g); w.SetFileTypeToBinary()
w.SetFileName("vtk51.vtk"); w.Write()
w.SetFileVersion(42); w.SetFileName("vtk42.vtk"); w.Write()
)", &out), 0) << out;
  const HexMesh g = test::make_grid(2, 1, 1);
  for (const char* name : {"meshio.vtk", "vtk51.vtk", "vtk42.vtk"}) {
    SCOPED_TRACE(name);
    const std::string bytes = test::read_text(dir.file(name));
    HexMesh m = read_vtk(bytes, name);
    EXPECT_EQ(m.points, g.points);
    EXPECT_EQ(m.hexes, g.hexes);
    EXPECT_EQ(m.locked, kLocked);
    EXPECT_EQ(write_vtk(m), bytes);
    m.points[4] = Eigen::Vector3d(1.25, 0.75, 0.125);
    test::write_text(dir.file(std::string("moved-") + name), write_vtk(m));
  }
  // Ours: a clean BINARY file and the moved copies, read by meshio and VTK.
  HexMesh c = test::make_grid(2, 1, 1);
  c.points[4] = Eigen::Vector3d(1.25, 0.75, 0.125);
  test::write_text(dir.file("clean.vtk"), write_vtk(c, 1));
  ASSERT_EQ(test::run_python(dir, "check", R"(
import meshio, vtk
# meshio 5.0 reads no VTK 5.1 binary file, and VTK 9.1 not meshio's arrays.
for name in ["clean.vtk", "moved-meshio.vtk", "moved-vtk42.vtk"]:
    m = meshio.read(name)
    assert list(m.points[4]) == [1.25, 0.75, 0.125], (name, m.points[4])
    assert m.cells_dict["hexahedron"].shape == (2, 8), name
for name in ["clean.vtk", "moved-vtk51.vtk", "moved-vtk42.vtk"]:
    r = vtk.vtkUnstructuredGridReader(); r.SetFileName(name); r.Update()
    g = r.GetOutput()
    assert g.GetPoint(4) == (1.25, 0.75, 0.125), (name, g.GetPoint(4))
    assert g.GetNumberOfCells() == (2 if name == "clean.vtk" else 3), name
print("ok")
)", &out), 0) << out;
}

}  // namespace
}  // namespace hexframe
