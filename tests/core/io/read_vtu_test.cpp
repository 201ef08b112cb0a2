// read_vtu / write_vtu: a handmade ascii file, every layout VTK 9 and meshio
// write (ascii, base64 inline, appended raw and base64, zlib or not, UInt32
// and UInt64 headers), lossless write-back, moved points read back by VTK
// and meshio, clean output, and malformed or truncated inputs.
#include "hexframe/io/read_vtu.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "hexframe/io/vtu_data.h"
#include "hexframe/io/write_vtu.h"
#include "hexframe/util/error.h"
#include "support/bad_input.h"
#include "support/damaged_text.h"
#include "support/mesh_builders.h"
#include "support/python_check.h"

namespace hexframe {
namespace {

// make_grid(2, 1, 1), a tet 0 1 3 6, Mesquite-style "fixed" flags, cell data,
// and the InformationKey VTK 9 puts after the Points values.
const std::string kGrid = R"(<?xml version="1.0"?>
<!-- written by hand -->
<VTKFile type="UnstructuredGrid" version="1.0" byte_order="LittleEndian" header_type="UInt64">
  <UnstructuredGrid>
    <Piece NumberOfPoints="12" NumberOfCells="3">
      <PointData>
        <DataArray type="Int32" Name="fixed" format="ascii">
          1 0 0 0 0 0 0 0 0 0 0 1
        </DataArray>
      </PointData>
      <CellData>
        <DataArray type="Float64" Name="gid" format="ascii">1 2 3</DataArray>
      </CellData>
      <Points>
        <DataArray type="Float64" Name="Points" NumberOfComponents="3" format="ascii">
          0 0 0 1 0 0 2 0 0
          0 1 0 1 1 0 2 1 0
          0 0 1 1 0 1 2 0 1
          0 1 1 1 1 1 2 1 1
          <InformationKey name="L2_NORM_RANGE" location="vtkDataArray" length="2">
            <Value index="0">0</Value>
          </InformationKey>
        </DataArray>
      </Points>
      <Cells>
        <DataArray type="Int64" Name="connectivity" format="ascii">
          0 1 4 3 6 7 10 9 1 2 5 4 7 8 11 10 0 1 3 6
        </DataArray>
        <DataArray type="Int64" Name="offsets" format="ascii">8 16 20</DataArray>
        <DataArray type="UInt8" Name="types" format="ascii">12 12 10</DataArray>
      </Cells>
    </Piece>
  </UnstructuredGrid>
</VTKFile>
)";

const std::vector<std::uint8_t> kLocked = {1, 1, 0, 1, 0, 0, 1, 0, 0, 0, 0, 1};

using test::replace_first;

std::string error_of(const std::string& text) {
  return test::error_message([&] { read_vtu(text, "bad.vtu"); });
}

void expect_grid(const HexMesh& m) {
  const HexMesh g = test::make_grid(2, 1, 1);
  EXPECT_EQ(m.points, g.points);
  EXPECT_EQ(m.hexes, g.hexes);
  EXPECT_EQ(m.locked, kLocked);
}

TEST(ReadVtu, ReadsAsciiWithDataBeforeAChildElement) {
  const HexMesh m = read_vtu(kGrid, "grid.vtu");
  expect_grid(m);
  EXPECT_EQ(m.source->format, Format::Vtu);
  const CoordSpan s = m.source->coord_spans[4];
  EXPECT_EQ(kGrid.substr(s.offset, s.length), "1 1 0");
}

TEST(ReadVtu, AsciiRoundTripAndMovedPoint) {
  HexMesh m = read_vtu(kGrid, "grid.vtu");
  EXPECT_EQ(write_vtu(m), kGrid);
  m.points[4] = Eigen::Vector3d(1.1, 0.9, 0.25);
  const std::string out = write_vtu(m);
  EXPECT_EQ(out, replace_first(kGrid, "0 1 0 1 1 0 2 1 0", "0 1 0 1.1000000000000001 0.90000000000000002 0.25 2 1 0"));
  EXPECT_EQ(read_vtu(out, "out.vtu").points[4], m.points[4]);
}

TEST(ReadVtu, CleanWritesReadBackInBothVariants) {
  HexMesh g = test::make_grid(2, 2, 1);
  g.points[4].x() += 0.1;
  g.locked.assign(g.nverts(), 0);
  g.locked[2] = 1;
  for (int binary : {0, 1}) {
    const std::string out = write_vtu(g, binary);
    const HexMesh back = read_vtu(out, "clean.vtu");
    EXPECT_EQ(back.points, g.points);
    EXPECT_EQ(back.hexes, g.hexes);
    EXPECT_EQ(back.locked, g.locked);
    EXPECT_EQ(write_vtu(back), out);
    EXPECT_THROW(write_vtu(back, 1 - binary), Error);
  }
}

TEST(ReadVtu, Base64DecodesSplitAndJointStreams) {
  std::string out;
  ASSERT_TRUE(base64_decode(base64_encode("ab") + base64_encode("cdefg"), &out));
  EXPECT_EQ(out, "abcdefg");
  ASSERT_TRUE(base64_decode(" " + base64_encode("abcdefg") + "\n", &out));
  EXPECT_EQ(out, "abcdefg");
  EXPECT_FALSE(base64_decode("YWJj*A==", &out));
  EXPECT_FALSE(base64_decode("YWJjZA=", &out));
}

TEST(ReadVtu, EveryTruncationIsRefused) {
  HexMesh g = test::make_grid(2, 1, 1);
  g.locked.assign(g.nverts(), 0);
  g.locked[0] = 1;
  for (const std::string& text : {kGrid, write_vtu(g, 1)}) {
    // Past </VTKFile> only the final line end can go.
    const std::size_t last = text.rfind("</VTKFile>") + 10;
    for (std::size_t n = 0; n < last; ++n) {
      const std::string e = error_of(text.substr(0, n));
      ASSERT_NE(e, "") << "cut at " << n << " accepted";
      EXPECT_EQ(e.rfind("bad.vtu:", 0), 0u) << e;
      EXPECT_EQ(e.find('\n'), std::string::npos) << e;
    }
    EXPECT_EQ(error_of(text.substr(0, last)), "");
  }
}

TEST(ReadVtu, MalformedInputsNameTheLine) {
  auto expect = [](const std::string& text, const std::string& place, const std::string& cause) {
    test::expect_message(error_of(text), place, cause);
  };
  expect(replace_first(kGrid, "UnstructuredGrid\" version", "PolyData\" version"), "bad.vtu:line 3:", "only UnstructuredGrid");
  expect(replace_first(kGrid, "10 0 1 3 6", "10 0 1 3 66"), "bad.vtu:line 26:", "refers to point 66");
  expect(replace_first(kGrid, "12 12 10", "12 12 99"), "bad.vtu:line 30:", "unknown VTK cell type 99");
  expect(replace_first(kGrid, "8 16 20", "8 17 20"), "bad.vtu:line 30:", "type 12, which needs 8 points");
  expect(replace_first(kGrid, "2 1 1\n", "2 1 x\n"), "bad.vtu:line 19:", "expected a number");
  expect(replace_first(kGrid, "2 1 1\n", "2 1 nan\n"), "bad.vtu:line 19:", "not finite");
  expect(replace_first(kGrid, "2 1 1\n", "2 1\n"), "bad.vtu:line", "holds 35 values, 36 expected");
  expect(replace_first(kGrid, "</Cells>", "</Cell>"), "bad.vtu:line 31:", "does not close <Cells>");
  expect(replace_first(kGrid, "NumberOfCells=\"3\"", "NumberOfCells=\"x\""), "bad.vtu:line 5:", "not a count");
  expect(replace_first(kGrid, "<Piece", "<Piece NumberOfPoints=\"1\" NumberOfCells=\"0\"/>\n<Piece"), "bad.vtu:line 6:",
         "more than one <Piece>");
  expect(replace_first(kGrid, "header_type=\"UInt64\"", "compressor=\"vtkLZ4DataCompressor\""), "bad.vtu:line 3:",
         "only vtkZLibDataCompressor");
  expect(replace_first(kGrid, "format=\"ascii\">\n          0 0 0", "format=\"binary\">\n          0 0 0"), "bad.vtu:line 15:",
         "DataArray \"Points\"");
  expect(replace_first(kGrid, "format=\"ascii\">\n          0 0 0", "format=\"appended\" offset=\"0\">\n          0 0 0"),
         "bad.vtu:line 15:", "no <AppendedData>");
}

// The layouts other tools write, made by /usr/bin/python3 (VTK 9, meshio).
const char* kMakeVariants = R"(
import vtk, meshio, numpy as np
pts = np.array([[x, y, z] for z in range(2) for y in range(2) for x in range(3)], float)
i = lambda x, y, z: x + 3 * y + 6 * z
hexes = [[i(x,0,0), i(x+1,0,0), i(x+1,1,0), i(x,1,0), i(x,0,1), i(x+1,0,1), i(x+1,1,1), i(x,1,1)] for x in range(2)]
fixed = np.zeros(12, np.int32); fixed[0] = 1; fixed[11] = 1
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
t = vtk.vtkDoubleArray(); t.SetName("temp")
for k in range(12): t.InsertNextValue(k * 0.5)
g.GetPointData().AddArray(t)
c = vtk.vtkDoubleArray(); c.SetName("gid")
for f in [1, 2, 3]: c.InsertNextValue(f)
g.GetCellData().AddArray(c)
w = vtk.vtkXMLUnstructuredGridWriter(); w.SetInputData(g)
for name, mode, comp, hdr, enc in [("ascii", 0, 0, 32, 0), ("b64", 1, 0, 32, 0), ("b64z", 1, 1, 64, 0),
                                   ("b64z32", 1, 1, 32, 0), ("raw", 2, 0, 64, 0), ("rawz", 2, 1, 32, 0),
                                   ("rawz64", 2, 1, 64, 0), ("app64", 2, 0, 32, 1), ("app64z", 2, 1, 64, 1)]:
    w.SetFileName("vtk_%s.vtu" % name)
    [w.SetDataModeToAscii, w.SetDataModeToBinary, w.SetDataModeToAppended][mode]()
    w.SetEncodeAppendedData(enc)
    w.SetCompressorTypeToZLib() if comp else w.SetCompressorTypeToNone()
    w.SetHeaderTypeToUInt64() if hdr == 64 else w.SetHeaderTypeToUInt32()
    w.Write()
m = meshio.Mesh(pts, [("hexahedron", np.array(hexes)), ("tetra", np.array([[0, 1, 3, 6]]))],
                point_data={"fixed": fixed, "temp": np.arange(12) * 0.5},
                cell_data={"gid": [np.array([1.0, 2.0]), np.array([3.0])]})
meshio.vtu.write("meshio_ascii.vtu", m, binary=False)
meshio.vtu.write("meshio_b64.vtu", m, binary=True, compression=None)
meshio.vtu.write("meshio_b64z.vtu", m, binary=True, compression="zlib")
# Float32 points, big-endian.
p32 = vtk.vtkPoints(); p32.SetDataTypeToFloat()
for q in pts: p32.InsertNextPoint(*q)
g.SetPoints(p32)
w.SetByteOrderToBigEndian()
for name, mode, comp in [("f32raw", 2, 0), ("f32rawz", 2, 1)]:
    w.SetFileName("vtk_%s.vtu" % name)
    [w.SetDataModeToAscii, w.SetDataModeToBinary, w.SetDataModeToAppended][mode]()
    w.SetEncodeAppendedData(0)
    w.SetCompressorTypeToZLib() if comp else w.SetCompressorTypeToNone()
    w.Write()
)";

const char* kVariants[] = {"vtk_ascii", "vtk_b64", "vtk_b64z", "vtk_b64z32", "vtk_raw", "vtk_rawz", "vtk_rawz64",
                           "vtk_app64", "vtk_app64z", "meshio_ascii", "meshio_b64", "meshio_b64z", "vtk_f32raw",
                           "vtk_f32rawz"};

TEST(ReadVtu, EveryLayoutOfVtkAndMeshioReadsWritesBackAndMovesLosslessly) {
  if (!test::have_python_module("vtk") || !test::have_python_module("meshio"))
    GTEST_SKIP() << "python3 with vtk and meshio not available";
  if (!vtu_have_zlib()) GTEST_SKIP() << "built without zlib";
  test::TempDir dir;
  std::string out;
  ASSERT_EQ(test::run_python(dir, "make", kMakeVariants, &out), 0) << out;
  const Eigen::Vector3d moved(1.25, 0.75, 0.125);  // exact in float too
  for (const std::string name : kVariants) {
    SCOPED_TRACE(name);
    const std::string bytes = test::read_text(dir.file(name + ".vtu"));
    HexMesh m = read_vtu(bytes, name + ".vtu");
    expect_grid(m);
    EXPECT_EQ(write_vtu(m), bytes);
    m.points[4] = moved;
    const std::string w = write_vtu(m);
    test::write_text(dir.file("moved_" + name + ".vtu"), w);
    const HexMesh back = read_vtu(w, "moved.vtu");
    EXPECT_EQ(back.points[4], moved);
    for (int v = 0; v < 12; ++v)
      if (v != 4) {
        EXPECT_EQ(back.points[v], m.source->points[v]) << v;
      }
    EXPECT_EQ(back.locked, kLocked);
    // Raw uncompressed: only the moved point's bytes differ.
    if (name == "vtk_raw" || name == "vtk_f32raw") {
      ASSERT_EQ(w.size(), bytes.size());
      const CoordSpan s = m.source->coord_spans[4];
      for (std::size_t i = 0; i < w.size(); ++i)
        if (i < s.offset || i >= s.offset + s.length) {
          ASSERT_EQ(w[i], bytes[i]) << i;
        }
    }
  }
  // The moved files, read by VTK and meshio: the point moved, every other
  // array unchanged (the appended offsets after a re-encoded block shifted).
  std::string names;
  for (const std::string name : kVariants) names += "\"" + name + "\",";
  ASSERT_EQ(test::run_python(dir, "check", "names = [" + names + R"(]
import vtk, meshio
for n in names:
    r = vtk.vtkXMLUnstructuredGridReader(); r.SetFileName("moved_" + n + ".vtu"); r.Update()
    g = r.GetOutput()
    assert g.GetNumberOfPoints() == 12 and g.GetNumberOfCells() == 3, n
    assert g.GetPoint(4) == (1.25, 0.75, 0.125), (n, g.GetPoint(4))
    assert g.GetPoint(5) == (2.0, 1.0, 0.0), (n, g.GetPoint(5))
    assert [g.GetCellType(c) for c in range(3)] == [12, 12, 10], n
    t = g.GetPointData().GetArray("temp")
    assert [t.GetValue(k) for k in range(12)] == [k * 0.5 for k in range(12)], n
    f = g.GetPointData().GetArray("fixed")
    assert [f.GetValue(k) for k in range(12)] == [1] + [0] * 10 + [1], n
    c = g.GetCellData().GetArray("gid")
    assert [c.GetValue(k) for k in range(3)] == [1.0, 2.0, 3.0], n
    # meshio 5.0 reads neither of these two as VTK wrote them.
    if n not in ("vtk_raw", "vtk_f32rawz"):
        m = meshio.read("moved_" + n + ".vtu")
        assert list(m.points[4]) == [1.25, 0.75, 0.125], n
print("ok")
)", &out), 0) << out;
  // Ours, clean, in both variants, read by both.
  HexMesh c = test::make_grid(2, 1, 1);
  c.points[4] = moved;
  test::write_text(dir.file("clean_b.vtu"), write_vtu(c, 1));
  test::write_text(dir.file("clean_a.vtu"), write_vtu(c, 0));
  ASSERT_EQ(test::run_python(dir, "clean", R"(
import vtk, meshio
for n in ["clean_a.vtu", "clean_b.vtu"]:
    r = vtk.vtkXMLUnstructuredGridReader(); r.SetFileName(n); r.Update()
    g = r.GetOutput()
    assert g.GetNumberOfCells() == 2 and g.GetPoint(4) == (1.25, 0.75, 0.125), n
    m = meshio.read(n)
    assert m.cells_dict["hexahedron"].shape == (2, 8), n
print("ok")
)", &out), 0) << out;
}

TEST(ReadVtu, CorruptCompressedAndAppendedBlocksAreRefused) {
  if (!test::have_python_module("vtk")) GTEST_SKIP() << "python3 with vtk not available";
  test::TempDir dir;
  std::string out;
  ASSERT_EQ(test::run_python(dir, "make", kMakeVariants, &out), 0) << out;
  for (const std::string name : {"vtk_rawz", "vtk_raw", "vtk_b64z", "vtk_app64z", "meshio_b64z"}) {
    SCOPED_TRACE(name);
    const std::string bytes = test::read_text(dir.file(name + ".vtu"));
    // Cut anywhere before </VTKFile>: refused.
    const std::size_t last = bytes.rfind("</VTKFile>") + 10;
    for (std::size_t n = 0; n < last; n += 7) ASSERT_NE(error_of(bytes.substr(0, n)), "") << "cut at " << n;
    // One byte flipped in each appended or base64 block: an error or a mesh,
    // never a crash (zlib's checksum catches most).
    for (std::size_t i = bytes.find("_") + 1; i < last; i += 11) {
      std::string bad = bytes;
      bad[i] = static_cast<char>(bad[i] ^ 0x5a);
      error_of(bad);
    }
  }
}

TEST(ReadVtu, EveryDamageGivesAnErrorOrAMesh) {
  test::expect_damage_gives_error_or_mesh(kGrid, [](const std::string& text, const std::string& name) {
    return read_vtu(text, name);
  });
}

}  // namespace
}  // namespace hexframe
