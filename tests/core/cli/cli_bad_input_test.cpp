// The bad-input corpus, through the hexframe binary (HEXFRAME_CLI).
//
// Every refused input must give exit 2 and exactly one line naming the file
// and, for a content error, the place ("line N", "byte N", or the hex /
// vertex / face the validation names), create no output file and leave no
// temporary behind, for `quality`, `optimize` and `convert` alike. Valid but
// awkward meshes (unreferenced or coincident nodes, degenerate or inverted
// hexes) must give exit 0 or 3 with an output no worse than the input and no
// NaN anywhere. Sources: Gmsh's box (MSH 4.1 / 2.2, ASCII / binary) and
// `hexframe convert` of it (.mesh, .vtk ASCII and BINARY, .vtu base64 and
// ascii, .inp, and .exo in a build with libexodusii), cut and edited here;
// small meshes written as MEDIT text. Each suite prints its case count ("corpus: N cases").
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <regex>
#include <string>
#include <tuple>
#include <vector>

#include "cli_support.h"
#include "hexframe/io/read_exodus.h"

namespace fs = std::filesystem;
using namespace hexframe::test;

namespace {

#if defined(__SANITIZE_ADDRESS__)
#define HEXFRAME_TEST_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define HEXFRAME_TEST_ASAN 1
#endif
#endif

// A run that must not allocate much: under ASan any single allocation above
// 256 MB aborts (a failure, not exit 2); otherwise the address space is capped
// at 1 GB and the message must not be the out-of-memory one.
std::string memory_cap() {
#ifdef HEXFRAME_TEST_ASAN
  return "ASAN_OPTIONS=max_allocation_size_mb=256:allocator_may_return_null=0:detect_leaks=0 ";
#else
  return "ulimit -v 1048576; ";
#endif
}

class BadInput : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new TempDir;
    have_box_ = have_gmsh() && make_gmsh_box(*dir_);
    if (have_box_) {
      have_box_ = cli("convert " + quoted(dir_->file("box41.msh")) + " " + quoted(dir_->file("box.mesh"))).code == 0 &&
                  cli("convert " + quoted(dir_->file("box41.msh")) + " " + quoted(dir_->file("box.vtk"))).code == 0;
      for (const char* out : {"boxb.vtk --binary", "box.vtu", "boxa.vtu --ascii", "box.inp"})
        have_box_ = have_box_ && cli("convert " + quoted(dir_->file("box41.msh")) + " " + dir_->file(out)).code == 0;
      if (hexframe::have_exodus())
        have_box_ = have_box_ && cli("convert " + quoted(dir_->file("box41.msh")) + " " +
                                     quoted(dir_->file("box.exo")) + " --drop-unsupported")
                                         .code == 0;
    }
  }
  static void TearDownTestSuite() {
    std::cout << "[corpus] " << cases_ << " bad-input cases, each handled\n";
    delete dir_;
    dir_ = nullptr;
  }
  void SetUp() override {
    if (!have_box_ && needs_box()) GTEST_SKIP() << "gmsh command line not available";
  }
  virtual bool needs_box() const { return true; }

  static std::string source(const std::string& name) { return read_text(dir_->file(name)); }

  // Writes `bytes` to a fresh file `name` and expects every command to refuse it.
  static void expect_refused_bytes(const std::string& name, const std::string& bytes, bool place = true,
                                   bool capped = false) {
    write_text(dir_->file(name), bytes);
    expect_refused(dir_->file(name), place, capped);
  }

  // `quality_run`: the result of `quality PATH` when the caller ran it
  // already; then `convert` is not tried either (the truncation sweep).
  static void expect_refused(const std::string& path, bool place = true, bool capped = false,
                             const std::string& must_mention = "", const CliResult* quality_run = nullptr) {
    ++cases_;
    SCOPED_TRACE(path);
    const std::string prefix = capped ? memory_cap() : "";
    const CliResult q = quality_run ? *quality_run : cli("quality " + quoted(path), prefix);
    EXPECT_EQ(q.code, 2) << q.output;
    expect_one_line(q.output, path, place, must_mention);
    const std::string out = dir_->file("out-" + std::to_string(cases_) + ".mesh");
    const CliResult o = cli("optimize --quiet " + quoted(path) + " -o " + quoted(out), prefix);
    EXPECT_EQ(o.code, 2) << o.output;
    expect_one_line(o.output, path, place, must_mention);
    EXPECT_FALSE(fs::exists(out)) << "optimize wrote " << out;
    if (!quality_run) {
      const std::string conv = dir_->file("conv-" + std::to_string(cases_) + ".vtk");
      const CliResult c = cli("convert " + quoted(path) + " " + quoted(conv), prefix);
      EXPECT_EQ(c.code, 2) << c.output;
      EXPECT_FALSE(fs::exists(conv)) << "convert wrote " << conv;
    }
    EXPECT_TRUE(temp_files(dir_->path()).empty());
  }

  static void expect_one_line(const std::string& output, const std::string& path, bool place,
                              const std::string& must_mention) {
    ASSERT_FALSE(output.empty());
    EXPECT_EQ(output.back(), '\n') << output;
    EXPECT_EQ(output.find('\n'), output.size() - 1) << "more than one line:\n" << output;
    EXPECT_NE(output.find(path), std::string::npos) << "does not name the file: " << output;
    EXPECT_EQ(output.find("out of memory"), std::string::npos) << output;
    if (place) {
      static const std::regex where(R"((line|byte|hex|hexes|vertex|element|face) \(?[0-9]+)");
      EXPECT_TRUE(std::regex_search(output, where)) << "no place in: " << output;
    }
    if (!must_mention.empty()) {
      EXPECT_NE(output.find(must_mention), std::string::npos) << output;
    }
  }

  static std::string replaced(std::string s, const std::string& from, const std::string& to,
                              std::size_t start = 0) {
    const auto at = s.find(from, start);
    EXPECT_NE(at, std::string::npos) << "no '" << from << "' to replace";
    if (at != std::string::npos) s.replace(at, from.size(), to);
    return s;
  }

  static TempDir* dir_;
  static bool have_box_;
  static int cases_;
};

TempDir* BadInput::dir_ = nullptr;
bool BadInput::have_box_ = false;
int BadInput::cases_ = 0;

// Cut every source at 40 offsets: each cut is refused, or (a cut in trailing
// non-hex data only) reads to the same hexes and vertices as the whole file.
TEST_F(BadInput, TruncatedAtFortyOffsets) {
  std::vector<std::string> names = {"box41.msh", "box41b.msh", "box22.msh", "box22b.msh", "box.mesh",
                                    "box.vtk",   "boxb.vtk",   "box.vtu",   "boxa.vtu",   "box.inp"};
  if (hexframe::have_exodus()) names.push_back("box.exo");
  for (const std::string& name : names) {
    const std::string whole = source(name);
    const Quality full = quality(dir_->file(name));
    ASSERT_EQ(full.code, 0) << full.json;
    ASSERT_GT(full.hexes, 0);
    const std::string ext = name.substr(name.find('.'));
    int refused = 0;
    for (int i = 0; i < 40; ++i) {
      const std::size_t cut = i * whole.size() / 40;  // 0 = the empty file
      const std::string path = dir_->file("cut-" + std::to_string(cut) + "-" + name);
      write_text(path, whole.substr(0, cut));
      const CliResult q = cli("quality --json " + quoted(path));
      if (ext == ".inp" && cut > 0 && whole[cut - 1] == '\n') {
        // Abaqus has no counts and no end marker: a cut at a line end reads
        // as a shorter deck (a cut inside a line is refused), or, cut before
        // the first hex, is refused by read_mesh's no-hexahedra rule, which
        // names the file but no place (there is none to name).
        if (q.code == 0) {
          ++cases_;
          continue;
        }
        if (q.output.find("no hexahedra in") != std::string::npos) {
          ++refused;
          expect_refused(path, false, false, "no hexahedra in " + path, &q);
          continue;
        }
      }
      if (q.code == 0) {
        // accepted: must have lost nothing that matters
        EXPECT_EQ(json_number(q.output, "hexes"), full.hexes) << path;
        EXPECT_EQ(json_number(q.output, "vertices"), json_number(full.json, "vertices")) << path;
        ++cases_;
        continue;
      }
      ++refused;
      expect_refused(path, cut > 0, false, "", &q);
    }
    // cuts inside the node or hex data can never read
    EXPECT_GE(refused, 30) << name;
  }
}

// The formats added with issue 19: binary legacy VTK, VTU, Abaqus.
TEST_F(BadInput, NewFormatsHugeCountsWordsAndNonFiniteValues) {
  const std::string e15 = "1000000000000000";  // 10^15
  const std::string vtkb = source("boxb.vtk");
  expect_refused_bytes("huge-points-b.vtk", replaced(vtkb, "POINTS 27 ", "POINTS " + e15 + " "), true, true);
  // the box's 8 hexes and its 4 boundary quads (the VTK writer carries quads)
  const std::string ncells = std::to_string(8 + 4), nsize = std::to_string(8 * 9 + 4 * 5);
  expect_refused_bytes("huge-cells-b.vtk", replaced(vtkb, "CELLS " + ncells + " " + nsize, "CELLS " + e15 + " " + nsize),
                       true, true);
  expect_refused_bytes("huge-cellsize-b.vtk",
                       replaced(vtkb, "CELLS " + ncells + " " + nsize, "CELLS " + ncells + " " + e15), true, true);
  expect_refused_bytes("word-count-b.vtk", replaced(vtkb, "POINTS 27 ", "POINTS abc "));
  std::string nan = vtkb;
  const std::size_t x = vtkb.find("double\n") + 7;
  nan[x] = '\x7f';
  nan[x + 1] = '\xf8';
  expect_refused_bytes("nan-b.vtk", nan);
  for (const std::string name : {"box.vtu", "boxa.vtu"}) {
    const std::string vtu = source(name);
    expect_refused_bytes("huge-points-" + name, replaced(vtu, "NumberOfPoints=\"27\"", "NumberOfPoints=\"" + e15 + "\""),
                         true, true);
    expect_refused_bytes("huge-cells-" + name, replaced(vtu, "NumberOfCells=\"" + ncells + "\"", "NumberOfCells=\"" + e15 + "\""),
                         true, true);
    expect_refused_bytes("word-count-" + name, replaced(vtu, "NumberOfPoints=\"27\"", "NumberOfPoints=\"abc\""));
    expect_refused_bytes("unclosed-" + name, replaced(vtu, "</Cells>", "</Cellz>"));
    expect_refused_bytes("polydata-" + name, replaced(vtu, "UnstructuredGrid\" version", "PolyData\" version"));
  }
  const std::string vtua = source("boxa.vtu");
  expect_refused_bytes("word-coord.vtu", replaced(vtua, "          0 0 0\n", "          0 0 zz\n"));
  expect_refused_bytes("nan-coord.vtu", replaced(vtua, "          0 0 0\n", "          0 0 nan\n"));
  const std::string vtub = source("box.vtu");
  expect_refused_bytes("bad-base64.vtu", replaced(vtub, "format=\"binary\">\n          ", "format=\"binary\">\n          *"));
  const std::string inp = source("box.inp");
  expect_refused_bytes("word-coord.inp", replaced(inp, "\n1, 0, 0, 0\n", "\n1, 0, 0, zz\n"));
  expect_refused_bytes("nan-coord.inp", replaced(inp, "\n1, 0, 0, 0\n", "\n1, 0, 0, nan\n"));
  expect_refused_bytes("inf-coord.inp", replaced(inp, "\n1, 0, 0, 0\n", "\n1, 0, 0, 1e999\n"));
  expect_refused_bytes("huge-id.inp", replaced(inp, "\n1, 0, 0, 0\n", "\n" + e15 + ", 0, 0, 0\n"));
  expect_refused_bytes("unknown-node.inp", replaced(inp, "\n1, 1, ", "\n1, 99, "));
  expect_refused_bytes("huge-generate.inp", inp + "*NSET, NSET=FIXED, GENERATE\n1, " + e15 + ", 1\n", true, true);
}

TEST_F(BadInput, HugeDeclaredCountsAreRefusedBeforeAllocating) {
  const std::string e15 = "1000000000000000";  // 10^15
  const std::string m41 = source("box41.msh");
  const std::size_t nodes41 = m41.find("$Nodes\n") + 7;
  const std::string nodes_line = m41.substr(nodes41, m41.find('\n', nodes41) - nodes41);  // "1 27 1 27"
  expect_refused_bytes("huge-nodes41.msh", replaced(m41, nodes_line, "1 " + e15 + " 1 " + e15, nodes41),
                       true, true);
  expect_refused_bytes("huge-blocks41.msh", replaced(m41, nodes_line, e15 + " 27 1 27", nodes41), true, true);
  const std::size_t el41 = m41.find("$Elements\n") + 10;
  const std::string el_line = m41.substr(el41, m41.find('\n', el41) - el41);
  expect_refused_bytes("huge-elements41.msh", replaced(m41, el_line, "1 " + e15 + " 1 " + e15, el41), true, true);
  // larger than the file but small enough to allocate: still refused
  expect_refused_bytes("big-nodes41.msh", replaced(m41, nodes_line, "1 5000000 1 5000000", nodes41), true, true);

  const std::string m22 = source("box22.msh");
  expect_refused_bytes("huge-nodes22.msh", replaced(m22, "$Nodes\n27\n", "$Nodes\n" + e15 + "\n"), true, true);
  expect_refused_bytes("huge-elements22.msh", replaced(m22, "$Elements\n", "$Elements\n" + e15 + "0"), true,
                       true);
  expect_refused_bytes("overflow-nodes22.msh", replaced(m22, "$Nodes\n27\n", "$Nodes\n99999999999999999999999\n"),
                       true, true);
  expect_refused_bytes("negative-nodes22.msh", replaced(m22, "$Nodes\n27\n", "$Nodes\n-27\n"), true, true);

  // binary 4.1: the node count (second size_t after "$Nodes\n")
  std::string b41 = source("box41b.msh");
  const std::size_t bn = b41.find("$Nodes\n") + 7;
  const std::uint64_t huge = 1000000000000000ull;
  std::string hb = b41;
  std::memcpy(&hb[bn + 8], &huge, 8);
  expect_refused_bytes("huge-nodes41b.msh", hb, true, true);
  std::string hblk = b41;
  std::memcpy(&hblk[bn], &huge, 8);
  expect_refused_bytes("huge-blocks41b.msh", hblk, true, true);
  std::string he = b41;
  std::memcpy(&he[b41.find("$Elements\n") + 10 + 8], &huge, 8);
  expect_refused_bytes("huge-elements41b.msh", he, true, true);

  const std::string mesh = source("box.mesh");
  expect_refused_bytes("huge-vertices.mesh", replaced(mesh, "Vertices\n27\n", "Vertices\n" + e15 + "\n"), true,
                       true);
  expect_refused_bytes("huge-hexes.mesh", replaced(mesh, "Hexahedra\n8\n", "Hexahedra\n" + e15 + "\n"), true,
                       true);
  expect_refused_bytes("big-vertices.mesh", replaced(mesh, "Vertices\n27\n", "Vertices\n5000000\n"), true, true);
  const std::string vtk = source("box.vtk");
  expect_refused_bytes("huge-points.vtk", replaced(vtk, "POINTS 27 ", "POINTS " + e15 + " "), true, true);
  // the box's 8 hexes and its 4 boundary quads (the VTK writer carries quads)
  const std::string ncells = std::to_string(8 + 4), nsize = std::to_string(8 * 9 + 4 * 5);
  expect_refused_bytes("huge-cells.vtk", replaced(vtk, "CELLS " + ncells + " " + nsize, "CELLS " + e15 + " " + nsize),
                       true, true);
  expect_refused_bytes("huge-cellsize.vtk", replaced(vtk, "CELLS " + ncells + " " + nsize, "CELLS " + ncells + " " + e15),
                       true, true);
  expect_refused_bytes("huge-types.vtk", replaced(vtk, "CELL_TYPES " + ncells, "CELL_TYPES " + e15), true, true);
}

TEST_F(BadInput, NonNumericFields) {
  const std::string m41 = source("box41.msh");
  const std::size_t n41 = m41.find("$Nodes\n");
  expect_refused_bytes("word-coord41.msh", replaced(m41, "\n0 0 0\n", "\n0 zero 0\n", n41));
  expect_refused_bytes("word-count41.msh", replaced(m41, "$Nodes\n", "$Nodes\nx"));
  expect_refused_bytes("word-tag41.msh", replaced(m41, "\n1\n", "\n1o\n", n41));
  expect_refused_bytes("half-number41.msh", replaced(m41, "\n0 0 0\n", "\n0 0.5.5 0\n", n41));
  const std::string m22 = source("box22.msh");
  expect_refused_bytes("word-coord22.msh", replaced(m22, "\n1 0 0 0\n", "\n1 0 O 0\n"));
  expect_refused_bytes("word-version.msh", replaced(m22, "2.2 0 8", "two 0 8"));
  const std::string mesh = source("box.mesh");
  expect_refused_bytes("word-coord.mesh", replaced(mesh, "\n0 0 0 0\n", "\n0 0 abc 0\n"));
  expect_refused_bytes("word-count.mesh", replaced(mesh, "Vertices\n27\n", "Vertices\ntwenty\n"));
  expect_refused_bytes("word-index.mesh", replaced(mesh, "Hexahedra\n8\n1 ", "Hexahedra\n8\n#1 "));
  const std::string vtk = source("box.vtk");
  expect_refused_bytes("word-coord.vtk", replaced(vtk, "\n0 0 0\n", "\n0 0 zz\n"));
  expect_refused_bytes("word-count.vtk", replaced(vtk, "POINTS 27 ", "POINTS abc "));
  expect_refused_bytes("word-type.vtk", replaced(vtk, "CELL_TYPES 12\n12", "CELL_TYPES 12\nhex"));
}

TEST_F(BadInput, NanAndInfCoordinates) {
  const std::string m41 = source("box41.msh");
  const std::size_t n41 = m41.find("$Nodes\n");
  for (const std::string bad : {"nan", "NaN", "inf", "-Inf", "1e999", "-nan"}) {
    expect_refused_bytes("nonfinite-" + bad + "41.msh", replaced(m41, "\n0 0 0\n", "\n0 " + bad + " 0\n", n41));
    expect_refused_bytes("nonfinite-" + bad + "22.msh",
                         replaced(source("box22.msh"), "\n1 0 0 0\n", "\n1 0 " + bad + " 0\n"));
    expect_refused_bytes("nonfinite-" + bad + ".mesh",
                         replaced(source("box.mesh"), "\n0 0 0 0\n", "\n0 " + bad + " 0 0\n"));
    expect_refused_bytes("nonfinite-" + bad + ".vtk", replaced(source("box.vtk"), "\n0 0 0\n", "\n" + bad + " 0 0\n"));
  }
  // binary: the first coordinate equal to 1.0 becomes NaN / +Inf
  for (const double bad : {std::nan(""), HUGE_VAL}) {
    for (const std::string name : {"box41b.msh", "box22b.msh"}) {
      std::string b = source(name);
      const double one = 1.0;
      const std::size_t at = b.find(std::string(reinterpret_cast<const char*>(&one), 8), b.find("$Nodes\n"));
      ASSERT_NE(at, std::string::npos);
      std::memcpy(&b[at], &bad, 8);
      expect_refused_bytes("nonfinite-" + std::to_string(std::isnan(bad)) + "-" + name, b);
    }
  }
}

TEST_F(BadInput, WrongEndiannessAndSizeTWidth) {
  for (const std::string name : {"box41b.msh", "box22b.msh"}) {
    const std::string b = source(name);
    const std::size_t marker = b.find(" 1 8\n") + 5;
    // the marker says big-endian, the data is little-endian
    std::string swapped = b;
    const char be[4] = {0, 0, 0, 1};
    std::memcpy(&swapped[marker], be, 4);
    expect_refused_bytes("big-endian-claim-" + name, swapped);
    // a marker that is neither
    std::string garbage = b;
    garbage[marker] = 7;
    expect_refused_bytes("bad-marker-" + name, garbage);
    // a declared data size (size_t width) of 4
    expect_refused_bytes("sizet4-" + name, replaced(b, " 1 8\n", " 1 4\n"));
  }
  // 4.1 data written with 4-byte counts although the header says 8: the
  // $Nodes header's four size_t as uint32
  const std::string b = source("box41b.msh");
  const std::size_t bn = b.find("$Nodes\n") + 7;
  std::string narrow = b.substr(0, bn);
  for (int i = 0; i < 4; ++i) narrow += b.substr(bn + 8 * i, 4);
  narrow += b.substr(bn + 32);
  expect_refused_bytes("sizet32-data.msh", narrow);
  // and the whole file byte-swapped word by word is not a mesh either
  std::string flipped = b;
  for (std::size_t i = b.find("$Nodes\n") + 7; i + 8 <= b.rfind("$EndNodes"); i += 8)
    std::reverse(flipped.begin() + i, flipped.begin() + i + 8);
  expect_refused_bytes("flipped-nodes.msh", flipped);
}

class BadInputHandmade : public BadInput {
  bool needs_box() const override { return false; }
};

TEST_F(BadInputHandmade, EmptyFilesDirectoriesMissingFiles) {
  for (const std::string ext : {".msh", ".mesh", ".vtk", ".vtu", ".inp", ".exo"}) {
    expect_refused_bytes("empty" + ext, "", false);
    expect_refused_bytes("blank" + ext, "\n\n   \n", false);
    fs::create_directory(dir_->file("folder" + ext));
    expect_refused(dir_->file("folder" + ext), false, false, "directory");
    expect_refused(dir_->file("missing" + ext), false, false, "cannot open");
  }
  // The message lists every extension there is a reader for.
  write_text(dir_->file("unknown.stl"), "solid x\nendsolid x\n");
  expect_refused(dir_->file("unknown.stl"), false, false, "(expected .msh, .mesh, .vtk, .vtu, .inp, .exo or .e)");
  expect_refused_bytes("noext", "MeshVersionFormatted 2\n", false);
  // a MEDIT text in a .msh, a .msh in a .vtk
  expect_refused_bytes("medit-in.msh", medit(grid(1).pts, grid(1).hexes));
  expect_refused_bytes("random-bytes.msh", std::string("\x01\xff\x00\x7f$Nodes\x00\x13", 10));
}

TEST_F(BadInputHandmade, StructurallyInvalidMeshes) {
  const Grid g = grid(1);
  // no hexes at all: a MEDIT file without a Hexahedra section
  expect_refused_bytes("tets-only.mesh",
                       "MeshVersionFormatted 2\nDimension 3\nVertices\n4\n0 0 0 0\n1 0 0 0\n0 1 0 0\n0 0 1 0\n"
                       "Tetrahedra\n1\n1 2 3 4 0\nEnd\n", false);
  // a valid file with no 8-node hex: refused by every command, one rule
  for (const auto& [name, text] : std::vector<std::pair<std::string, std::string>>{
           {"zero-hexes.mesh", medit(g.pts, {})},
           {"tets-only.msh", "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$Nodes\n4\n1 0 0 0\n2 1 0 0\n3 0 1 0\n"
                             "4 0 0 1\n$EndNodes\n$Elements\n1\n1 4 2 0 1 1 2 3 4\n$EndElements\n"},
           {"zero-hexes.msh", "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$Nodes\n1\n1 0 0 0\n$EndNodes\n"
                              "$Elements\n0\n$EndElements\n"},
           {"zero-hexes.vtk", "# vtk DataFile Version 3.0\nx\nASCII\nDATASET UNSTRUCTURED_GRID\n"
                              "POINTS 1 double\n0 0 0\nCELLS 0 0\nCELL_TYPES 0\n"}}) {
    ++cases_;
    const std::string path = dir_->file(name);
    write_text(path, text);
    expect_refused(path, false, false, "no hexahedra in " + path);
  }
  // a hex with a repeated vertex, an index out of range, duplicate hexes
  auto h = g.hexes;
  h[0][6] = h[0][0];
  expect_refused_bytes("repeated-vertex.mesh", medit(g.pts, h));
  h = g.hexes;
  h[0][3] = 40;
  expect_refused_bytes("index-range.mesh", medit(g.pts, h));
  h = g.hexes;
  h[0][3] = -1;  // written as 0 in a 1-based file
  expect_refused_bytes("index-zero.mesh", medit(g.pts, h));
  expect_refused_bytes("duplicate-hexes.mesh", medit(g.pts, {g.hexes[0], g.hexes[0]}));
  // non-manifold: three hexes on one face (two stacked on top of the first,
  // occupying the same place with different top vertices)
  auto pts = g.pts;
  for (int copy = 0; copy < 2; ++copy)
    for (int i = 4; i < 8; ++i) pts.push_back({g.pts[i][0], g.pts[i][1], g.pts[i][2] + 1});
  std::vector<std::array<int, 8>> three = {g.hexes[0], {4, 5, 6, 7, 8, 9, 10, 11}, {4, 5, 6, 7, 12, 13, 14, 15}};
  expect_refused_bytes("non-manifold.mesh", medit(pts, three), true);
  // a VTK file with a hex cell of 7 points, with a cell type the file does not end
  const std::string one_hex_vtk =
      "# vtk DataFile Version 3.0\nx\nASCII\nDATASET UNSTRUCTURED_GRID\nPOINTS 8 double\n"
      "0 0 0\n1 0 0\n1 1 0\n0 1 0\n0 0 1\n1 0 1\n1 1 1\n0 1 1\nCELLS 1 9\n8 0 1 2 3 4 5 6 7\n"
      "CELL_TYPES 1\n12\n";
  expect_refused_bytes("seven-point-hex.vtk", replaced(one_hex_vtk, "CELLS 1 9\n8 0 1 2 3 4 5 6 7", "CELLS 1 8\n7 0 1 2 3 4 5 6"));
  expect_refused_bytes("binary.vtk", replaced(one_hex_vtk, "ASCII", "BINARY"));
  expect_refused_bytes("polydata.vtk", replaced(one_hex_vtk, "UNSTRUCTURED_GRID", "POLYDATA"));
}

// Valid meshes that are awkward or cannot be fixed: exit 0 or 3 (3 exactly
// when inverted hexes remain), an output no worse than the input, no NaN.
class AwkwardMeshes : public BadInputHandmade {
 protected:
  // Returns the optimized output's text.
  static std::string expect_never_worse(const std::string& name, const std::string& text,
                                        const std::string& flags = "") {
    ++cases_;
    SCOPED_TRACE(name);
    const std::string in = dir_->file(name);
    write_text(in, text);
    const Quality before = quality(in);
    EXPECT_EQ(before.code, 0) << before.json;
    EXPECT_EQ(before.json.find("null"), std::string::npos) << before.json;
    const std::string out = dir_->file("opt-" + name);
    const std::string report = dir_->file("report-" + name + ".json");
    const CliResult r =
        cli("optimize --quiet " + flags + " " + quoted(in) + " -o " + quoted(out) + " --report " + quoted(report));
    EXPECT_TRUE(r.code == 0 || r.code == 3) << r.code << " " << r.output;
    const Quality after = quality(out);
    EXPECT_EQ(after.code, 0) << after.json;
    EXPECT_EQ(r.code == 3, after.inverted > 0) << r.output;
    EXPECT_GE(after.min_sj, before.min_sj) << after.json;
    EXPECT_LE(after.inverted, before.inverted);
    const std::string written = read_text(out);
    const std::string rep = read_text(report);
    for (const std::string bad : {"nan", "NaN", "inf", "Inf"}) EXPECT_EQ(written.find(bad), std::string::npos);
    EXPECT_EQ(rep.find("nan"), std::string::npos) << rep;
    EXPECT_EQ(after.json.find("null"), std::string::npos) << after.json;
    EXPECT_EQ(read_text(in), text) << "the input changed";
    EXPECT_TRUE(temp_files(dir_->path()).empty());
    return written;
  }
};

TEST_F(AwkwardMeshes, DegenerateInvertedDuplicateAndUnreferenced) {
  // only degenerate hexes: all eight corners at one point; a flat hex
  const Grid one = grid(1);
  expect_never_worse("all-coincident.mesh", medit(std::vector<std::array<double, 3>>(8, {0.5, 0.5, 0.5}), one.hexes));
  auto flat = one.pts;
  for (auto& p : flat) p[2] = 0;
  expect_never_worse("flat.mesh", medit(flat, one.hexes));
  Grid g3 = grid(3);
  for (auto& p : g3.pts) p[2] *= 0;
  expect_never_worse("flat-grid.mesh", medit(g3.pts, g3.hexes));

  // inverted everywhere the same way (a mirrored grid, a mirrored single
  // hex): optimize refuses it, naming the fix, and writes nothing
  Grid mirror = grid(3);
  for (auto& p : mirror.pts) p[0] = -p[0];
  Grid single = grid(1);
  for (auto& p : single.pts) p[2] = -p[2];
  for (const auto& [name, text, flags] : std::vector<std::tuple<std::string, std::string, std::string>>{
           {"mirrored.mesh", medit(mirror.pts, mirror.hexes), ""},
           {"mirrored-fixed.mesh", medit(mirror.pts, mirror.hexes), "--boundary fixed "},
           {"mirrored-one.mesh", medit(single.pts, single.hexes), ""}}) {
    ++cases_;
    const std::string path = dir_->file(name), out = dir_->file("out-" + name);
    write_text(path, text);
    const CliResult o = cli("optimize --quiet " + flags + quoted(path) + " -o " + quoted(out));
    EXPECT_EQ(o.code, 2) << o.output;
    expect_one_line(o.output, path, false, "mirrored");
    EXPECT_FALSE(fs::exists(out));
  }

  // unreferenced nodes, far away and coincident with used ones: kept as read
  Grid u = grid(2);
  perturb_interior(u, 2, 0.3);
  u.pts.push_back({1e6, -1e6, 3});
  u.pts.push_back(u.pts[13]);  // the interior vertex, duplicated
  u.pts.push_back(u.pts[0]);
  const std::string out = expect_never_worse("unreferenced.mesh", medit(u.pts, u.hexes));
  const std::string in_text = medit(u.pts, u.hexes);
  // the three extra vertices are the last three vertex lines, written as read
  const auto vertex_lines = [](const std::string& s) {
    std::vector<std::string> lines;
    std::size_t at = s.find("Vertices\n");
    const std::size_t end = s.find("Hexahedra");
    // No output (a failed run) gives no lines, not an endless loop.
    if (at == std::string::npos || end == std::string::npos) return lines;
    at = s.find('\n', at + 9) + 1;
    while (at < end) {
      const std::size_t nl = s.find('\n', at);
      if (nl == std::string::npos) break;
      if (nl > at) lines.push_back(s.substr(at, nl - at));
      at = nl + 1;
    }
    return lines;
  };
  const auto a = vertex_lines(in_text), b = vertex_lines(out);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = a.size() - 3; i < a.size(); ++i) EXPECT_EQ(a[i], b[i]);

  // duplicate coincident nodes in use: two hexes side by side that do not
  // share their common face's nodes (a crack), and a coincident interior pair
  Grid two = grid(1);
  auto pts = two.pts;
  std::array<int, 8> second{};
  for (int lv = 0; lv < 8; ++lv) {
    pts.push_back({two.pts[lv][0] + 1, two.pts[lv][1], two.pts[lv][2]});
    second[lv] = 8 + lv;
  }
  expect_never_worse("crack.mesh", medit(pts, {two.hexes[0], second}));
  Grid c = grid(3);
  perturb_interior(c, 3, 0.2);
  c.pts[21] = c.pts[22];  // two interior vertices at one place
  expect_never_worse("coincident-interior.mesh", medit(c.pts, c.hexes));
  Grid e = grid(3);
  e.pts[21] = e.pts[1];  // interior vertex on a boundary vertex
  expect_never_worse("coincident-boundary.mesh", medit(e.pts, e.hexes));
  for (const std::string method : {"frame", "untangle", "polish"})
    expect_never_worse("coincident-" + method + ".mesh", medit(c.pts, c.hexes), "--method " + method);
}

}  // namespace
